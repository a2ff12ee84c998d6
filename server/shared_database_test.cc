// Several hosts' worth of processes on one PostgreSQL database: two `rio10 serve` (no scoring
// threads) and four `rio10 worker`, 200 uploads from 20 users spread over both servers, workers
// killed with SIGKILL at random and restarted, and one restart of the database in the middle.
// Every accepted submission ends scored exactly once (one results row) or failed with a reason,
// and no user gets more test submissions than the daily quota. Skipped with the reason when
// the PostgreSQL binaries are absent (tests/testing/postgres_cluster.h). CTest label `long`.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "submissions/leaderboard_db.h"
#include "submissions/sql_db.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/leaderboard_fixture.h"
#include "tests/testing/process_test_util.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_world.h"

#include "server/http.h"

namespace rio10 {
namespace {

using Json = nlohmann::json;
using std::chrono::milliseconds;
using std::chrono::seconds;
using testing::ChildProcess;

constexpr int kUsers = 20;
constexpr int kUploadsPerUser = 10;  // 4 of them test-split: one more than the quota
constexpr int kTestQuota = 3;

class SharedDatabaseTest : public testing::PostgresTest {
 protected:
  void SetUp() override {
    PostgresTest::SetUp();
    if (IsSkipped()) return;
    world_ = testing::WriteTestWorld(dir_.path());
    for (int u = 0; u < kUsers; ++u) {
      const testing::CliRun added = testing::RunRio10(
          dir_.path(), {"admin", "--db", uri_, "add-user", "user" + std::to_string(u)});
      ASSERT_EQ(added.exit_code, 0) << added.errors;
      tokens_.push_back(added.output.substr(0, added.output.find('\n')));
    }
  }

  std::unique_ptr<ChildProcess> StartServe(int index, int& port) {
    auto serve = std::make_unique<ChildProcess>(
        std::vector<std::string>{"serve", "--data", world_.data.string(), "--hidden-gt",
                                 world_.hidden.string(), "--db", uri_, "--port", "0", "--workers",
                                 "0", "--jobs-per-user", "100", "--test-per-day",
                                 std::to_string(kTestQuota), "--max-attempts", "20", "--quiet"},
        dir_ / ("serve" + std::to_string(index)));
    const std::string found = serve->WaitForListeningPort(seconds(30));
    EXPECT_FALSE(found.empty()) << "rio10 serve did not start: " << serve->Stderr();
    port = found.empty() ? 1 : std::stoi(found);
    return serve;
  }

  std::unique_ptr<ChildProcess> StartWorker(int index) {
    return std::make_unique<ChildProcess>(
        std::vector<std::string>{"worker", "--db", uri_, "--data", world_.data.string(),
                                 "--hidden-gt", world_.hidden.string(), "--lease-s", "3",
                                 "--max-attempts", "20", "--debug-score-delay-ms", "20"},
        dir_ / ("worker" + std::to_string(index) + "-" + std::to_string(++worker_runs_)));
  }

  std::int64_t Count(const std::string& sql) { return testing::QueryCount(uri_, sql); }

