// The scoring pool over a real database (an SQLite file and store, or a PostgreSQL database
// holding the uploads) with a stand-in scorer: every queued job is scored exactly once,
// failures become reasons, Stop finishes the job in progress and leaves the rest queued, jobs
// of expired leases or dead processes are taken over, and every thread that scores (TBB's
// workers too) runs at the scoring priority.
#include "server/worker_pool.h"

#include <gtest/gtest.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "server/unix_time.h"
#include "submissions/crypto.h"
#include "submissions/upload_store.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/leaderboard_fixture.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/thread_priority.h"

namespace rio10 {
namespace {

class WorkerPoolTest : public testing::BackendTest {
 protected:
  void SetUp() override {
    BackendTest::SetUp();
    if (IsSkipped()) return;
    options_.db_path = database_;
    options_.store_dir = dir_ / "store";
    options_.poll_interval_ms = 10;
    options_.quiet = true;
    Expected<sql::Database> db = testing::OpenLeaderboardWithUsers(options_.db_path);
    ASSERT_TRUE(db.ok()) << db.message();
    db_.emplace(std::move(*db));
    if (GetParam() == testing::DbBackend::kPostgres) {
      store_.emplace(UploadStore::InDatabase());
      return;
    }
    Expected<UploadStore> store = UploadStore::Open(options_.store_dir);
    ASSERT_TRUE(store.ok()) << store.message();
    store_.emplace(std::move(*store));
  }

  // A queued submission whose stored file is `contents` (not stored when `store` is false).
  std::int64_t Queue(const std::string& contents, bool store = true) {
    if (store) {
      EXPECT_TRUE(store_->Put(contents, &*db_).ok());
    }
    const std::int64_t id = testing::EnqueueValSubmission(*db_, contents, NowSeconds());
    EXPECT_NE(id, 0);
    return id;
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

  WorkerPoolOptions options_;
  std::optional<sql::Database> db_;
  std::optional<UploadStore> store_;
  std::mutex mutex_;
  std::map<std::int64_t, int> calls_;
};

TEST_P(WorkerPoolTest, ScoresEveryQueuedJobExactlyOnce) {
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

TEST_P(WorkerPoolTest, AScorerErrorOrAMissingFileFailsTheJobWithAReason) {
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

TEST_P(WorkerPoolTest, StopFinishesTheJobInProgressAndLeavesTheRestQueued) {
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

TEST_P(WorkerPoolTest, TakesOverAJobWhoseLeaseExpired) {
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

TEST_P(WorkerPoolTest, RequeuesOnlyJobsOfDeadProcessesOfThisHost) {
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

// What a thread reported about itself while it ran scoring work.
struct ScoringThread {
  pid_t tid = 0;
  int policy = -1;       // sched_getscheduler
  int nice = 0;          // getpriority
  std::set<int> cpus;    // sched_getaffinity
  int stat_policy = -1;  // /proc/self/task/TID/stat, field 41
  int stat_nice = 0;     // field 19
};

ScoringThread DescribeThisThread() {
  ScoringThread thread;
  thread.tid = gettid();
  thread.policy = sched_getscheduler(0);
  errno = 0;
  thread.nice = getpriority(PRIO_PROCESS, static_cast<id_t>(thread.tid));
  thread.cpus = testing::AllowedCpus();
  const std::optional<testing::StatPriority> stat =
      testing::ReadStatPriority("/proc/self/task/" + std::to_string(thread.tid) + "/stat");
  if (stat) {
    thread.stat_nice = stat->nice;
    thread.stat_policy = stat->policy;
  }
  return thread;
}

// Runs `work` on two threads at once (each iteration waits, up to 20 s, for the other), as
// tbb::parallel_for in the caller's task arena: what the real scorer does per frame.
void OnTwoThreads(const std::function<void()>& work) {
  std::mutex mutex;
  std::set<pid_t> seen;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  tbb::parallel_for(
      tbb::blocked_range<int>(0, 2, 1),
      [&](const tbb::blocked_range<int>&) {
        work();
        {
          const std::lock_guard<std::mutex> lock(mutex);
          seen.insert(gettid());
        }
        for (;;) {
          {
            const std::lock_guard<std::mutex> lock(mutex);
            if (seen.size() >= 2) return;
          }
          if (std::chrono::steady_clock::now() > deadline) return;
          std::this_thread::yield();
        }
      },
      tbb::simple_partitioner());
}

TEST_P(WorkerPoolTest, EveryThreadThatScoresRunsAtTheScoringPriority) {
  const std::set<int> allowed = testing::AllowedCpus();
  if (allowed.size() < 2) {
    GTEST_SKIP() << "one CPU allowed: no core to leave to the HTTP threads, and no second "
                    "thread to score on";
  }
  // TBB's workers exist before the pool starts, started by a thread at normal priority (as at
  // `rio10 serve` start-up, where the ground truth loads in parallel). An earlier case lowered
  // them: back to normal (raising the nice value needs root; as a user only the first case
  // starts from there).
  OnTwoThreads([&] {
    sched_param normal{};
    (void)sched_setscheduler(0, SCHED_OTHER, &normal);
    (void)setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 0);
    cpu_set_t all;
    CPU_ZERO(&all);
    for (const int cpu : allowed) CPU_SET(cpu, &all);
    (void)sched_setaffinity(0, sizeof(all), &all);
  });
  std::mutex mutex;
  std::vector<ScoringThread> threads;
  std::map<std::int64_t, std::set<pid_t>> tids_of_job;
  const Scorer scorer = [&](const ClaimedJob& job, const std::string&) -> Expected<JobResult> {
    OnTwoThreads([&] {
      const ScoringThread self = DescribeThisThread();
      const std::lock_guard<std::mutex> lock(mutex);
      threads.push_back(self);
      tids_of_job[job.submission_id].insert(self.tid);
    });
    JobResult result;
    result.summary_json = R"({"metrics": {}})";
    return result;
  };
  // Two jobs one after the other: a TBB worker joins the arena again for the second.
  const std::int64_t first = Queue("score 0.5");
  const std::int64_t second = Queue("score 0.6");
  options_.score_threads = 2;
  Expected<std::unique_ptr<WorkerPool>> pool = WorkerPool::Start(options_, scorer);
  ASSERT_TRUE(pool.ok()) << pool.message();
  ASSERT_TRUE(WaitDrained());
  (*pool)->Stop();
  EXPECT_EQ(StatusOf(first), "finished:1:");
  EXPECT_EQ(StatusOf(second), "finished:1:");
  const std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(tids_of_job.size(), 2u);
  for (const auto& [job, tids] : tids_of_job) {
    EXPECT_EQ(tids.size(), 2u) << "job " << job << " ran on the pool's thread and a TBB worker";
  }
  std::set<int> off_first = allowed;
  off_first.erase(off_first.begin());
  for (const ScoringThread& t : threads) {
    EXPECT_EQ(t.policy, SCHED_BATCH) << "thread " << t.tid;
    EXPECT_EQ(t.stat_policy, SCHED_BATCH) << "thread " << t.tid;
    EXPECT_EQ(t.nice, 10) << "thread " << t.tid;
    EXPECT_EQ(t.stat_nice, 10) << "thread " << t.tid;
    EXPECT_EQ(t.cpus, off_first) << "thread " << t.tid << " may run on the first CPU";
  }
}

RIO10_INSTANTIATE_BACKENDS(WorkerPoolTest);

}  // namespace
}  // namespace rio10
