#include "server/worker_pool.h"

#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sys/resource.h>
#include <tbb/task_arena.h>
#include <tbb/task_scheduler_observer.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "server/accounts.h"
#include "server/dataset_fingerprint.h"
#include "server/unix_time.h"
#include "submissions/crypto.h"
#include "submissions/deployment_facts.h"
#include "submissions/leaderboard_db.h"
#include "submissions/upload_store.h"

namespace rio10 {
namespace {

constexpr int kScoringNice = 10;
constexpr std::int64_t kFingerprintRecheckS = 10;
constexpr int kRecordRetries = 5;

// Where scoring may run with `leave_core`: every CPU the calling thread may use but the first
// (left to the HTTP threads); nullopt when all of them (one CPU, or no `leave_core`).
std::optional<cpu_set_t> ScoringCpus(bool leave_core) {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (!leave_core || sched_getaffinity(0, sizeof(allowed), &allowed) != 0 ||
      CPU_COUNT(&allowed) < 2) {
    return std::nullopt;
  }
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &allowed)) {
      CPU_CLR(cpu, &allowed);
      break;
    }
  }
  return allowed;
}

// Scoring is CPU-bound: it must not take the cores from the HTTP threads of this process or
// host (docs/PERFORMANCE.md, "The board never waits for scoring"). Per thread (Linux; the
// threads a scoring thread starts inherit it, TBB's workers get it from ScoringArena): nice 10,
// with `leave_core` under SCHED_BATCH (never preempts on wake-up) and on `cpus` (ScoringCpus:
// computed once, so a TBB worker joining again keeps the same set), so one core runs no
// scoring whatever the scoring does. None needs a privilege; a failure costs only latency.
std::vector<std::string> LowerScoringPriority(bool leave_core,
                                              const std::optional<cpu_set_t>& cpus) {
  std::vector<std::string> failures;
  const pid_t tid = gettid();
  sched_param batch{};
  if (leave_core && sched_setscheduler(tid, SCHED_BATCH, &batch) != 0) {
    failures.push_back("SCHED_BATCH");
  }
  if (setpriority(PRIO_PROCESS, static_cast<id_t>(tid), kScoringNice) != 0) {
    failures.push_back("nice " + std::to_string(kScoringNice));
  }
  if (cpus && sched_setaffinity(tid, sizeof(*cpus), &*cpus) != 0) {
    failures.push_back("CPU affinity");
  }
  return failures;
}

// Thread names (`top -H`, /proc/PID/task/*/comm): "rio10-score-N" for the pool's threads,
// this for TBB's workers that joined a job's arena. At most 15 characters.
constexpr const char* kTbbScoringThreadName = "rio10-score-tbb";

void NameThisThread(const std::string& name) {
  (void)pthread_setname_np(pthread_self(), name.substr(0, 15).c_str());
}

// The task arena a pool thread runs its jobs in. TBB's worker threads are started by TBB's own
// pool (at `rio10 serve` start-up, by the ground truth loading at normal priority), so they
// inherit nothing from the scoring thread: each takes the scoring priority as it joins. A
// worker keeps it afterwards (raising a nice value back needs a privilege); no HTTP request
// runs TBB work.
class ScoringArena : public tbb::task_scheduler_observer {
 public:
  ScoringArena(int threads, bool leave_core, const std::optional<cpu_set_t>& cpus)
      : tbb::task_scheduler_observer(arena_),
        arena_(threads),
        leave_core_(leave_core),
        cpus_(cpus) {
    observe(true);
  }
  ~ScoringArena() override { observe(false); }
  ScoringArena(const ScoringArena&) = delete;
  ScoringArena& operator=(const ScoringArena&) = delete;

  template <typename F>
  void Run(F&& work) {
    arena_.execute(std::forward<F>(work));
  }

