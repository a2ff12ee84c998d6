// `rio10 worker` as a real process on a real database (SQLite with its store, or PostgreSQL):
// its scoring threads (named rio10-score-*) leave the first CPU to a server's HTTP threads by
// default and use every CPU with --all-cores; both run at nice 10. Read from
// /proc/PID/task/*/status while a job is held (--debug-score-delay-ms) and after it scored.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "eval/dataset/dataset.h"
#include "server/dataset_fingerprint.h"
#include "server/unix_time.h"
#include "submissions/crypto.h"
#include "submissions/deployment_facts.h"
#include "submissions/job_queue.h"
#include "submissions/upload_store.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/leaderboard_fixture.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/process_test_util.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_world.h"
#include "tests/testing/thread_priority.h"

namespace rio10 {
namespace {

using std::chrono::milliseconds;

// "0-2,5" (a Cpus_allowed_list) as a set.
std::set<int> ParseCpuList(const std::string& list) {
  std::set<int> cpus;
  std::istringstream in(list);
  std::string range;
  while (std::getline(in, range, ',')) {
    const std::size_t dash = range.find('-');
    const int first = std::stoi(range.substr(0, dash));
    const int last = dash == std::string::npos ? first : std::stoi(range.substr(dash + 1));
    for (int cpu = first; cpu <= last; ++cpu) cpus.insert(cpu);
  }
  return cpus;
}

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

struct ThreadFacts {
  std::string name;
  std::set<int> cpus;
  int nice = 0;
  int policy = -1;
};

// Every thread of process `pid`: name, allowed CPUs, nice value and scheduling policy.
std::map<pid_t, ThreadFacts> ThreadsOf(pid_t pid) {
  std::map<pid_t, ThreadFacts> threads;
  std::error_code ec;
  const std::filesystem::path tasks = "/proc/" + std::to_string(pid) + "/task";
  for (const auto& entry : std::filesystem::directory_iterator(tasks, ec)) {
    ThreadFacts facts;
    facts.name = ReadFile(entry.path() / "comm");
    if (!facts.name.empty() && facts.name.back() == '\n') facts.name.pop_back();
    std::istringstream status(ReadFile(entry.path() / "status"));
    for (std::string line; std::getline(status, line);) {
      if (line.rfind("Cpus_allowed_list:", 0) == 0) {
        facts.cpus = ParseCpuList(line.substr(line.find_first_not_of(" \t", 18)));
      }
    }
    const std::optional<testing::StatPriority> priority =
        testing::ReadStatPriority(entry.path() / "stat");
    if (facts.name.empty() || !priority) continue;  // the thread ended
    facts.nice = priority->nice;
    facts.policy = priority->policy;
    threads[std::stoi(entry.path().filename().string())] = facts;
  }
  return threads;
}

class VerbWorkerTest : public testing::BackendTest {
 protected:
  void SetUp() override {
    BackendTest::SetUp();
    if (IsSkipped()) return;
    world_ = testing::WriteTestWorld(dir_.path());
    Expected<sql::Database> db = testing::OpenLeaderboardWithUsers(database_);
    ASSERT_TRUE(db.ok()) << db.message();
    db_.emplace(std::move(*db));
    // What `rio10 serve` records at its start: the worker claims only under the same dataset.
    Expected<Dataset> dataset = Dataset::Open(world_.data);
    ASSERT_TRUE(dataset.ok()) << dataset.message();
    Expected<std::string> fingerprint = DatasetFingerprint(*dataset, world_.hidden);
    ASSERT_TRUE(fingerprint.ok()) << fingerprint.message();
    ASSERT_TRUE(
        RecordDeploymentFact(*db_, kDatasetFingerprintKey, *fingerprint, NowSeconds()).ok());
  }

  // A queued val submission of a valid prediction file.
  std::int64_t Queue() {
    const std::string contents = testing::ValPrediction(world_, 0.01);
    const bool postgres = GetParam() == testing::DbBackend::kPostgres;
    Expected<UploadStore> store = postgres ? Expected<UploadStore>(UploadStore::InDatabase())
                                           : UploadStore::Open(dir_ / "store");
    EXPECT_TRUE(store.ok() && store->Put(contents, &*db_).ok());
    const std::int64_t id = testing::EnqueueValSubmission(*db_, contents, NowSeconds());
    EXPECT_NE(id, 0);
    return id;
  }

