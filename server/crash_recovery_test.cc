// Crash recovery of the scoring queue with real processes: `rio10 serve` and `rio10 worker`
// (the Evaluate-backed scorer on the tiny test world) are killed with SIGKILL or frozen with
// SIGSTOP at chosen moments; the database is then read directly. An accepted submission is
// never lost and its result is recorded exactly once (issue 8, items 4 and 8).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "submissions/leaderboard_db.h"
#include "submissions/sql_db.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/leaderboard_fixture.h"
#include "tests/testing/postgres_cluster.h"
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

struct Row {
  std::string status;
  int attempts = 0;
  std::string lease_owner;
  std::string reason;
  int results = 0;            // rows in `results` for this submission
  std::string result_worker;  // who wrote it
};

class CrashRecoveryTest : public testing::BackendTest {
 protected:
  void SetUp() override {
    BackendTest::SetUp();
    if (IsSkipped()) return;
    db_path_ = database_;
    world_ = testing::WriteTestWorld(dir_.path());
    std::filesystem::create_directories(dir_ / "store");
    const testing::CliRun added =
        testing::RunRio10(dir_.path(), {"admin", "--db", db_path_.string(), "add-user", "ann"});
    ASSERT_EQ(added.exit_code, 0) << added.errors;
    token_ = added.output.substr(0, added.output.find('\n'));
    ASSERT_EQ(token_.rfind("rio10_", 0), 0u) << added.output;
  }

  // `rio10 serve` on an ephemeral port; returns once it listens.
  std::unique_ptr<ChildProcess> StartServe(int workers, int delay_ms,
                                           std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"serve",
                                     "--data",
                                     world_.data.string(),
                                     "--hidden-gt",
                                     world_.hidden.string(),
                                     "--db",
                                     db_path_.string(),
                                     "--store",
                                     (dir_ / "store").string(),
                                     "--port",
                                     "0",
                                     "--workers",
                                     std::to_string(workers),
                                     "--debug-score-delay-ms",
                                     std::to_string(delay_ms),
                                     "--jobs-per-user",
                                     "100",
                                     "--max-attempts",
                                     "10",
                                     "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    auto serve = std::make_unique<ChildProcess>(args, dir_ / ("serve" + std::to_string(++runs_)));
    const std::string port = serve->WaitForListeningPort(seconds(20));
    EXPECT_FALSE(port.empty()) << "rio10 serve did not start: " << serve->Stderr();
    client_ = std::make_unique<httplib::Client>("127.0.0.1", port.empty() ? 1 : std::stoi(port));
    client_->set_read_timeout(20, 0);
    return serve;
  }

  std::unique_ptr<ChildProcess> StartWorker(const std::string& name, int lease_s, int delay_ms) {
    return std::make_unique<ChildProcess>(
        std::vector<std::string>{
            "worker", "--db", db_path_.string(), "--data", world_.data.string(), "--hidden-gt",
            world_.hidden.string(), "--store", (dir_ / "store").string(), "--lease-s",
            std::to_string(lease_s), "--debug-score-delay-ms", std::to_string(delay_ms)},
        dir_ / name);
  }

  std::int64_t Upload(const std::string& method, double offset_m = 0.01) {
    httplib::MultipartFormDataItems items = {
        {"file", testing::ValPrediction(world_, offset_m), "pred.txt", "text/plain"},
        {"method", method, "", ""},
        {"split", "val", "", ""},
        {"public", "true", "", ""}};
    auto res = client_->Post("/api/v1/submissions", {{"Authorization", "Bearer " + token_}}, items);
    if (!res || res->status != 202) {
      ADD_FAILURE() << "upload refused: " << (res ? res->body : httplib::to_string(res.error()));
      return 0;
    }
    return Json::parse(res->body)["id"];
  }

  Row Read(std::int64_t id) {
    Row row;
    Expected<sql::Database> db = OpenLeaderboardDatabase(db_path_);
    if (!db.ok()) {
      ADD_FAILURE() << db.message();
      return row;
    }
    {
      sql::Query q(
          db->Prepare("SELECT status, attempts, COALESCE(lease_owner, ''), COALESCE(reason, '') "
                      "FROM submissions WHERE id = ?1"));
      q.Bind(1, id);
      if (Expected<bool> has = q.Step(); has.ok() && *has) {
        row.status = q.GetString(0);
        row.attempts = static_cast<int>(q.GetInt64(1));
        row.lease_owner = q.GetString(2);
        row.reason = q.GetString(3);
      }
    }
    sql::Query r(
        db->Prepare("SELECT COUNT(*), COALESCE(MAX(worker), '') FROM results WHERE submission_id "
                    "= ?1"));
    r.Bind(1, id);
    if (Expected<bool> has = r.Step(); has.ok() && *has) {
      row.results = static_cast<int>(r.GetInt64(0));
      row.result_worker = r.GetString(1);
    }
    return row;
  }

