// POST /api/v1/submissions: authentication, the body within its limits, then the intake
// (submissions/upload_intake.h), whose outcome is mapped here to a status and a body.
#include <string>

#include "server/body_limits.h"
#include "server/http_answers.h"
#include "server/request_auth.h"
#include "server/routes.h"
#include "server/server_state.h"
#include "server/unix_time.h"
#include "submissions/upload_intake.h"

#include "server/http.h"

namespace rio10 {
namespace {

using Json = nlohmann::json;

// What a second upload of a user waits before trying again (validation takes seconds).
constexpr std::int64_t kUploadInProgressRetryS = 5;

void SendIntakeOutcome(const IntakeOutcome& outcome, httplib::Response& res) {
  switch (outcome.verdict) {
    case IntakeVerdict::kAccepted: {
      const std::string url = "/api/v1/submissions/" + std::to_string(outcome.id);
      res.set_header("Location", url);
      SendJson(res, 202,
               {{"id", outcome.id},
                {"status", "queued"},
                {"url", url},
                {"validation", outcome.validation},
                {"validation_text", outcome.validation_text}});
      return;
    }
    case IntakeVerdict::kMissingFile:
      return SendError(res, 400, "missing_file", outcome.message);
    case IntakeVerdict::kBadSplit:
      return SendError(res, 400, "bad_split", outcome.message);
    case IntakeVerdict::kBadField:
      return SendError(res, 400, "bad_field", outcome.message);
    case IntakeVerdict::kDecompressedTooLarge:
      return SendError(res, 413, "decompressed_too_large", outcome.message);
    case IntakeVerdict::kBadGzip:
      return SendError(res, 422, "bad_gzip", outcome.message);
    case IntakeVerdict::kTooManyLines:
      return SendError(res, 413, "too_many_lines", outcome.message);
    case IntakeVerdict::kValidationFailed:
      return SendError(
          res, 422, "validation_failed", outcome.message,
          Json{{"validation", outcome.validation}, {"validation_text", outcome.validation_text}});
    case IntakeVerdict::kStoreUnavailable:
      // The store is the database with PostgreSQL: a restart fails the write like any query.
      res.set_header("Retry-After", "2");
      return SendError(res, 503, "store_unavailable", outcome.message);
    case IntakeVerdict::kDailyQuotaExceeded:
    case IntakeVerdict::kTooManyActiveJobs:
      res.set_header("Retry-After", std::to_string(outcome.retry_after_s));
      return SendError(
          res, 429,
          outcome.verdict == IntakeVerdict::kDailyQuotaExceeded ? "daily_quota_exceeded"
                                                                : "too_many_active_jobs",
          outcome.message,
          Json{{"validation", outcome.validation}, {"retry_after_s", outcome.retry_after_s}});
    case IntakeVerdict::kDatabaseUnavailable:
      return SendDatabaseUnavailable(res, outcome.message);
  }
}

void PostSubmission(ServerState& state, const httplib::Request& req, httplib::Response& res,
                    const httplib::ContentReader& reader) {
  std::optional<DbPool::Lease> db = state.Db(res);
  if (!db) return;
  // Authenticate before reading the body (an anonymous client gets 401 at once).
  const AuthOutcome caller = Authenticate(req, res, **db, Access::kUser);
  if (caller.refused) {
    res.set_header("Connection", "close");
    return;
  }
  // One upload per user at a time, taken before the body is read: a refused one costs nothing.
  std::optional<UploadSlots::Slot> slot = state.upload_slots.TryTake(caller.caller->user.id);
  if (!slot) {
    res.set_header("Connection", "close");  // the body is not read
    res.set_header("Retry-After", std::to_string(kUploadInProgressRetryS));
    return SendError(res, 429, "upload_in_progress",
                     "another upload of yours is being received or validated; send one upload "
                     "at a time (retry in " +
                         std::to_string(kUploadInProgressRetryS) + " s)",
                     Json{{"retry_after_s", kUploadInProgressRetryS}});
  }
  const BodyLimits limits{state.options.max_upload_bytes, state.options.max_small_body_bytes};
  std::optional<UploadRequest> upload = ReadUploadBody(req, res, reader, limits);
  if (!upload) return;
  const AuthOutcome auth =
      Authenticate(req, res, **db, Access::kUserWrite, upload->fields["csrf_token"]);
  if (auth.refused) return;
  upload->user_id = auth.caller->user.id;
  if (state.options.debug_upload_hook) state.options.debug_upload_hook(upload->user_id);
  const IntakeOutcome outcome = TakeUpload(**db, std::move(*upload), state.Intake(), NowSeconds());
  state.counters.AddValidateMicroseconds(outcome.validate_time.count());
  if (outcome.verdict == IntakeVerdict::kAccepted) state.counters.CountUpload(true);
  if (outcome.verdict == IntakeVerdict::kBadGzip ||
      outcome.verdict == IntakeVerdict::kTooManyLines ||
      outcome.verdict == IntakeVerdict::kValidationFailed) {
    state.counters.CountUpload(false);
  }
  SendIntakeOutcome(outcome, res);
}

}  // namespace

void AddUploadRoute(httplib::Server& http, ServerState& state) {
  http.Post("/api/v1/submissions", [&state](const httplib::Request& req, httplib::Response& res,
                                            const httplib::ContentReader& reader) {
    PostSubmission(state, req, res, reader);
  });
}

}  // namespace rio10