  // The scoring thread failed the same way and logged it.
  void on_scheduler_entry(bool is_worker) override {
    if (!is_worker) return;
    (void)LowerScoringPriority(leave_core_, cpus_);
    NameThisThread(kTbbScoringThreadName);
  }

 private:
  tbb::task_arena arena_;
  const bool leave_core_;
  const std::optional<cpu_set_t> cpus_;
};

std::string HostName() {
  char name[256] = {};
  if (gethostname(name, sizeof(name) - 1) != 0) return "localhost";
  std::string host(name);
  for (char& c : host) {
    if (c == ':') c = '_';
  }
  return host;
}

}  // namespace

std::string MakeLeaseOwner(std::string_view role, int index) {
  std::string owner = HostName();
  owner.append(":").append(std::to_string(getpid())).append(":");
  owner.append(role).append("-").append(std::to_string(index)).append("-");
  owner.append(RandomHexToken(4));
  return owner;
}

Expected<int> RequeueJobsOfDeadProcesses(sql::Database& db, const QueueOptions& options) {
  Expected<std::vector<std::string>> owners = RunningOwners(db);
  if (!owners.ok()) return owners.error();
  const std::string host = HostName();
  int requeued = 0;
  for (const std::string& owner : *owners) {
    const std::size_t first = owner.find(':');
    const std::size_t second = owner.find(':', first + 1);
    if (first == std::string::npos || second == std::string::npos) continue;
    if (owner.substr(0, first) != host) continue;  // another machine: its lease decides
    const long pid = std::strtol(owner.c_str() + first + 1, nullptr, 10);
    if (pid <= 0) continue;
    if (kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive
    Expected<int> changed = RequeueOwner(db, owner, options);
    if (!changed.ok()) return changed.error();
    requeued += *changed;
  }
  return requeued;
}

struct WorkerPool::Impl {
  WorkerPoolOptions options;
  Scorer scorer;
  UploadStore store;
  const std::optional<cpu_set_t> scoring_cpus;  // of the thread that started the pool
  std::vector<std::thread> threads;
  std::mutex mutex;
  std::condition_variable wake;
  bool stopping = false;
  std::atomic<std::int64_t> finished{0};
  std::atomic<std::int64_t> failed{0};
  std::atomic<int> busy{0};

  Impl(WorkerPoolOptions o, Scorer s, UploadStore st)
      : options(std::move(o)),
        scorer(std::move(s)),
        store(std::move(st)),
        scoring_cpus(ScoringCpus(options.leave_core_for_http)) {}

  void Log(const std::string& line) {
    if (!options.quiet) std::fprintf(stderr, "%s\n", line.c_str());
  }

  // Waits up to `ms`; true when stopping.
  bool SleepOrStop(int ms) {
    std::unique_lock<std::mutex> lock(mutex);
    return wake.wait_for(lock, std::chrono::milliseconds(ms), [&] { return stopping; });
  }
  bool Stopping() {
    std::lock_guard<std::mutex> lock(mutex);
    return stopping;
  }

  void Run(int index) {
    const std::string owner = MakeLeaseOwner(options.role, index);
    for (const std::string& failed :
         LowerScoringPriority(options.leave_core_for_http, scoring_cpus)) {
      Log("worker " + owner + ": cannot lower the scoring priority (" + failed + ")");
    }
    NameThisThread("rio10-score-" + std::to_string(index));
    ScoringArena arena(std::max(1, options.score_threads), options.leave_core_for_http,
                       scoring_cpus);
    std::optional<sql::Database> db;
    std::int64_t fingerprint_checked_s = 0;
    std::string refusal;  // the last reason not to claim, logged once
    while (!Stopping()) {
      // (Re)connects: at start, and after the database restarted.
      if (!db || db->Broken()) {
        db.reset();
        Expected<sql::Database> opened = OpenLeaderboardDatabase(options.db_path);
        if (!opened.ok()) {
          Log("worker " + owner + ": " + opened.message());
          if (SleepOrStop(options.poll_interval_ms * 5)) return;
          continue;
        }
        db.emplace(std::move(*opened));
      }
      if (NowSeconds() - fingerprint_checked_s >= kFingerprintRecheckS) {
        Status same = CheckFingerprint(*db);
        if (!same.ok()) {
          if (same.message() != refusal)
            Log("worker " + owner + ": not claiming jobs: " + same.message());
          refusal = same.message();
          if (SleepOrStop(options.poll_interval_ms * 5)) return;
          continue;
        }
        refusal.clear();
        fingerprint_checked_s = NowSeconds();
      }
      Expected<std::optional<ClaimedJob>> claimed =
          ClaimNextJob(*db, owner, NowSeconds(), options.queue);
      if (!claimed.ok()) {
        Log("worker " + owner + ": cannot claim a job: " + claimed.message());
        if (SleepOrStop(options.poll_interval_ms * 5)) return;
        continue;
      }
      if (!claimed->has_value()) {
        if (SleepOrStop(options.poll_interval_ms)) return;
        continue;
      }
      busy.fetch_add(1);
      Process(*db, owner, **claimed, arena);
      busy.fetch_sub(1);
    }
  }

  Status CheckFingerprint(sql::Database& db) {
    if (options.dataset_fingerprint.empty()) return OkStatus();
    Expected<std::optional<std::string>> recorded = ReadDeploymentFact(db, kDatasetFingerprintKey);
    if (!recorded.ok()) return recorded.error();
    if (!recorded->has_value()) {
      return Error{"no `rio10 serve` has recorded its dataset in " + db.location() + " yet"};
    }
    if (**recorded != options.dataset_fingerprint) {
      return Error{"this worker's --data/--hidden-gt differ from those of `rio10 serve` (" +
                   FingerprintDifferences(options.dataset_fingerprint, **recorded) +
                   "): give every process the same dataset, depth maps and ground truth"};
    }
    return OkStatus();
  }

  // Records a result, reconnecting after a database restart (a few tries, then the lease
  // ends and another attempt scores the job again).
  Expected<RecordOutcome> Record(sql::Database& db, const ClaimedJob& job, const std::string& owner,
                                 const JobResult& result) {
    Expected<RecordOutcome> recorded =
        RecordResult(db, job.submission_id, owner, result, NowSeconds());
    for (int attempt = 0; attempt < kRecordRetries && !recorded.ok() && db.Broken(); ++attempt) {
      if (SleepOrStop(1000)) break;
      Expected<sql::Database> reopened = OpenLeaderboardDatabase(options.db_path);
      if (!reopened.ok()) continue;
      db = std::move(*reopened);
      recorded = RecordResult(db, job.submission_id, owner, result, NowSeconds());
    }
    return recorded;
  }

  void Process(sql::Database& db, const std::string& owner, const ClaimedJob& job,
               ScoringArena& arena) {
    // Keeps the lease alive while scoring runs (its own connection: this thread is busy).
    std::mutex beat_mutex;
    std::condition_variable beat_wake;
    bool done = false;
    std::thread heartbeat([&] {
      std::optional<sql::Database> beat_db;
      const auto period =
          std::chrono::seconds(std::max<std::int64_t>(1, options.queue.lease_s / 3));
      std::unique_lock<std::mutex> lock(beat_mutex);
      do {
        if (!beat_db || beat_db->Broken()) {
          beat_db.reset();
          Expected<sql::Database> opened = OpenLeaderboardDatabase(options.db_path);
          if (opened.ok()) beat_db.emplace(std::move(*opened));
        }
        if (beat_db) {
          (void)RenewLease(*beat_db, job.submission_id, owner, NowSeconds(), options.queue);
        }
      } while (!beat_wake.wait_for(lock, period, [&] { return done; }));
    });
    if (options.debug_score_delay_ms > 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(options.debug_score_delay_ms));
    }
    Expected<std::string> contents = store.Get(job.content_sha256, &db);
    Expected<JobResult> result = Error{
        "the uploaded file is no longer readable on the server; upload it again (this did not "
        "use your quota)"};
    if (contents.ok()) arena.Run([&] { result = scorer(job, *contents); });
    {
      std::lock_guard<std::mutex> lock(beat_mutex);
      done = true;
    }
    beat_wake.notify_all();
    heartbeat.join();
    if (!contents.ok())
      Log("submission " + std::to_string(job.submission_id) + ": " + contents.message());
    const std::int64_t now = NowSeconds();
    if (result.ok()) {
      Expected<RecordOutcome> recorded = Record(db, job, owner, *result);
      if (!recorded.ok()) {
        // Left running: the lease ends and another attempt records it.
        Log("submission " + std::to_string(job.submission_id) +
            ": cannot record the result: " + recorded.message());
        return;
      }
      finished.fetch_add(1);
      Log("submission " + std::to_string(job.submission_id) + " scored by " + owner +
          (*recorded == RecordOutcome::kAlreadyRecorded ? " (already recorded)" : ""));
    } else {
      Status failed_status = FailJob(db, job.submission_id, result.message(), now);
      failed.fetch_add(1);
      Log("submission " + std::to_string(job.submission_id) + " failed: " + result.message() +
          (failed_status.ok() ? "" : " (not recorded: " + failed_status.message() + ")"));
    }
  }
};

