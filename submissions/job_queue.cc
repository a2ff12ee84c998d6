#include "submissions/job_queue.h"

#include <chrono>
#include <string>

namespace rio10 {
namespace {

using sql::Query;
using sql::Transaction;

std::string AttemptsReason(int max_attempts) {
  return "scoring stopped unexpectedly " + std::to_string(max_attempts) +
         " times (the worker crashed or was killed); this is a problem on our side, not in "
         "your file: contact the administrators with this submission id";
}

std::int64_t WallClockSeconds() {
  return std::chrono::duration_cast<std::chrono::seconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

std::int64_t UtcDayStart(std::int64_t now_s) { return now_s - now_s % 86400; }

Expected<EnqueueOutcome> CheckSubmissionLimits(sql::Database& db, std::int64_t user_id,
                                               const std::string& split, std::int64_t now_s,
                                               const SubmissionLimits& limits) {
  EnqueueOutcome outcome;
  {
    Query active(db.Prepare(
        "SELECT COUNT(*) FROM submissions WHERE user_id = ?1 AND status IN ('queued', 'running') "
        "AND deleted_at IS NULL"));
    active.Bind(1, user_id);
    Expected<bool> row = active.Step();
    if (!row.ok()) return row.error();
    const std::int64_t count = active.GetInt64(0);
    if (count >= limits.concurrent_per_user) {
      outcome.refusal = EnqueueOutcome::Refusal::kConcurrentJobs;
      outcome.message = "you already have " + std::to_string(count) +
                        " submissions queued or scoring (the limit is " +
                        std::to_string(limits.concurrent_per_user) +
                        "); wait for one to finish and upload again";
      outcome.retry_after_s = 60;
      return outcome;
    }
  }
  if (split == "test") {
    // Deleted submissions still count: deleting must not refill the quota.
    Query today(
        db.Prepare("SELECT COUNT(*) FROM submissions WHERE user_id = ?1 AND split = 'test' "
                   "AND status != 'failed' AND created_at >= ?2"));
    const std::int64_t day_start = UtcDayStart(now_s);
    today.Bind(1, user_id).Bind(2, day_start);
    Expected<bool> row = today.Step();
    if (!row.ok()) return row.error();
    const std::int64_t count = today.GetInt64(0);
    if (count >= limits.test_per_day) {
      outcome.refusal = EnqueueOutcome::Refusal::kDailyQuota;
      outcome.retry_after_s = day_start + 86400 - now_s;
      outcome.message = "you have used your " + std::to_string(limits.test_per_day) +
                        " test submissions for today (UTC); the quota resets in " +
                        std::to_string(outcome.retry_after_s / 3600) + " h " +
                        std::to_string(outcome.retry_after_s % 3600 / 60) +
                        " min. Uploads that fail validation and failed jobs do not count";
      return outcome;
    }
  }
  return outcome;
}

Expected<EnqueueOutcome> EnqueueSubmission(sql::Database& db, const NewSubmission& submission,
                                           std::int64_t now_s, const SubmissionLimits& limits,
                                           const EnqueueStep& before_insert) {
  Expected<Transaction> transaction = Transaction::Begin(db, Transaction::Mode::kImmediate);
  if (!transaction.ok()) return transaction.error();
  {
    // PostgreSQL: the user's row lock makes the uploads of one user count and insert in turn
    // (SQLite's write transaction already does).
    Query lock(db.Prepare("SELECT id FROM users WHERE id = ?1" +
                          std::string(db.connection().RowLockClause())));
    lock.Bind(1, submission.user_id);
    if (Status locked = lock.Run(); !locked.ok()) return locked.error();
  }
  Expected<EnqueueOutcome> checked =
      CheckSubmissionLimits(db, submission.user_id, submission.split, now_s, limits);
  if (!checked.ok() || checked->refusal != EnqueueOutcome::Refusal::kNone) return checked;
  if (before_insert) {
    if (Status done = before_insert(db); !done.ok()) return done.error();
  }
  EnqueueOutcome outcome;
  Query insert(db.Prepare(
      "INSERT INTO submissions (user_id, split, method, description, paper_url, code_url, "
      "public, content_sha256, file_name, validation_json, status, created_at, convention) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, 'queued', ?11, ?12) RETURNING id"));
  insert.Bind(1, submission.user_id)
      .Bind(2, submission.split)
      .Bind(3, submission.method)
      .Bind(4, submission.description)
      .Bind(5, submission.paper_url)
      .Bind(6, submission.code_url)
      .Bind(7, submission.is_public ? 1 : 0)
      .Bind(8, submission.content_sha256)
      .Bind(9, submission.file_name)
      .Bind(10, submission.validation_json)
      .Bind(11, now_s)
      .Bind(12, PoseConventionName(submission.convention));
  Expected<bool> inserted = insert.Step();
  if (!inserted.ok()) return inserted.error();
  outcome.id = insert.GetInt64(0);
  if (Status rest = insert.Run(); !rest.ok()) return rest.error();  // SQLite: end the statement
  Status committed = transaction->Commit();
  if (!committed.ok()) return committed.error();
  return outcome;
}

Expected<int> RequeueExpired(sql::Database& db, std::int64_t now_s, const QueueOptions& options) {
  Query query(
      db.Prepare("UPDATE submissions SET "
                 "status = CASE WHEN attempts >= ?2 THEN 'failed' ELSE 'queued' END, "
                 "reason = CASE WHEN attempts >= ?2 THEN ?3 ELSE NULL END, "
                 "finished_at = CASE WHEN attempts >= ?2 THEN ?1 ELSE NULL END, "
                 "lease_owner = NULL, lease_expires_at = NULL "
                 "WHERE status = 'running' AND lease_expires_at < ?1"));
  query.Bind(1, now_s).Bind(2, options.max_attempts).Bind(3, AttemptsReason(options.max_attempts));
  Status run = query.Run();
  if (!run.ok()) return run.error();
  return static_cast<int>(query.Changes());
}

Expected<int> RequeueOwner(sql::Database& db, std::string_view owner, const QueueOptions& options) {
  Query query(
      db.Prepare("UPDATE submissions SET "
                 "status = CASE WHEN attempts >= ?2 THEN 'failed' ELSE 'queued' END, "
                 "reason = CASE WHEN attempts >= ?2 THEN ?3 ELSE NULL END, "
                 "finished_at = CASE WHEN attempts >= ?2 THEN ?4 ELSE NULL END, "
                 "lease_owner = NULL, lease_expires_at = NULL "
                 "WHERE status = 'running' AND lease_owner = ?1"));
  query.Bind(1, owner)
      .Bind(2, options.max_attempts)
      .Bind(3, AttemptsReason(options.max_attempts))
      .Bind(4, WallClockSeconds());
  Status run = query.Run();
  if (!run.ok()) return run.error();
  return static_cast<int>(query.Changes());
}

Expected<std::vector<std::string>> RunningOwners(sql::Database& db) {
  Query query(
      db.Prepare("SELECT DISTINCT lease_owner FROM submissions WHERE status = 'running' "
                 "AND lease_owner IS NOT NULL"));
  std::vector<std::string> owners;
  while (true) {
    Expected<bool> row = query.Step();
    if (!row.ok()) return row.error();
    if (!*row) break;
    owners.push_back(query.GetString(0));
  }
  return owners;
}

Expected<std::optional<ClaimedJob>> ClaimNextJob(sql::Database& db, std::string_view worker,
                                                 std::int64_t now_s, const QueueOptions& options) {
  Expected<int> requeued = RequeueExpired(db, now_s, options);
  if (!requeued.ok()) return requeued.error();
  // One statement: the row is claimed by exactly one connection (SQLite serialises writers).
  // PostgreSQL: the row picked is locked, and other claimers skip it for the next one.
  Query claim(db.Prepare(
      "UPDATE submissions SET status = 'running', attempts = attempts + 1, lease_owner = ?1, "
      "lease_expires_at = ?2 + ?3, started_at = ?2 "
      "WHERE id = (SELECT id FROM submissions WHERE status = 'queued' AND deleted_at IS NULL "
      "ORDER BY id LIMIT 1" +
      std::string(db.connection().SkipLockedClause()) +
      ") AND status = 'queued' "
      "RETURNING id, split, content_sha256, file_name, attempts, convention"));
  claim.Bind(1, worker).Bind(2, now_s).Bind(3, options.lease_s);
  Expected<bool> row = claim.Step();
  if (!row.ok()) return row.error();
  if (!*row) return std::optional<ClaimedJob>();
  ClaimedJob job;
  job.submission_id = claim.GetInt64(0);
  job.split = claim.GetString(1);
  job.content_sha256 = claim.GetString(2);
  job.file_name = claim.GetString(3);
  job.attempt = static_cast<int>(claim.GetInt64(4));
  const std::string convention = claim.GetString(5);
  Status rest = claim.Run();  // finish the statement so its write commits
  if (!rest.ok()) return rest.error();
  // The column's CHECK admits only the parser's names.
  job.convention = ParsePoseConvention(convention).value_or(PoseConvention::kCameraToWorld);
  return std::optional<ClaimedJob>(std::move(job));
}

Expected<bool> RenewLease(sql::Database& db, std::int64_t submission_id, std::string_view worker,
                          std::int64_t now_s, const QueueOptions& options) {
  Query query(
      db.Prepare("UPDATE submissions SET lease_expires_at = ?3 + ?4 "
                 "WHERE id = ?1 AND status = 'running' AND lease_owner = ?2"));
  query.Bind(1, submission_id).Bind(2, worker).Bind(3, now_s).Bind(4, options.lease_s);
  Status run = query.Run();
  if (!run.ok()) return run.error();
  return query.Changes() == 1;
}

Expected<RecordOutcome> RecordResult(sql::Database& db, std::int64_t submission_id,
                                     std::string_view worker, const JobResult& result,
                                     std::int64_t now_s) {
  Expected<Transaction> transaction = Transaction::Begin(db, Transaction::Mode::kImmediate);
  if (!transaction.ok()) return transaction.error();
  Query insert(
      db.Prepare("INSERT INTO results (submission_id, summary_json, summary_text, errors_text, "
                 "worker, created_at) VALUES (?1, ?2, ?3, ?4, ?5, ?6) ON CONFLICT DO NOTHING"));
  insert.Bind(1, submission_id)
      .Bind(2, result.summary_json)
      .Bind(3, result.summary_text)
      .Bind(4, result.errors_text)
      .Bind(5, worker)
      .Bind(6, now_s);
  Status inserted = insert.Run();
  if (!inserted.ok()) return inserted.error();
  const bool fresh = insert.Changes() == 1;
  Query finish(
      db.Prepare("UPDATE submissions SET status = 'finished', reason = NULL, lease_owner = NULL, "
                 "lease_expires_at = NULL, finished_at = COALESCE(finished_at, ?2) "
                 "WHERE id = ?1 AND status != 'finished'"));
  finish.Bind(1, submission_id).Bind(2, now_s);
  Status finished = finish.Run();
  if (!finished.ok()) return finished.error();
  Status committed = transaction->Commit();
  if (!committed.ok()) return committed.error();
  return fresh ? RecordOutcome::kRecorded : RecordOutcome::kAlreadyRecorded;
}

Status FailJob(sql::Database& db, std::int64_t submission_id, std::string_view reason,
               std::int64_t now_s) {
  Query query(
      db.Prepare("UPDATE submissions SET status = 'failed', reason = ?2, finished_at = ?3, "
                 "lease_owner = NULL, lease_expires_at = NULL "
                 "WHERE id = ?1 AND status != 'finished' AND "
                 "NOT EXISTS (SELECT 1 FROM results WHERE submission_id = ?1)"));
  query.Bind(1, submission_id).Bind(2, reason).Bind(3, now_s);
  return query.Run();
}

}  // namespace rio10
