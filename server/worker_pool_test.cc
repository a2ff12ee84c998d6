// The scoring pool over a real SQLite file and store with a stand-in scorer: every queued job
// is scored exactly once, failures become reasons, Stop finishes the job in progress and
// leaves the rest queued, and jobs of expired leases or dead processes are taken over.
#include "server/worker_pool.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <map>
#include <mutex>
#include <thread>

#include "server/unix_time.h"
#include "submissions/upload_store.h"
#include "submissions/crypto.h"
#include "tests/testing/leaderboard_fixture.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

class WorkerPoolTest : public ::testing::Test {
 protected:
  void SetUp() override {
    options_.db_path = dir_ / "lb.sqlite";
    options_.store_dir = dir_ / "store";
    options_.poll_interval_ms = 10;
    options_.quiet = true;
    Expected<sql::Database> db = testing::OpenLeaderboardWithUsers(options_.db_path);
    ASSERT_TRUE(db.ok()) << db.message();
    db_.emplace(std::move(*db));
    Expected<UploadStore> store = UploadStore::Open(options_.store_dir);
    ASSERT_TRUE(store.ok()) << store.message();
    store_.emplace(std::move(*store));
  }

  // A queued submission whose stored file is `contents` (not stored when `store` is false).
  std::int64_t Queue(const std::string& contents, bool store = true) {
    NewSubmission s;
    s.user_id = 1;
    s.split = "val";
    s.method = "m";
    s.content_sha256 = Sha256Hex(contents);
    s.file_name = "pred.txt";
    s.validation_json = "{}";
    if (store) {
      EXPECT_TRUE(store_->Put(contents).ok());
    }
    Expected<EnqueueOutcome> outcome = EnqueueSubmission(*db_, s, NowSeconds(), {100, 100});
    EXPECT_TRUE(outcome.ok() && outcome->id);
    return outcome.ok() ? outcome->id.value_or(0) : 0;
  }

  // Scores "score X" files; counts the calls per submission.
  Scorer CountingScorer() {
    return [this](const ClaimedJob& job, const std::string& contents) -> Expected<JobResult> {
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        ++calls_[job.submission_id];
      }
      if (contents.rfind("score ", 0) != 0) return Error{"not a score file: " + job.file_name};
      JobResult result;
      result.summary_json = R"({"metrics": {"e_a_0.05m_5deg": )" + contents.substr(6) + "}}";
      result.summary_text = contents;
      return result;
    };
  }

  std::string StatusOf(std::int64_t id) {
    sql::Query q(db_->Prepare(
        "SELECT status || ':' || attempts || ':' || COALESCE(reason, '') FROM submissions "
        "WHERE id = ?1"));
    q.Bind(1, id);
    EXPECT_TRUE(*q.Step());
    return q.GetString(0);
  }

  std::int64_t Count(const std::string& where) {
    sql::Query q(db_->Prepare("SELECT COUNT(*) FROM submissions WHERE " + where));
    EXPECT_TRUE(*q.Step());
    return q.GetInt64(0);
  }

  // Waits (up to 20 s) until no job is queued or running.
  bool WaitDrained() {
    for (int i = 0; i < 2000; ++i) {
      if (Count("status IN ('queued', 'running')") == 0) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

  std::map<std::int64_t, int> Calls() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return calls_;
  }

  testing::TempDir dir_;
  WorkerPoolOptions options_;
  std::optional<sql::Database> db_;
  std::optional<UploadStore> store_;
  std::mutex mutex_;
  std::map<std::int64_t, int> calls_;
};

TEST_F(WorkerPoolTest, ScoresEveryQueuedJobExactlyOnce) {
  std::vector<std::int64_t> ids;
  for (int i = 0; i < 8; ++i) ids.push_back(Queue("score 0." + std::to_string(i)));
  options_.threads = 3;
  Expected<std::unique_ptr<WorkerPool>> pool = WorkerPool::Start(options_, CountingScorer());
  ASSERT_TRUE(pool.ok()) << pool.message();
  ASSERT_TRUE(WaitDrained());
  (*pool)->Stop();
  const std::map<std::int64_t, int> calls = Calls();
  ASSERT_EQ(calls.size(), ids.size());
  for (const std::int64_t id : ids) {
    EXPECT_EQ(calls.at(id), 1) << "submission " << id;
    EXPECT_EQ(StatusOf(id), "finished:1:");
  }
  sql::Query q(db_->Prepare("SELECT COUNT(*) FROM results"));
  ASSERT_TRUE(*q.Step());
  EXPECT_EQ(q.GetInt64(0), 8);
  EXPECT_EQ((*pool)->jobs_finished(), 8);
  EXPECT_EQ((*pool)->jobs_failed(), 0);
  EXPECT_EQ((*pool)->busy(), 0);
}

