// BoardCache: readers get the last board while the refresher builds a new one (a build blocked
// on a latch does not hold a reader), the board is rebuilt after the fingerprint changes and
// after Invalidate, a failed or throwing rebuild keeps the last good board and logs, a new key
// is built by the refresher (never on the reader's thread), and the old request-path mode.
#include "server/board_cache.h"

#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "metrics/base/gzip.h"

namespace rio10 {
namespace {

using std::chrono::milliseconds;

// Polls `done` until it holds or 10 s pass.
template <typename Done>
bool Eventually(Done done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(milliseconds(5));
  }
  return true;
}

std::string BodyOf(BoardCache& cache, const std::string& key) {
  const Expected<std::shared_ptr<const BoardCache::Answer>> answer = cache.Get(key);
  return answer.ok() ? (*answer)->body : "error: " + answer.message();
}

// A latch the builder waits on while `closed`.
struct Latch {
  std::mutex mutex;
  std::condition_variable opened;
  bool closed = false;
  std::atomic<bool> waiting{false};
  void Wait() {
    std::unique_lock<std::mutex> lock(mutex);
    waiting = closed;
    opened.wait(lock, [&] { return !closed; });
    waiting = false;
  }
  void Set(bool value) {
    {
      const std::lock_guard<std::mutex> lock(mutex);
      closed = value;
    }
    opened.notify_all();
  }
};

BoardCache::Options FastOptions() {
  BoardCache::Options options;
  options.poll_interval = milliseconds(10);
  options.full_refresh_interval = std::chrono::hours(1);
  return options;
}

TEST(BoardCache, ReadersGetTheLastBoardWhileARefreshIsBlocked) {
  BoardCache cache;
  Latch latch;
  std::atomic<int> version{1};
  std::atomic<int> builds{0};
  cache.Start(
      [&](const std::string& key) -> Expected<std::string> {
        latch.Wait();
        builds.fetch_add(1);
        return std::string(key).append(" v").append(std::to_string(version.load()));
      },
      [&]() -> Expected<std::string> { return std::to_string(version.load()); }, {"val|e_a"},
      FastOptions());
  EXPECT_EQ(builds.load(), 1);  // the first build, at start
  const Expected<std::shared_ptr<const BoardCache::Answer>> first = cache.Get("val|e_a");
  ASSERT_TRUE(first.ok()) << first.message();
  EXPECT_EQ((*first)->body, "val|e_a v1");
  EXPECT_EQ(GunzipNamed((*first)->gzip_body, "board", 1 << 20).value(), "val|e_a v1");

  latch.Set(true);
  version = 2;  // a result landed: the refresher rebuilds and blocks in the build
  ASSERT_TRUE(Eventually([&] { return latch.waiting.load(); }));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(BodyOf(cache, "val|e_a"), "val|e_a v1");
  EXPECT_TRUE(latch.waiting.load());  // answered while the build was still blocked
  latch.Set(false);
  EXPECT_TRUE(Eventually([&] { return BodyOf(cache, "val|e_a") == "val|e_a v2"; }));
  EXPECT_EQ(builds.load(), 2);
}

TEST(BoardCache, RebuildsOnlyWhenTheFingerprintChangesOrOnInvalidate) {
  BoardCache cache;
  std::atomic<int> version{1};
  std::atomic<int> builds{0};
  std::atomic<int> polls{0};
  cache.Start(
      [&](const std::string&) -> Expected<std::string> {
        builds.fetch_add(1);
        return std::string("v").append(std::to_string(version.load()));
      },
      [&]() -> Expected<std::string> {
        polls.fetch_add(1);
        return std::to_string(version.load() / 10);  // changes at 10
      },
      {"k"}, FastOptions());
  version = 2;  // same fingerprint: not rebuilt
  const int polled = polls.load();
  ASSERT_TRUE(Eventually([&] { return polls.load() >= polled + 5; }));
  EXPECT_EQ(builds.load(), 1);
  EXPECT_EQ(BodyOf(cache, "k"), "v1");
  cache.Invalidate();  // returns after a refresh that started after the call
  EXPECT_EQ(BodyOf(cache, "k"), "v2");
  EXPECT_EQ(builds.load(), 2);
  version = 10;
  EXPECT_TRUE(Eventually([&] { return BodyOf(cache, "k") == "v10"; }));
  EXPECT_GE(cache.refreshes(), 2u);
}

TEST(BoardCache, AFailedRefreshKeepsTheLastGoodBoardAndLogs) {
  BoardCache cache;
  std::atomic<int> mode{0};  // 0: ok, 1: an error, 2: throws
  std::mutex log_mutex;
  std::vector<std::string> log;
  BoardCache::Options options = FastOptions();
  options.log = [&](const std::string& line) {
    const std::lock_guard<std::mutex> lock(log_mutex);
    log.push_back(line);
  };
  cache.Start(
      [&](const std::string&) -> Expected<std::string> {
        if (mode == 1) return Error{"database is locked"};
        if (mode == 2) throw std::runtime_error("cannot encode");
        return std::string("good board");
      },
      nullptr, {"val|e_a"}, options);
  mode = 1;
  cache.Invalidate();
  EXPECT_EQ(BodyOf(cache, "val|e_a"), "good board");
  mode = 2;
  cache.Invalidate();
  EXPECT_EQ(BodyOf(cache, "val|e_a"), "good board");
  const std::lock_guard<std::mutex> lock(log_mutex);
  ASSERT_EQ(log.size(), 2u);
  EXPECT_NE(log[0].find("val|e_a: the refresh failed (database is locked); still serving"),
            std::string::npos)
      << log[0];
  EXPECT_NE(log[1].find("cannot encode"), std::string::npos) << log[1];
}

TEST(BoardCache, ANewKeyIsBuiltByTheRefresherAndAFailedFirstBuildIsAnError) {
  BoardCache cache;
  std::atomic<bool> fail{false};
  std::mutex ids_mutex;
  std::vector<std::thread::id> builders;
  cache.Start(
      [&](const std::string& key) -> Expected<std::string> {
        {
          const std::lock_guard<std::mutex> lock(ids_mutex);
          builders.push_back(std::this_thread::get_id());
        }
        if (fail) return Error{"no database"};
        return key;
      },
      nullptr, {}, FastOptions());
  EXPECT_EQ(BodyOf(cache, "test|na"), "test|na");
  fail = true;
  EXPECT_EQ(BodyOf(cache, "val|na"), "error: no database");
  const std::lock_guard<std::mutex> lock(ids_mutex);
  ASSERT_GE(builders.size(), 2u);
  for (const std::thread::id& id : builders) EXPECT_NE(id, std::this_thread::get_id());
}

// The old behaviour, kept for the benchmark: a reader rebuilds an answer older than a second.
TEST(BoardCache, OnRequestPathRebuildsInTheReaderOnceASecond) {
  BoardCache cache;
  int builds = 0;
  BoardCache::Options options;
  options.on_request_path = true;
  cache.Start(
      [&](const std::string&) -> Expected<std::string> {
        ++builds;
        return std::string("board ").append(std::to_string(builds));
      },
      nullptr, {"k"}, options);
  EXPECT_EQ(builds, 0);  // nothing built at start
  EXPECT_EQ(BodyOf(cache, "k"), "board 1");
  EXPECT_EQ(BodyOf(cache, "k"), "board 1");
  std::this_thread::sleep_for(milliseconds(1100));
  EXPECT_EQ(BodyOf(cache, "k"), "board 2");
  cache.Invalidate();
  EXPECT_EQ(BodyOf(cache, "k"), "board 3");
}

}  // namespace
}  // namespace rio10
