#include "submissions/upload_intake.h"

#include <utility>

#include "eval/formats/json_file.h"
#include "metrics/base/problem_list.h"
#include "metrics/base/utf8.h"
#include "submissions/validation.h"

namespace rio10 {
namespace {

bool HasControlCharacters(std::string_view text, bool allow_newlines) {
  for (const unsigned char c : text) {
    if (c == 0x7f) return true;
    if (c < 0x20 && !(allow_newlines && (c == '\n' || c == '\r' || c == '\t'))) return true;
  }
  return false;
}

std::string FieldOf(const std::map<std::string, std::string>& fields, const std::string& name) {
  const auto found = fields.find(name);
  return found == fields.end() ? std::string() : found->second;
}

IntakeOutcome Refusal(IntakeVerdict verdict, std::string message) {
  IntakeOutcome outcome;
  outcome.verdict = verdict;
  outcome.message = std::move(message);
  return outcome;
}

// The `convention` field: how the file's poses are to be read (default camera-to-world).
Expected<PoseConvention> ConventionField(const std::map<std::string, std::string>& fields) {
  const std::string name = FieldOf(fields, "convention");
  if (name.empty()) return PoseConvention::kCameraToWorld;
  const std::optional<PoseConvention> convention = ParsePoseConvention(name);
  if (!convention) {
    return Error{"`convention` must be " + PoseConventionChoices() + ", not " +
                 Quoted(SanitizedUtf8(name, 40), '\'')};
  }
  return *convention;
}

// The metadata of a submission from the request fields, or the first broken rule.
Expected<NewSubmission> MetadataOf(const UploadRequest& request) {
  NewSubmission submission;
  submission.user_id = request.user_id;
  submission.method = FieldOf(request.fields, "method");
  submission.description = FieldOf(request.fields, "description");
  submission.paper_url = FieldOf(request.fields, "paper_url");
  submission.code_url = FieldOf(request.fields, "code_url");
  submission.file_name = request.file_name;
  for (const Status& rule :
       {CheckMethodName(submission.method), CheckDescription(submission.description),
        CheckUrl("paper_url", submission.paper_url), CheckUrl("code_url", submission.code_url)}) {
    if (!rule.ok()) return rule.error();
  }
  const std::optional<bool> is_public = ParseBoolField(FieldOf(request.fields, "public"));
  if (!is_public) return Error{"`public` must be true or false"};
  submission.is_public = *is_public;
  Expected<PoseConvention> convention = ConventionField(request.fields);
  if (!convention.ok()) return convention.error();
  submission.convention = *convention;
  return submission;
}

ValidationReport Validate(const std::string& text, const std::string& file_name, Split split,
                          PoseConvention convention, const IntakeContext& context) {
  PoseFileOptions parse_options;
  parse_options.convention = convention;
  const PoseFile parsed = ParsePoseFile(text, file_name, parse_options);
  ValidationOptions options;
  options.benchmark = context.benchmark;
  // The convention hints compare against ground truth; against the hidden test poses they say
  // only what looks wrong (one bit each), never a number.
  const std::vector<PoseRecord>* ground_truth =
      split == Split::kTest ? context.test_ground_truth : context.val_ground_truth;
  if (ground_truth != nullptr && ground_truth->empty()) ground_truth = nullptr;
  options.withhold_check_numbers = split == Split::kTest;
  return ValidatePoseFile(parsed, split,
                          split == Split::kTest ? *context.test_frames : *context.val_frames,
                          ground_truth, options);
}

// The refusal an enqueue (or the limits checked before storing) answers: the database failed
// or a limit is reached; nullopt when neither.
std::optional<IntakeOutcome> RefusalOf(const Expected<EnqueueOutcome>& queued,
                                       IntakeOutcome validated) {
  if (!queued.ok()) {
    validated.verdict = IntakeVerdict::kDatabaseUnavailable;
    validated.message = queued.message();
    return validated;
  }
  if (queued->refusal == EnqueueOutcome::Refusal::kNone) return std::nullopt;
  validated.verdict = queued->refusal == EnqueueOutcome::Refusal::kDailyQuota
                          ? IntakeVerdict::kDailyQuotaExceeded
                          : IntakeVerdict::kTooManyActiveJobs;
  validated.message = queued->message;
  validated.retry_after_s = queued->retry_after_s;
  return validated;
}

// Stores and enqueues. The bytes are staged outside the transaction (compressed; a folder
// store writes the file), attached inside it (PostgreSQL: the uploads row commits with the
// submission) and discarded when no submission was inserted. An object removed meanwhile by a
// refused upload of the same text is staged again.
IntakeOutcome StoreAndEnqueue(sql::Database& db, const std::string& text, NewSubmission submission,
                              const IntakeContext& context, std::int64_t now_s,
                              IntakeOutcome validated) {
  constexpr int kAttempts = 3;
  for (int attempt = 1;; ++attempt) {
    Expected<StagedUpload> staged = context.store->Stage(text);
    if (!staged.ok()) {
      return Refusal(IntakeVerdict::kStoreUnavailable,
                     "cannot store the upload: " + staged.message());
    }
    submission.content_sha256 = staged->sha256_hex;
    bool object_gone = false;
    const Expected<EnqueueOutcome> queued = EnqueueSubmission(
        db, submission, now_s, context.limits, [&](sql::Database& in_transaction) -> Status {
          Expected<bool> attached = context.store->Attach(*staged, in_transaction);
          if (!attached.ok()) return attached.error();
          if (*attached) return OkStatus();
          object_gone = true;
          return Error{"the stored upload " + staged->sha256_hex + " was removed meanwhile"};
        });
    if (queued.ok() && queued->id) {
      validated.verdict = IntakeVerdict::kAccepted;
      validated.id = *queued->id;
      return validated;
    }
    // A failed removal (the database is gone) leaves the file to UploadStore::RemoveOrphans.
    (void)context.store->Discard(*staged, db);
    if (object_gone && attempt < kAttempts) continue;
    if (std::optional<IntakeOutcome> refused = RefusalOf(queued, validated)) return *refused;
    validated.verdict = IntakeVerdict::kDatabaseUnavailable;
    validated.message = "the submission was not queued";
    return validated;
  }
}

}  // namespace

Status CheckMethodName(std::string_view method) {
  if (method.empty()) {
    return Error{"`method` is required: the name of your method (1-100 characters)"};
  }
  if (method.size() > 100) return Error{"`method` has more than 100 characters"};
  if (!IsValidUtf8(method)) return Error{"`method` is not valid UTF-8"};
  if (HasControlCharacters(method, false)) return Error{"`method` contains control characters"};
  return OkStatus();
}

Status CheckUrl(std::string_view field, std::string_view url) {
  if (url.empty()) return OkStatus();
  const std::string prefix = Quoted(field, '`') + " ";
  if (url.size() > 500) return Error{prefix + "has more than 500 characters"};
  if (!IsValidUtf8(url)) return Error{prefix + "is not valid UTF-8"};
  if (HasControlCharacters(url, false) || url.find(' ') != std::string_view::npos) {
    return Error{prefix + "contains spaces or control characters"};
  }
  if (url.rfind("https://", 0) != 0 && url.rfind("http://", 0) != 0) {
    return Error{prefix + "must start with https:// or http://"};
  }
  return OkStatus();
}

Status CheckDescription(std::string_view description) {
  if (description.size() > 2000) return Error{"`description` has more than 2000 characters"};
  if (!IsValidUtf8(description)) return Error{"`description` is not valid UTF-8"};
  if (HasControlCharacters(description, true)) {
    return Error{"`description` contains control characters"};
  }
  return OkStatus();
}

std::optional<bool> ParseBoolField(std::string_view text) {
  if (text == "1" || text == "true" || text == "yes" || text == "on") return true;
  if (text == "0" || text == "false" || text == "no" || text == "off" || text.empty()) {
    return false;
  }
  return std::nullopt;
}

IntakeOutcome TakeUpload(sql::Database& db, UploadRequest request, const IntakeContext& context,
                         std::int64_t now_s) {
  if (!request.file) {
    return Refusal(IntakeVerdict::kMissingFile,
                   "no file: send the pose file as multipart field `file` or as the raw body");
  }
  const std::string split = FieldOf(request.fields, "split").empty()
                                ? std::string("val")
                                : FieldOf(request.fields, "split");
  if (split != "val" && split != "test") {
    return Refusal(IntakeVerdict::kBadSplit,
                   "`split` must be `val` or `test`, not '" + split + "'");
  }
  Expected<NewSubmission> submission = MetadataOf(request);
  if (!submission.ok()) return Refusal(IntakeVerdict::kBadField, submission.message());
  submission->split = split;

  const auto started = std::chrono::steady_clock::now();
  const DecodedUpload decoded = DecodeUpload(*request.file, context.max_decompressed_bytes);
  request.file.reset();  // the compressed bytes are no longer needed
  if (decoded.failure == DecodeFailure::kTooLarge) {
    return Refusal(IntakeVerdict::kDecompressedTooLarge,
                   request.file_name + ": " + decoded.message);
  }
  if (decoded.failure != DecodeFailure::kNone) {  // corrupt, or a gzip file inside the gzip file
    return Refusal(IntakeVerdict::kBadGzip, request.file_name + ": " + decoded.message);
  }
  const Split split_id = split == "test" ? Split::kTest : Split::kVal;
  // Before any per-line allocation: memory follows the benchmark's size, not the file's (both
  // splits count: one file with the predictions of val and test is fine for either).
  const std::size_t split_frames = context.test_frames->size() + context.val_frames->size();
  if (Status lines = CheckPoseFileLines(decoded.text, request.file_name, split_frames);
      !lines.ok()) {
    return Refusal(IntakeVerdict::kTooManyLines, lines.message());
  }
  const ValidationReport report =
      Validate(decoded.text, request.file_name, split_id, submission->convention, context);
  IntakeOutcome validated;
  validated.validate_time = std::chrono::duration_cast<std::chrono::microseconds>(
      std::chrono::steady_clock::now() - started);
  validated.validation = ValidationReportToJson(report);
  validated.validation_text = FormatValidationText(report);
  if (!report.usable) {
    validated.verdict = IntakeVerdict::kValidationFailed;
    validated.message = request.file_name + " cannot be scored: " + std::to_string(report.errors) +
                        " error(s); see `validation` (nothing was stored, your quota is unchanged)";
    return validated;
  }
  // Before compressing and storing: most refusals cost nothing. The enqueue checks again in
  // its transaction (uploads racing for the last slot), and what it refuses is discarded.
  if (std::optional<IntakeOutcome> refused = RefusalOf(
          CheckSubmissionLimits(db, request.user_id, split, now_s, context.limits), validated)) {
    return *refused;
  }
  submission->validation_json = DumpJson(validated.validation);
  return StoreAndEnqueue(db, decoded.text, std::move(*submission), context, now_s,
                         std::move(validated));
}

}  // namespace rio10