TEST_F(WorkerPoolTest, AScorerErrorOrAMissingFileFailsTheJobWithAReason) {
  const std::int64_t bad = Queue("garbage");
  const std::int64_t missing = Queue("score 0.5", /*store=*/false);
  Expected<std::unique_ptr<WorkerPool>> pool = WorkerPool::Start(options_, CountingScorer());
  ASSERT_TRUE(pool.ok()) << pool.message();
  ASSERT_TRUE(WaitDrained());
  (*pool)->Stop();
  EXPECT_EQ(StatusOf(bad), "failed:1:not a score file: pred.txt");
  EXPECT_NE(StatusOf(missing).find("no longer readable on the server"), std::string::npos);
  EXPECT_EQ(Calls().count(missing), 0u);  // the scorer never saw it
  EXPECT_EQ((*pool)->jobs_failed(), 2);
  EXPECT_EQ((*pool)->jobs_finished(), 0);
}

TEST_F(WorkerPoolTest, StopFinishesTheJobInProgressAndLeavesTheRestQueued) {
  const std::int64_t first = Queue("score 0.1");
  const std::int64_t second = Queue("score 0.2");
  const std::int64_t third = Queue("score 0.3");
  options_.debug_score_delay_ms = 400;
  Expected<std::unique_ptr<WorkerPool>> pool = WorkerPool::Start(options_, CountingScorer());
  ASSERT_TRUE(pool.ok()) << pool.message();
  for (int i = 0; i < 500 && (*pool)->busy() == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ((*pool)->busy(), 1);
  (*pool)->Stop();
  EXPECT_EQ((*pool)->busy(), 0);
  EXPECT_EQ(StatusOf(first), "finished:1:");
  EXPECT_EQ(StatusOf(second), "queued:0:");
  EXPECT_EQ(StatusOf(third), "queued:0:");
  EXPECT_EQ(Calls().size(), 1u);
  (*pool)->Stop();  // a second Stop is harmless
}

TEST_F(WorkerPoolTest, TakesOverAJobWhoseLeaseExpired) {
  const std::int64_t id = Queue("score 0.7");
  QueueOptions queue;
  queue.lease_s = 10;
  // A worker on another host claimed it long ago and went silent.
  Expected<std::optional<ClaimedJob>> stale =
      ClaimNextJob(*db_, "elsewhere:1:worker-0-x", NowSeconds() - 1000, queue);
  ASSERT_TRUE(stale.ok() && stale->has_value());
  ASSERT_EQ(StatusOf(id), "running:1:");
  options_.queue = queue;
  Expected<std::unique_ptr<WorkerPool>> pool = WorkerPool::Start(options_, CountingScorer());
  ASSERT_TRUE(pool.ok()) << pool.message();
  ASSERT_TRUE(WaitDrained());
  (*pool)->Stop();
  EXPECT_EQ(StatusOf(id), "finished:2:");
  EXPECT_EQ(Calls().at(id), 1);
}

TEST_F(WorkerPoolTest, RequeuesOnlyJobsOfDeadProcessesOfThisHost) {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  ASSERT_GT(child, 0);
  ASSERT_EQ(waitpid(child, nullptr, 0), child);  // now a pid of no process
  const std::string mine = MakeLeaseOwner("test", 0);
  const std::string host = mine.substr(0, mine.find(':'));
  EXPECT_EQ(mine.rfind(host + ":" + std::to_string(getpid()) + ":test-0-", 0), 0u);
  const std::string dead = host + ":" + std::to_string(child) + ":worker-0-abcd";
  const std::string other_host = "not-" + host + ":" + std::to_string(child) + ":worker-0-abcd";
  std::map<std::string, std::int64_t> job_of;
  for (const std::string& owner : {dead, mine, other_host}) {
    job_of[owner] = Queue("score 0." + std::to_string(job_of.size()));
    Expected<std::optional<ClaimedJob>> claimed = ClaimNextJob(*db_, owner, NowSeconds(), {});
    ASSERT_TRUE(claimed.ok() && claimed->has_value());
  }
  Expected<int> requeued = RequeueJobsOfDeadProcesses(*db_, {});
  ASSERT_TRUE(requeued.ok()) << requeued.message();
  EXPECT_EQ(*requeued, 1);
  EXPECT_EQ(StatusOf(job_of[dead]), "queued:1:");
  EXPECT_EQ(StatusOf(job_of[mine]), "running:1:");        // alive
  EXPECT_EQ(StatusOf(job_of[other_host]), "running:1:");  // its lease decides
}

}  // namespace
}  // namespace rio10
