// Split-level validation of a pose file (docs/FORMATS.md#pose-files) and the user-facing report:
// what `rio10 validate` prints, and the body of the server's HTTP 422 answers (the JSON form,
// schemas/validation_report.schema.json, is self-contained and stable).
//
// On top of the parser's line-level problems (eval/formats/pose_file.h) it checks the file against
// the frames of the evaluated split:
//   - frames not in the split: ignored, reported as a count with the first examples; split
//     into `ignored` (sequence not in the split, e.g. test frames when validating val) and
//     `unknown` (sequence in the split, frame index not one of its frames);
//   - no frame of the split at all: error;
//   - frames of the split without a finite pose: "not predicted", they count as failures
//     (count + per-sequence coverage);
//   - with ground-truth poses: the convention checks (eval/formats/convention_checks.h), the
//     `inverted-poses` and `quaternion-order` hints.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eval/dataset/benchmark.h"
#include "eval/formats/convention_checks.h"
#include "eval/formats/frame_id.h"
#include "eval/formats/pose_file.h"

namespace rio10 {

struct ValidationOptions {
  std::size_t max_examples = 10;  // first examples kept for ignored / unknown frames
  // Used only to name the split an ignored frame belongs to (hint: `--split test`).
  const Benchmark* benchmark = nullptr;
  // The thresholds of the inverted-poses and quaternion-order hints.
  ConventionCheckOptions checks;
  // Hidden ground truth (test uploads): the hints state the finding only, and the report
  // carries no check numbers (`inversion_check` and `quaternion_order_check` are null).
  bool withhold_check_numbers = false;
};

struct FrameExample {
  FrameId frame;
  int line = 0;
};

struct SequenceCoverage {
  SequenceId sequence;
  std::size_t expected = 0;    // frames of the split in this sequence
  std::size_t predicted = 0;   // of those, with a finite pose in the file
  std::size_t non_finite = 0;  // of those, with NaN/Inf in the file (not predicted)
  std::size_t missing = 0;     // expected - predicted: count as failures
};

struct ValidationReport {
  std::string file;  // the name used in messages (PoseFile::name)
  Split split = Split::kVal;
  PoseConvention convention = PoseConvention::kCameraToWorld;
  // Parser problems and split-level ones, in line order (whole-file ones, line 0, first);
  // at most the parser's cap plus the split-level summaries.
  std::vector<PoseFileProblem> problems;
  std::size_t problems_dropped = 0;
  std::size_t errors = 0;    // including dropped
  std::size_t warnings = 0;  // including dropped
  // Counts.
  std::size_t lines = 0;
  std::size_t comment_lines = 0;
  std::size_t pose_lines = 0;  // finite records + non-finite lines
  std::size_t normalised = 0;
  std::size_t non_finite = 0;  // lines with NaN/Inf (all of them, in the split or not)
  std::size_t ignored = 0;     // frames of sequences outside the split
  std::size_t unknown = 0;     // frames of split sequences that the split does not list
  std::size_t expected = 0;    // frames of the split
  std::size_t predicted = 0;   // split frames with a finite pose
  std::size_t missing = 0;     // expected - predicted ("not predicted", failures)
  bool has_confidence = false;
  std::vector<FrameExample> ignored_examples;
  std::vector<FrameExample> unknown_examples;
  std::vector<SequenceCoverage> coverage;   // one row per split sequence, in split order
  std::optional<InversionCheck> inversion;  // with ground truth, numbers not withheld
  std::optional<QuaternionOrderCheck> quaternion_order;  // likewise
  bool usable = false;                                   // no error (warnings allowed)
};

// `split_frames`: the frames of the evaluated split (any order, no duplicates).
// `ground_truth` (optional): camera-to-world poses of (some of) those frames.
ValidationReport ValidatePoseFile(const PoseFile& file, Split split,
                                  const std::vector<FrameId>& split_frames,
                                  const std::vector<PoseRecord>* ground_truth = nullptr,
                                  const ValidationOptions& options = {});

// Like a compiler: `PRED.txt:17: error: message`, the offending text, `  hint: ...`, then the
// counts, the coverage table and a verdict line.
std::string FormatValidationText(const ValidationReport& report);
// The same content as JSON (schemas/validation_report.schema.json).
nlohmann::json ValidationReportToJson(const ValidationReport& report);
inline constexpr const char* kValidationReportSchemaId = "rio10/validation_report/v1";

}  // namespace rio10