Expected<std::unique_ptr<WorkerPool>> WorkerPool::Start(const WorkerPoolOptions& options,
                                                        Scorer scorer) {
  Expected<UploadStore> store =
      IsPostgresLocation(options.db_path)
          ? Expected<UploadStore>(UploadStore::InDatabase(options.max_text_bytes))
          : UploadStore::Open(options.store_dir, options.max_text_bytes);
  if (!store.ok()) return store.error();
  {
    Expected<sql::Database> db = OpenLeaderboardDatabase(options.db_path);
    if (!db.ok()) return db.error();
    if (!options.dataset_fingerprint.empty()) {
      // A recorded fingerprint that differs refuses the start; a missing one (serve not
      // started yet) is waited for by the threads.
      Expected<std::optional<std::string>> recorded =
          ReadDeploymentFact(*db, kDatasetFingerprintKey);
      if (!recorded.ok()) return recorded.error();
      if (recorded->has_value() && **recorded != options.dataset_fingerprint) {
        return Error{
            "refusing to claim jobs: this worker's --data/--hidden-gt differ from "
            "those `rio10 serve` recorded in " +
            db->location() + " (" +
            FingerprintDifferences(options.dataset_fingerprint, **recorded) +
            "): give every process the same dataset, depth maps and ground truth"};
      }
    }
    Expected<int> requeued = RequeueJobsOfDeadProcesses(*db, options.queue);
    if (!requeued.ok()) return requeued.error();
    if (*requeued > 0 && !options.quiet) {
      std::fprintf(stderr, "re-queued %d job(s) of processes that stopped while scoring\n",
                   *requeued);
    }
  }
  std::unique_ptr<WorkerPool> pool(new WorkerPool());
  pool->impl_ = std::make_unique<Impl>(options, std::move(scorer), std::move(*store));
  for (int i = 0; i < options.threads; ++i) {
    pool->impl_->threads.emplace_back([impl = pool->impl_.get(), i] { impl->Run(i); });
  }
  return pool;
}

WorkerPool::~WorkerPool() { Stop(); }

void WorkerPool::Stop() {
  if (!impl_) return;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->stopping = true;
  }
  impl_->wake.notify_all();
  for (std::thread& thread : impl_->threads) {
    if (thread.joinable()) thread.join();
  }
}

std::int64_t WorkerPool::jobs_finished() const { return impl_->finished.load(); }
std::int64_t WorkerPool::jobs_failed() const { return impl_->failed.load(); }
int WorkerPool::busy() const { return impl_->busy.load(); }

}  // namespace rio10