  testing::TempDir dir_;
  testing::TestWorld world_;
  std::vector<std::string> tokens_;
  int worker_runs_ = 0;
};

TEST_F(SharedDatabaseTest, TwoServersFourWorkersKillsAndADatabaseRestartLoseNothing) {
  int ports[2] = {0, 0};
  std::unique_ptr<ChildProcess> serves[2] = {StartServe(0, ports[0]), StartServe(1, ports[1])};
  std::vector<std::unique_ptr<ChildProcess>> workers;
  for (int w = 0; w < 4; ++w) workers.push_back(StartWorker(w));

  // Each user uploads from its own thread, alternating servers; 503s (the restart) are retried.
  std::atomic<int> accepted{0};
  std::atomic<int> quota_refusals{0};
  std::atomic<int> unexpected{0};
  std::atomic<int> uploads_done{0};
  const std::string val_file = testing::ValPrediction(world_, 0.01);
  const std::string test_file = testing::TestPrediction(world_);
  std::vector<std::thread> users;
  for (int u = 0; u < kUsers; ++u) {
    users.emplace_back([&, u] {
      for (int i = 0; i < kUploadsPerUser; ++i) {
        const bool test = i % 5 == 1 || i % 5 == 3;  // 4 of 10
        httplib::Client client("127.0.0.1", ports[(u + i) % 2]);
        client.set_read_timeout(30, 0);
        std::string method = "m";
        method.append(std::to_string(u)).append("-").append(std::to_string(i));
        httplib::MultipartFormDataItems items = {
            {"file", test ? test_file : val_file, "pred.txt", "text/plain"},
            {"method", method, "", ""},
            {"split", test ? "test" : "val", "", ""},
            {"public", "true", "", ""}};
        for (int attempt = 0; attempt < 40; ++attempt) {
          auto res = client.Post("/api/v1/submissions", {{"Authorization", "Bearer " + tokens_[u]}},
                                 items);
          if (res && res->status == 202) {
            accepted.fetch_add(1);
            break;
          }
          if (res && res->status == 429 &&
              res->body.find("daily_quota_exceeded") != std::string::npos) {
            quota_refusals.fetch_add(1);
            break;
          }
          if (res && res->status != 503 && res->status != 429) {
            ADD_FAILURE() << "upload " << u << "/" << i << ": " << res->status << " " << res->body;
            unexpected.fetch_add(1);
            break;
          }
          std::this_thread::sleep_for(milliseconds(250));  // 503 or no answer: retry
        }
        uploads_done.fetch_add(1);
      }
    });
  }

  // Chaos while the uploads and the scoring run: kill -9 a random worker and restart it; once,
  // restart the database.
  std::mt19937 random(16);
  bool restarted = false;
  const auto deadline = std::chrono::steady_clock::now() + seconds(90);
  while (std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(milliseconds(400));
    const int victim = static_cast<int>(random() % workers.size());
    workers[victim]->Kill();
    workers[victim] = StartWorker(victim);
    if (!restarted && uploads_done.load() >= kUsers * kUploadsPerUser / 2) {
      ASSERT_TRUE(cluster_->Stop());
      std::this_thread::sleep_for(milliseconds(500));
      ASSERT_TRUE(cluster_->Start());
      restarted = true;
    }
    if (uploads_done.load() == kUsers * kUploadsPerUser &&
        Count("SELECT COUNT(*) FROM submissions WHERE status IN ('queued', 'running')") == 0) {
      break;
    }
  }
  for (std::thread& user : users) user.join();
  EXPECT_TRUE(restarted);
  // The last kills may have left leases: let the surviving workers finish.
  const auto settle = std::chrono::steady_clock::now() + seconds(30);
  while (Count("SELECT COUNT(*) FROM submissions WHERE status IN ('queued', 'running')") != 0 &&
         std::chrono::steady_clock::now() < settle) {
    std::this_thread::sleep_for(milliseconds(200));
  }

  EXPECT_EQ(unexpected.load(), 0);
  EXPECT_EQ(accepted.load() + quota_refusals.load(), kUsers * kUploadsPerUser);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM submissions"), accepted.load());
  EXPECT_EQ(Count("SELECT COUNT(*) FROM submissions WHERE status IN ('queued', 'running')"), 0);
  // Scored exactly once, or failed with a reason.
  EXPECT_EQ(Count("SELECT COUNT(*) FROM submissions s WHERE s.status = 'finished' AND "
                  "(SELECT COUNT(*) FROM results r WHERE r.submission_id = s.id) != 1"),
            0);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM results r JOIN submissions s ON s.id = r.submission_id "
                  "WHERE s.status != 'finished'"),
            0);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM submissions WHERE status = 'failed' AND "
                  "(reason IS NULL OR reason = '')"),
            0);
  // No user beyond the daily test quota, and every user reached it.
  EXPECT_EQ(Count("SELECT COUNT(*) FROM (SELECT user_id FROM submissions WHERE split = 'test' "
                  "GROUP BY user_id HAVING COUNT(*) > " +
                  std::to_string(kTestQuota) + ") over_quota"),
            0);
  EXPECT_EQ(quota_refusals.load(), kUsers * (4 - kTestQuota));
  EXPECT_GT(Count("SELECT COUNT(*) FROM submissions WHERE status = 'finished'"), 0);
  for (auto& serve : serves) EXPECT_TRUE(serve->running()) << serve->Stderr();
}

// A worker on a host whose dataset copy differs from the server's (here: more frames) refuses
// to start instead of scoring against other ground truth or depth maps.
TEST_F(SharedDatabaseTest, AWorkerWithAnotherDatasetRefusesToClaimJobs) {
  int port = 0;
  auto serve = StartServe(0, port);
  ASSERT_GT(port, 1);
  testing::TempDir other_dir;
  const testing::TestWorld other = testing::WriteTestWorld(other_dir.path(), 6);
  const testing::CliRun refused =
      testing::RunRio10(other_dir.path(), {"worker", "--db", uri_, "--data", other.data.string(),
                                           "--hidden-gt", other.hidden.string()});
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.errors.find("refusing to claim jobs"), std::string::npos) << refused.errors;
  // The same dataset is accepted: the worker runs until stopped.
  auto same = StartWorker(0);
  std::this_thread::sleep_for(seconds(2));
  EXPECT_TRUE(same->running()) << same->Stderr();
}

}  // namespace
}  // namespace rio10
