// The scoring queue, kept in the submissions table of the leaderboard database (schema in
// schemas/migrations/). Any number of processes and threads claim jobs concurrently:
//   queued --Claim (UPDATE ... RETURNING, attempts+1, lease; PostgreSQL: the row picked FOR
//            UPDATE SKIP LOCKED)--> running
//   running --RecordResult (INSERT ... ON CONFLICT DO NOTHING keyed by submission id)--> finished
//   running --FailJob (a reason the user can act on)--> failed
//   running, lease expired or owner dead --Requeue--> queued (or failed after max attempts)
// A kill -9 at any moment leaves either no result (the job is re-queued when its lease ends)
// or exactly one (the result row and the status change commit together).
// Times are Unix seconds, passed in so tests control the clock.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "eval/formats/pose_file.h"
#include "metrics/base/expected.h"
#include "submissions/sql_db.h"

namespace rio10 {

struct NewSubmission {
  std::int64_t user_id = 0;
  std::string split;  // "val" or "test"
  std::string method;
  std::string description;
  std::string paper_url;
  std::string code_url;
  bool is_public = false;
  std::string content_sha256;  // the object in the UploadStore
  std::string file_name;
  PoseConvention convention = PoseConvention::kCameraToWorld;  // how the worker reads the file
  std::string validation_json;                                 // the report at acceptance
};

struct SubmissionLimits {
  int test_per_day = 3;         // test submissions per user per UTC day (failed ones excluded)
  int concurrent_per_user = 2;  // queued + running submissions per user
};

struct EnqueueOutcome {
  std::optional<std::int64_t> id;  // set when accepted
  enum class Refusal { kNone, kDailyQuota, kConcurrentJobs } refusal = Refusal::kNone;
  std::string message;  // for refusals: the limit, the count and when to retry
  std::int64_t retry_after_s = 0;
};

// The limits of EnqueueSubmission checked without inserting: a refusal, or an outcome without
// id or refusal when `user_id` may submit to `split` now. TakeUpload asks before it compresses
// and stores the file, so that most refusals cost nothing (EnqueueSubmission checks again,
// atomically; the uploads it refuses are discarded).
Expected<EnqueueOutcome> CheckSubmissionLimits(sql::Database& db, std::int64_t user_id,
                                               const std::string& split, std::int64_t now_s,
                                               const SubmissionLimits& limits);

// Work done inside EnqueueSubmission's transaction once the limits pass, before the insert (the
// upload's bytes: UploadStore::Attach); an error rolls the transaction back and is returned.
using EnqueueStep = std::function<Status(sql::Database&)>;

// Checks the limits, runs `before_insert` and inserts the queued submission in one transaction
// (SQLite: BEGIN IMMEDIATE; PostgreSQL: holding the user's row lock), so two uploads racing for
// the last quota slot cannot both get it, whichever server process they reach, and what
// `before_insert` wrote commits with the submission or not at all.
Expected<EnqueueOutcome> EnqueueSubmission(sql::Database& db, const NewSubmission& submission,
                                           std::int64_t now_s, const SubmissionLimits& limits,
                                           const EnqueueStep& before_insert = {});

struct QueueOptions {
  std::int64_t lease_s = 600;  // a running job whose lease ends goes back to the queue
  int max_attempts = 3;        // claims before a job that keeps dying is failed
};

struct ClaimedJob {
  std::int64_t submission_id = 0;
  std::string split;
  std::string content_sha256;
  std::string file_name;
  PoseConvention convention = PoseConvention::kCameraToWorld;  // as chosen at upload
  int attempt = 0;                                             // 1 for the first claim
};

// Re-queues expired leases, then atomically claims the oldest queued job for `worker`.
// nullopt when the queue is empty.
Expected<std::optional<ClaimedJob>> ClaimNextJob(sql::Database& db, std::string_view worker,
                                                 std::int64_t now_s, const QueueOptions& options);

// Extends the lease while a long job runs; false when the job is no longer this worker's.
Expected<bool> RenewLease(sql::Database& db, std::int64_t submission_id, std::string_view worker,
                          std::int64_t now_s, const QueueOptions& options);

struct JobResult {
  std::string summary_json;
  std::string summary_text;
  std::optional<std::string> errors_text;  // per-frame errors; callers leave it empty for test
};

enum class RecordOutcome { kRecorded, kAlreadyRecorded };

// Writes the result and marks the submission finished, in one transaction. A second write for
// the same submission (a re-run after a lost lease) changes nothing.
Expected<RecordOutcome> RecordResult(sql::Database& db, std::int64_t submission_id,
                                     std::string_view worker, const JobResult& result,
                                     std::int64_t now_s);

// Marks a job failed with a reason a user can act on (unless a result already exists).
Status FailJob(sql::Database& db, std::int64_t submission_id, std::string_view reason,
               std::int64_t now_s);

// Puts running jobs back in the queue: those whose lease ended (RequeueExpired) or those held
// by given owners (a restarted process's previous identity, a worker known dead). A job at
// max_attempts is failed instead, with a reason. Returns how many rows changed.
Expected<int> RequeueExpired(sql::Database& db, std::int64_t now_s, const QueueOptions& options);
Expected<int> RequeueOwner(sql::Database& db, std::string_view owner, const QueueOptions& options);
// Owners of running jobs (for a liveness check by the caller).
Expected<std::vector<std::string>> RunningOwners(sql::Database& db);

// Start of the UTC day containing `now_s`.
std::int64_t UtcDayStart(std::int64_t now_s);

}  // namespace rio10