  std::string StatusOf(std::int64_t id) {
    sql::Query q(db_->Prepare("SELECT status FROM submissions WHERE id = ?1"));
    q.Bind(1, id);
    EXPECT_TRUE(*q.Step());
    return q.GetString(0);
  }

  // Waits (up to 60 s) for submission `id` to reach `status`.
  bool WaitFor(std::int64_t id, const std::string& status) {
    for (int i = 0; i < 3000; ++i) {
      if (StatusOf(id) == status) return true;
      std::this_thread::sleep_for(milliseconds(20));
    }
    return false;
  }

  // Starts a worker (with `extra` flags), holds one job 1.5 s, scores it; returns the threads
  // named rio10-score-* seen while it was held and after it scored, by thread id, and
  // (in `main`) the process's main thread.
  std::map<pid_t, ThreadFacts> ScoringThreads(const std::vector<std::string>& extra,
                                              ThreadFacts& main) {
    std::vector<std::string> args = {"worker",
                                     "--db",
                                     database_,
                                     "--data",
                                     world_.data.string(),
                                     "--hidden-gt",
                                     world_.hidden.string(),
                                     "--quiet",
                                     "--score-threads",
                                     "2",
                                     "--debug-score-delay-ms",
                                     "1500"};
    if (GetParam() == testing::DbBackend::kSqlite) {
      args.insert(args.end(), {"--store", (dir_ / "store").string()});
    }
    args.insert(args.end(), extra.begin(), extra.end());
    const std::int64_t id = Queue();
    testing::ChildProcess worker(args, dir_ / ("worker" + std::to_string(++runs_)));
    std::map<pid_t, ThreadFacts> scoring;
    const auto collect = [&] {
      for (const auto& [tid, facts] : ThreadsOf(worker.pid())) {
        if (tid == worker.pid()) main = facts;
        if (facts.name.rfind("rio10-score-", 0) == 0) scoring[tid] = facts;
      }
    };
    EXPECT_TRUE(WaitFor(id, "running")) << worker.Stderr();
    collect();  // the pool's thread holds the job
    EXPECT_TRUE(WaitFor(id, "finished")) << worker.Stderr();
    collect();  // TBB's worker keeps its name and priority once it joined the job
    EXPECT_EQ(worker.Terminate(), 0) << worker.Stderr();
    return scoring;
  }

  testing::TestWorld world_;
  std::optional<sql::Database> db_;
  int runs_ = 0;
};

TEST_P(VerbWorkerTest, ScoringLeavesTheFirstCpuUnlessAllCores) {
  const std::set<int> allowed = testing::AllowedCpus();
  if (allowed.size() < 2) GTEST_SKIP() << "one CPU allowed: there is no first core to leave";
  std::set<int> off_first = allowed;
  off_first.erase(off_first.begin());
  for (const bool all_cores : {false, true}) {
    SCOPED_TRACE(all_cores ? "--all-cores" : "default");
    ThreadFacts main;
    const std::map<pid_t, ThreadFacts> scoring = ScoringThreads(
        all_cores ? std::vector<std::string>{"--all-cores"} : std::vector<std::string>{}, main);
    ASSERT_FALSE(scoring.empty()) << "no thread named rio10-score-*";
    EXPECT_EQ(main.cpus, allowed) << "the main thread keeps every CPU";
    EXPECT_EQ(main.nice, getpriority(PRIO_PROCESS, 0)) << "the main thread keeps its nice value";
    for (const auto& [tid, facts] : scoring) {
      EXPECT_EQ(facts.cpus, all_cores ? allowed : off_first) << facts.name << " " << tid;
      EXPECT_EQ(facts.nice, 10) << facts.name << " " << tid;
      if (!all_cores) {
        EXPECT_EQ(facts.policy, SCHED_BATCH) << facts.name << " " << tid;
      }
    }
  }
}

RIO10_INSTANTIATE_BACKENDS(VerbWorkerTest);

}  // namespace
}  // namespace rio10
