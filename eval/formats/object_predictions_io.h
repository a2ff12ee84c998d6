// Object re-localization predictions (docs/METRICS.md#object-re-localization; docs/FORMATS.md
// "Object predictions", schemas/object_predictions.schema.json): per re-scan, per reference
// instance, the rigid transform that moves the instance from the reference scan into the re-scan
// (the convention of 3RScan.json's rigid "transform"), metres.
//
// Text form, one prediction per line, any run of spaces/tabs, '#' comments:
//   rescan_id instance_id qw qx qy qz tx ty tz          (9 columns)
//   rescan_id instance_id m0 m1 ... m15                 (18 columns, column-major 4x4)
// JSON form (recognised by its first non-blank character '{'):
//   {"scans": [{"rescan": id, "instances": [{"instance": 35, "transform": [16 numbers]},
//              {"instance": 36, "quaternion": [qw, qx, qy, qz], "translation": [tx, ty, tz]},
//              {"instance": 37, "transform": null}]}]}          (null: not predicted)
// Line-level rules as for pose files (docs/FORMATS.md#pose-files): every problem is collected with
// its line number (JSON: its JSON path), the offending text truncated to 120 characters, a message
// quoting the value and a hint; NaN/Inf -> not predicted (counted); quaternion norm off 1 by
// more than 1e-3 -> normalised with a warning, < 0.5 or > 2 -> error; a 4x4 whose last row is
// not 0 0 0 1 or whose rotation is not orthonormal (1e-3) -> error; the same (rescan, instance)
// twice -> error naming both lines. Matching against the annotations (unknown pairs ignored and
// counted, missing ones not predicted) happens in eval/scoring/object_relocalization.h.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "metrics/base/expected.h"

namespace rio10 {

struct ObjectPrediction {
  std::string rescan;  // re-scan id
  int instance = 0;    // instance id in the reference scan (3RScan's instance_reference)
  Eigen::Matrix4d rescan_from_reference = Eigen::Matrix4d::Identity();
  int line = 0;       // 1-based line (text form); 0 for JSON
  std::string where;  // "line 12" or the JSON path "/scans/0/instances/3"
};

struct ObjectPredictionProblem {
  enum class Severity { kError, kWarning };
  Severity severity = Severity::kError;
  int line = 0;         // 1-based; 0 for JSON and whole-file problems
  std::string where;    // "line 12", a JSON path, or "" for the whole file
  std::string text;     // the offending line or JSON value, truncated to 120 characters
  std::string message;  // what is wrong, quoting the value
  std::string hint;     // how to fix it
};

struct ObjectPredictionFile {
  std::string name;                          // file name used in messages
  bool json = false;                         // which form was read
  std::vector<ObjectPrediction> records;     // usable predictions in file order
  std::vector<ObjectPrediction> non_finite;  // NaN/Inf or null: not predicted (transform unset)
  std::vector<ObjectPredictionProblem> problems;  // in file order, capped
  std::size_t problems_dropped = 0;               // problems beyond the cap, still counted
  std::size_t errors_dropped = 0;                 // the errors among them
  std::size_t lines = 0;                          // physical lines (text form)
  std::size_t comment_lines = 0;                  // '#' and blank lines
  std::size_t normalised = 0;                     // quaternions normalised with a warning
  std::size_t error_count() const;
  std::size_t warning_count() const;
  bool usable() const { return error_count() == 0; }
};

// Parses file contents; a UTF-8 BOM, CRLF and a missing final newline are accepted.
ObjectPredictionFile ParseObjectPredictions(std::string_view contents, std::string_view name,
                                            std::size_t max_problems = 1000);
// Fails only when the file cannot be read (problems are in the returned file).
Expected<ObjectPredictionFile> ReadObjectPredictions(const std::filesystem::path& path,
                                                     std::size_t max_problems = 1000);

// The text form with 18 columns (column-major 4x4), full precision; and atomically to a file.
std::string FormatObjectPredictions(const std::vector<ObjectPrediction>& predictions);
Status WriteObjectPredictions(const std::filesystem::path& path,
                              const std::vector<ObjectPrediction>& predictions);

// "line 3: message (hint)" / "/scans/0/instances/1: message (hint)".
std::string DescribeProblem(const ObjectPredictionProblem& problem);

}  // namespace rio10
