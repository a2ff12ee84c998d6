// A bounded loopback load test (a few seconds): 24 keep-alive clients read the leaderboard
// and one polls a submission while two submissions are being scored by the in-process
// workers (the real scorer, each job also burning 1.5 s of CPU as a full-size evaluation
// would). Every request must succeed, quickly, and the scores must land meanwhile. On both
// database backends (tests/testing/postgres_cluster.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "server/accounts.h"
#include "server/leaderboard_server.h"
#include "server/scoring.h"
#include "submissions/leaderboard_db.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_world.h"

#include "server/http.h"

namespace rio10 {
namespace {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr int kReaders = 24;
constexpr auto kDuration = std::chrono::milliseconds(3500);
constexpr auto kMaxDuration = std::chrono::seconds(60);

void BurnCpu(std::chrono::milliseconds duration) {
  const auto end = Clock::now() + duration;
  volatile double x = 1;
  while (Clock::now() < end) {
    for (int i = 0; i < 10000; ++i) x = x * 1.0000001 + 1e-9;
  }
}

class LoadTest : public testing::BackendTest {};

TEST_P(LoadTest, LeaderboardReadsSucceedQuicklyWhileSubmissionsScore) {
  const testing::TestWorld world = testing::WriteTestWorld(dir_.path());
  ServerOptions options;
  options.data_root = world.data;
  options.hidden_gt_dir = world.hidden;
  options.db_path = database_;
  options.store_dir = dir_ / "store";
  options.port = 0;
  options.scoring_workers = 2;  // http_threads: the default
  options.quiet = true;
  std::string token;
  {
    Expected<sql::Database> db = OpenLeaderboardDatabase(options.db_path);
    ASSERT_TRUE(db.ok()) << db.message();
    token = AddUser(*db, "ann", 0)->token;
  }
  ScoringConfig scoring;
  scoring.data_root = world.data;
  scoring.hidden_gt_dir = world.hidden;
  scoring.quiet = true;
  Expected<Scorer> real = MakeEvaluationScorer(scoring);
  ASSERT_TRUE(real.ok()) << real.message();
  std::atomic<int> scoring_now{0}, scored{0};
  Scorer heavy = [&, inner = *real](const ClaimedJob& job, const std::string& contents) {
    scoring_now.fetch_add(1);
    BurnCpu(std::chrono::milliseconds(1500));
    Expected<JobResult> result = inner(job, contents);
    scoring_now.fetch_sub(1);
    scored.fetch_add(1);
    return result;
  };
  Expected<std::unique_ptr<LeaderboardServer>> server = LeaderboardServer::Start(options, heavy);
  ASSERT_TRUE(server.ok()) << server.message();
  std::thread serving([&] { (*server)->Run(); });
  const int port = (*server)->port();
  httplib::Client client("127.0.0.1", port);
  for (int i = 0; i < 100 && !client.Get("/healthz"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::vector<std::int64_t> ids;
  for (int i = 0; i < 2; ++i) {
    httplib::MultipartFormDataItems items = {
        {"file", testing::ValPrediction(world, 0.01 * (i + 1)), "pred.txt", "text/plain"},
        {"method", "Load " + std::to_string(i), "", ""},
        {"split", "val", "", ""},
        {"public", "true", "", ""}};
    auto res = client.Post("/api/v1/submissions", {{"Authorization", "Bearer " + token}}, items);
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 202) << res->body;
    ids.push_back(Json::parse(res->body)["id"]);
  }

  std::mutex mutex;
  std::vector<double> latencies_ms;
  std::vector<std::string> failures;
  std::atomic<int> reads_while_scoring{0};
  std::atomic<std::size_t> max_entries{0};
  // Reads for kDuration, and on until both scores are on the board (a loaded machine may
  // score slower), at most kMaxDuration.
  const auto end = Clock::now() + kDuration, give_up = Clock::now() + kMaxDuration;
  auto reading = [&] {
    const auto now = Clock::now();
    return now < end || (max_entries.load() < 2 && now < give_up);
  };
  auto reader = [&](const std::string& path, const httplib::Headers& headers) {
    httplib::Client c("127.0.0.1", port);
    c.set_keep_alive(true);
    c.set_read_timeout(5, 0);
    std::vector<double> mine;
    while (reading()) {
      const bool busy = scoring_now.load() > 0;
      const auto start = Clock::now();
      auto res = c.Get(path, headers);
      mine.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
      if (!res || res->status != 200) {
        std::lock_guard<std::mutex> lock(mutex);
        failures.push_back(path + ": " +
                           (res ? std::to_string(res->status) + " " + res->body
                                : httplib::to_string(res.error())));
        continue;
      }
      const Json body = Json::parse(res->body, nullptr, false);
      if (body.is_discarded()) {
        std::lock_guard<std::mutex> lock(mutex);
        failures.push_back(path + ": not JSON");
        continue;
      }
      if (busy) reads_while_scoring.fetch_add(1);
      if (body.contains("entries")) {
        std::size_t n = body["entries"].size(), seen = max_entries.load();
        while (n > seen && !max_entries.compare_exchange_weak(seen, n)) {
        }
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    latencies_ms.insert(latencies_ms.end(), mine.begin(), mine.end());
  };
  std::vector<std::thread> threads;
  for (int i = 0; i < kReaders; ++i) {
    threads.emplace_back(
        reader,
        i % 2 ? "/api/v1/leaderboard?split=val" : "/api/v1/leaderboard?split=val&sort=median_dt_m",
        httplib::Headers{});
  }
  threads.emplace_back(reader, "/api/v1/submissions/" + std::to_string(ids[1]),
                       httplib::Headers{{"Authorization", "Bearer " + token}});
  for (std::thread& t : threads) t.join();

  EXPECT_TRUE(failures.empty()) << failures.size() << " failures, first: " << failures.front();
  std::sort(latencies_ms.begin(), latencies_ms.end());
  const double p50 = latencies_ms[latencies_ms.size() / 2];
  const double p99 = latencies_ms[latencies_ms.size() * 99 / 100];
  std::printf("%zu requests, p50 %.2f ms, p99 %.2f ms, max %.2f ms, %d while scoring\n",
              latencies_ms.size(), p50, p99, latencies_ms.back(), reads_while_scoring.load());
  EXPECT_GE(latencies_ms.size(), 2000u);
  EXPECT_GE(reads_while_scoring.load(), 500) << "the readers must overlap the scoring";
  EXPECT_LT(p99, 250.0) << "scoring must not block the API";
  EXPECT_EQ(scored.load(), 2);
  EXPECT_EQ(max_entries.load(), 2u)
      << "both scores reach the leaderboard within " << kMaxDuration.count() << " s";
  (*server)->Stop();
  serving.join();
}

RIO10_INSTANTIATE_BACKENDS(LoadTest);

}  // namespace
}  // namespace rio10