  std::int64_t Count(const std::string& sql) { return testing::QueryCount(db_path_, sql); }

  // Polls the database until `done(row)` or the timeout; returns the last row.
  template <typename Predicate>
  Row WaitFor(std::int64_t id, Predicate done, milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    Row row = Read(id);
    while (!done(row) && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(milliseconds(25));
      row = Read(id);
    }
    return row;
  }

  // ":PID:", the part of a lease owner id ("host:pid:role-N-nonce") naming the process.
  static std::string PidTag(pid_t pid) {
    std::string tag = ":";
    tag += std::to_string(pid);
    tag += ":";
    return tag;
  }
  static bool OwnedBy(const Row& row, pid_t pid) {
    return row.lease_owner.find(PidTag(pid)) != std::string::npos;
  }

  // The public val leaderboard, past its one-second cache.
  Json Leaderboard() {
    std::this_thread::sleep_for(milliseconds(1100));
    auto res = client_->Get("/api/v1/leaderboard?split=val");
    if (!res || res->status != 200) return Json();
    return Json::parse(res->body);
  }

  testing::TestWorld world_;
  std::filesystem::path db_path_;
  std::string token_;
  std::unique_ptr<httplib::Client> client_;
  int runs_ = 0;
};

TEST_P(CrashRecoveryTest, ServerKilledWhileScoringRequeuesOnRestartAndRecordsOnce) {
  auto serve = StartServe(1, 3000);  // each job is held 3 s before scoring
  const std::int64_t id = Upload("Crashy");
  ASSERT_GT(id, 0);
  const Row running = WaitFor(
      id, [](const Row& r) { return r.status == "running"; }, seconds(10));
  ASSERT_EQ(running.status, "running");
  EXPECT_EQ(running.attempts, 1);
  EXPECT_TRUE(OwnedBy(running, serve->pid())) << running.lease_owner;
  serve->Kill();
  const Row dead = Read(id);
  EXPECT_EQ(dead.status, "running");  // the killed process still holds a 600 s lease
  EXPECT_EQ(dead.results, 0);

  // The restarted server sees the owner is dead and re-queues at once (not after 600 s).
  const auto restarted_at = std::chrono::steady_clock::now();
  serve = StartServe(1, 0);
  const Row done = WaitFor(
      id, [](const Row& r) { return r.status == "finished"; }, seconds(20));
  EXPECT_LT(std::chrono::steady_clock::now() - restarted_at, seconds(20));
  ASSERT_EQ(done.status, "finished") << done.reason;
  EXPECT_EQ(done.attempts, 2);
  EXPECT_EQ(done.results, 1);
  EXPECT_TRUE(done.lease_owner.empty());
  EXPECT_NE(done.result_worker.find(PidTag(serve->pid())), std::string::npos) << done.result_worker;
  EXPECT_EQ(Count("SELECT COUNT(*) FROM results"), 1);
  const Json board = Leaderboard();
  ASSERT_EQ(board["entries"].size(), 1u) << board.dump();
  EXPECT_EQ(board["entries"][0]["id"], id);
  EXPECT_TRUE(board["entries"][0]["metrics"]["e_a_0.05m_5deg"].is_number());
  auto status = client_->Get("/api/v1/submissions/" + std::to_string(id),
                             {{"Authorization", "Bearer " + token_}});
  ASSERT_TRUE(status);
  EXPECT_EQ(Json::parse(status->body)["status"], "finished");
  EXPECT_EQ(Json::parse(status->body)["attempts"], 2);
}

