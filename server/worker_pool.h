// Scoring workers: threads that claim jobs from the leaderboard database (job_queue.h), score
// them with a Scorer and record the result exactly once. Used inside `rio10 serve` and by
// `rio10 worker` processes; any number of both can run against one database and store.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "metrics/base/expected.h"
#include "submissions/job_queue.h"
#include "submissions/sql_db.h"
#include "submissions/upload_store.h"

namespace rio10 {

// Scores the stored file of a claimed job. An Error's message becomes the submission's
// `reason`, so it must be safe to show the user (never test ground truth).
using Scorer =
    std::function<Expected<JobResult>(const ClaimedJob& job, const std::string& contents)>;

struct WorkerPoolOptions {
  std::filesystem::path db_path;    // an SQLite file or a postgresql:// URI
  std::filesystem::path store_dir;  // SQLite only: PostgreSQL keeps the uploads
  // When set (`rio10 worker`): jobs are claimed only while the database's dataset fingerprint
  // (recorded by `rio10 serve`, dataset_fingerprint.h) equals it.
  std::string dataset_fingerprint;
  int threads = 1;
  // Threads per job (--score-threads): each job runs in a task arena of this concurrency, and
  // every thread that joins it (TBB's workers too) runs at the scoring priority below.
  int score_threads = 1;
  QueueOptions queue;
  int poll_interval_ms = 200;
  // The cap on inflating a stored upload: the --max-text-mb it was validated under.
  std::size_t max_text_bytes = kDefaultMaxUploadTextBytes;
  int debug_score_delay_ms = 0;  // tests: hold each job this long before scoring
  std::string role = "worker";   // part of the lease owner id
  // Scoring threads (and TBB's workers in a job's arena) avoid the first allowed CPU and run
  // SCHED_BATCH (always nice 10).
  bool leave_core_for_http = true;
  bool quiet = false;  // no log lines on stderr
};

// "host:pid:role-N-nonce": the lease owner id of one worker thread.
std::string MakeLeaseOwner(std::string_view role, int index);

// Re-queues running jobs whose lease owner is a process of this host that no longer exists
// (a killed server or worker), without waiting for the lease to end.
Expected<int> RequeueJobsOfDeadProcesses(sql::Database& db, const QueueOptions& options);

class WorkerPool {
 public:
  static Expected<std::unique_ptr<WorkerPool>> Start(const WorkerPoolOptions& options,
                                                     Scorer scorer);
  ~WorkerPool();  // Stop()
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Finishes the jobs in progress and joins the threads.
  void Stop();
  std::int64_t jobs_finished() const;
  std::int64_t jobs_failed() const;
  int busy() const;  // threads scoring right now

 private:
  WorkerPool() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rio10
