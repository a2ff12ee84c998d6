// BoardCache: an answer is built once per key and max age, failures are not kept,
// Invalidate drops everything, and concurrent readers of a missing key share one build.
#include "server/board_cache.h"
#include "metrics/base/gzip.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include "eval/formats/pose_file.h"

namespace rio10 {
namespace {

TEST(BoardCache, BuildsOncePerKeyUntilItExpires) {
  BoardCache cache(std::chrono::milliseconds(200));
  int builds = 0;
  const auto build = [&]() -> Expected<std::string> {
    ++builds;
    return "board " + std::to_string(builds);
  };
  Expected<BoardCache::Answer> first = cache.Get("test|e_a", build);
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(first->body, "board 1");
  EXPECT_EQ(GunzipNamed(first->gzip_body, "board", 1 << 20).value(), "board 1");
  EXPECT_EQ(cache.Get("test|e_a", build)->body, "board 1");
  EXPECT_EQ(cache.Get("val|e_a", build)->body, "board 2");  // another key
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  EXPECT_EQ(cache.Get("test|e_a", build)->body, "board 3");
  EXPECT_EQ(builds, 3);
}

TEST(BoardCache, FailuresAreNotKeptAndInvalidateDropsAnswers) {
  BoardCache cache(std::chrono::hours(1));
  bool fail = true;
  int builds = 0;
  const auto build = [&]() -> Expected<std::string> {
    ++builds;
    if (fail) return Error{"database is locked"};
    return std::string("board");
  };
  const Expected<BoardCache::Answer> failed = cache.Get("k", build);
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.message(), "database is locked");
  fail = false;
  EXPECT_EQ(cache.Get("k", build)->body, "board");
  EXPECT_EQ(cache.Get("k", build)->body, "board");
  EXPECT_EQ(builds, 2);
  cache.Invalidate();
  EXPECT_EQ(cache.Get("k", build)->body, "board");
  EXPECT_EQ(builds, 3);
}

TEST(BoardCache, ConcurrentReadersOfAMissingAnswerShareOneBuild) {
  BoardCache cache;
  std::atomic<int> builds{0};
  const auto build = [&]() -> Expected<std::string> {
    builds.fetch_add(1);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    return std::string("board");
  };
  std::vector<std::thread> readers;
  std::atomic<int> answers{0};
  for (int i = 0; i < 8; ++i) {
    readers.emplace_back([&] {
      if (cache.Get("k", build).ok()) answers.fetch_add(1);
    });
  }
  for (std::thread& reader : readers) reader.join();
  EXPECT_EQ(answers.load(), 8);
  EXPECT_EQ(builds.load(), 1);
}

// A builder that throws (a board holding text JSON cannot encode) must not leave the key
// "refreshing": the next reader builds again at once instead of waiting for a build that
// never ends (it waited 5 s per request, forever).
TEST(BoardCache, AThrowingBuildIsAnErrorAndTheNextReaderBuildsAgain) {
  BoardCache cache(std::chrono::hours(1));
  bool fail = true;
  const auto build = [&]() -> Expected<std::string> {
    if (fail) throw std::runtime_error("cannot encode");
    return std::string("board");
  };
  Expected<BoardCache::Answer> first = cache.Get("val|e_a", build);
  ASSERT_FALSE(first.ok());
  EXPECT_NE(first.message().find("cannot encode"), std::string::npos) << first.message();
  fail = false;
  const auto start = std::chrono::steady_clock::now();
  Expected<BoardCache::Answer> second = cache.Get("val|e_a", build);
  ASSERT_TRUE(second.ok()) << second.message();
  EXPECT_EQ(second->body, "board");
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
}

}  // namespace
}  // namespace rio10
