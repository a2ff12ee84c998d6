// The intake of one uploaded pose file, whatever the transport: the metadata fields, the
// capped gzip decode, validation against the split (validation.h, like `rio10 validate`),
// storage (upload_store.h) and the queue with its quotas (job_queue.h). It answers a typed
// outcome; the HTTP server maps outcomes to status codes and bodies (docs/API.md).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "eval/dataset/benchmark.h"
#include "eval/formats/frame_id.h"
#include "eval/formats/pose_file.h"
#include "metrics/base/expected.h"
#include "submissions/job_queue.h"
#include "submissions/sql_db.h"
#include "submissions/upload_store.h"

namespace rio10 {

// The metadata rules of uploads and edits (1-100 characters of method name, up to 2000 of
// description, http(s) links up to 500); the message names the field and the rule.
Status CheckMethodName(std::string_view method);
Status CheckUrl(std::string_view field, std::string_view url);
Status CheckDescription(std::string_view description);
// "true"/"1"/"yes"/"on" or "false"/"0"/"no"/"off"/"" (the `public` field).
std::optional<bool> ParseBoolField(std::string_view text);

struct UploadRequest {
  std::int64_t user_id = 0;
  std::string file_name = "upload.txt";
  std::optional<std::string> file;  // the bytes as sent (plain or gzip); nullopt: no file
  // split (default val), method, description, paper_url, code_url, public, convention
  // (default camera-to-world); others are ignored.
  std::map<std::string, std::string> fields;
};

// What the intake reads besides the request; the pointers must outlive the call.
struct IntakeContext {
  const Benchmark* benchmark = nullptr;
  const std::vector<FrameId>* val_frames = nullptr;
  const std::vector<FrameId>* test_frames = nullptr;
  // The convention hints (inverted poses, quaternion order); test ones without numbers.
  const std::vector<PoseRecord>* val_ground_truth = nullptr;
  const std::vector<PoseRecord>* test_ground_truth = nullptr;
  const UploadStore* store = nullptr;
  SubmissionLimits limits;
  std::size_t max_decompressed_bytes = kDefaultMaxUploadTextBytes;
};

enum class IntakeVerdict {
  kAccepted,              // stored and queued: `id`
  kMissingFile,           // no file in the request
  kBadSplit,              // `split` is not val or test
  kBadField,              // a metadata field breaks its rule
  kDecompressedTooLarge,  // gzip expands beyond max_decompressed_bytes
  kBadGzip,               // truncated or corrupt gzip, or a gzip file inside the gzip file
  kTooManyLines,          // far more lines than the split has frames (MaxPoseFileLines)
  kValidationFailed,      // the pose file cannot be scored: `validation` says why
  kStoreUnavailable,      // the upload folder failed (or compressing the upload)
  kDailyQuotaExceeded,    // test submissions of the UTC day used up: `retry_after_s`
  kTooManyActiveJobs,     // queued + running limit reached: `retry_after_s`
  kDatabaseUnavailable,
};

struct IntakeOutcome {
  IntakeVerdict verdict = IntakeVerdict::kAccepted;
  std::string message;  // for refusals: what is wrong and what to do
  std::int64_t id = 0;  // kAccepted
  // Once validated (accepted, validation failures, quota refusals): the report
  // (schemas/validation_report.schema.json) and its text form; else null and empty.
  nlohmann::json validation;
  std::string validation_text;
  std::int64_t retry_after_s = 0;
  std::chrono::microseconds validate_time{0};  // decoding and validating
};

// Checks, decodes (one gzip layer), bounds the lines by the split, validates, stores (gzip,
// upload_store.h) and enqueues. Nothing is stored and no quota is used unless the verdict is
// kAccepted, also when parallel uploads race for the last slot of a quota or the insert fails:
// with PostgreSQL the bytes commit with the submission; a folder store's file, written before
// the short insert transaction, is removed again (if the process dies or the database is lost
// in between, UploadStore::RemoveOrphans removes it at the next start of `rio10 serve`).
IntakeOutcome TakeUpload(sql::Database& db, UploadRequest request, const IntakeContext& context,
                         std::int64_t now_s);

}  // namespace rio10