TEST_P(CrashRecoveryTest, NoAcceptedSubmissionIsLostWhenTheServerIsKilledAtAnyMoment) {
  // Rounds of: start, upload, kill -9 right after the 202 or after a random pause (during
  // claiming, scoring or recording). Then one clean run scores whatever is left.
  std::mt19937 random(8);
  std::vector<std::int64_t> accepted;
  for (int round = 0; round < 5; ++round) {
    auto serve = StartServe(1, round % 2 == 0 ? 0 : 150);
    const std::string method = std::string("M").append(std::to_string(round));
    accepted.push_back(Upload(method + "a", 0.01 * round));
    if (round > 0) {
      accepted.push_back(Upload(method + "b", 0.01 * round + 0.005));
      std::this_thread::sleep_for(milliseconds(std::uniform_int_distribution<int>(0, 300)(random)));
    }
    serve->Kill();  // round 0: at once after the 202
  }
  for (std::int64_t id : accepted) ASSERT_GT(id, 0);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM submissions"), static_cast<std::int64_t>(accepted.size()));
  auto serve = StartServe(1, 0);
  for (std::int64_t id : accepted) {
    const Row row = WaitFor(
        id, [](const Row& r) { return r.status == "finished"; }, seconds(20));
    EXPECT_EQ(row.status, "finished") << "submission " << id << ": " << row.reason;
    EXPECT_EQ(row.results, 1) << "submission " << id;
    EXPECT_GE(row.attempts, 1);
  }
  EXPECT_EQ(Count("SELECT COUNT(*) FROM results"), static_cast<std::int64_t>(accepted.size()));
  EXPECT_EQ(Count("SELECT COUNT(*) FROM submissions WHERE status != 'finished'"), 0);
  const Json board = Leaderboard();
  EXPECT_EQ(board["entries"].size(), accepted.size()) << board.dump();  // one method each
}

TEST_P(CrashRecoveryTest, KilledWorkerJobIsRequeuedWhenItsLeaseEndsAndScoredByAnother) {
  auto serve = StartServe(0, 0);  // the API only: workers score
  auto slow = StartWorker("slow", 2, 60000);
  const std::int64_t id = Upload("Lease");
  const Row claimed = WaitFor(
      id, [](const Row& r) { return r.status == "running"; }, seconds(10));
  ASSERT_EQ(claimed.status, "running");
  ASSERT_TRUE(OwnedBy(claimed, slow->pid())) << claimed.lease_owner;
  EXPECT_EQ(claimed.attempts, 1);
  // The second worker starts while the first is alive (its start-up check re-queues nothing),
  // so only the lease expiry can give it the job.
  auto other = StartWorker("other", 30, 0);
  std::this_thread::sleep_for(milliseconds(1500));
  ASSERT_EQ(Read(id).status, "running");
  EXPECT_TRUE(OwnedBy(Read(id), slow->pid())) << "the heartbeat must keep the 2 s lease alive";
  slow->Kill();
  const auto killed_at = std::chrono::steady_clock::now();
  const Row done = WaitFor(
      id, [](const Row& r) { return r.status == "finished"; }, seconds(20));
  const auto waited = std::chrono::steady_clock::now() - killed_at;
  ASSERT_EQ(done.status, "finished") << done.reason << "\n" << other->Stderr();
  EXPECT_EQ(done.attempts, 2);
  EXPECT_EQ(done.results, 1);
  EXPECT_NE(done.result_worker.find(PidTag(other->pid())), std::string::npos) << done.result_worker;
  EXPECT_LE(waited, seconds(8)) << "the 2 s lease should have ended long before";
  EXPECT_NE(other->Stderr().find("scored by"), std::string::npos) << other->Stderr();
}

TEST_P(CrashRecoveryTest, FrozenWorkerThatLostItsLeaseDoesNotRecordASecondResult) {
  auto serve = StartServe(0, 0);
  auto frozen = StartWorker("frozen", 2, 2500);
  const std::int64_t id = Upload("Frozen");
  const Row claimed = WaitFor(
      id, [](const Row& r) { return r.status == "running"; }, seconds(10));
  ASSERT_TRUE(OwnedBy(claimed, frozen->pid())) << claimed.lease_owner;
  // SIGSTOP: alive (so not re-queued as dead) but its heartbeat stops. It may freeze while its
  // heartbeat opens a connection: that must not block the others' opening (leaderboard_db_test).
  frozen->Stop();
  auto other = StartWorker("other", 30, 0);
  const Row done = WaitFor(
      id, [](const Row& r) { return r.status == "finished"; }, seconds(20));
  ASSERT_EQ(done.status, "finished") << done.reason;
  EXPECT_EQ(done.attempts, 2);
  EXPECT_NE(done.result_worker.find(PidTag(other->pid())), std::string::npos);
  // The frozen worker wakes up, finishes its copy of the job and tries to record it.
  frozen->Continue();
  std::string log;
  for (int i = 0; i < 200 && log.find("already recorded") == std::string::npos; ++i) {
    std::this_thread::sleep_for(milliseconds(50));
    log = frozen->Stderr();
  }
  EXPECT_NE(log.find("already recorded"), std::string::npos) << log;
  const Row after = Read(id);
  EXPECT_EQ(after.results, 1);
  EXPECT_EQ(after.result_worker, done.result_worker);  // the first result stands
  EXPECT_EQ(after.status, "finished");
  EXPECT_EQ(after.attempts, 2);
}

RIO10_INSTANTIATE_BACKENDS(CrashRecoveryTest);

}  // namespace
}  // namespace rio10
