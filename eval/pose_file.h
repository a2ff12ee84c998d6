// Pose files (SPEC section 3): the one I/O layer for submissions, predictions and ground truth.
//   `frame_id qw qx qy qz tx ty tz [confidence]`, any run of spaces/tabs, '#' comments.
// Lives in eval/ (below submissions/) because the offline evaluator reads the same files;
// validation against a split and the user-facing report are in submissions/validation.h.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "eval/frame_id.h"
#include "metrics/camera.h"
#include "metrics/expected.h"

namespace rio10 {

// How the poses of a file are to be read. Never guessed: chosen by an explicit option.
enum class PoseConvention {
  kCameraToWorld,  // RIO10 default: q, t map camera to world, t is the camera centre
  kWorldToCamera,  // Long-Term Visual Localization benchmark convention, same 8 columns
  kKapture,        // kapture trajectories.txt: `timestamp, device_id, qw, qx, qy, qz, tx, ty, tz`
                   // (world-to-camera); device_id is the sequence id, timestamp the frame index
};
std::string_view PoseConventionName(PoseConvention convention);  // "camera-to-world", ...
std::optional<PoseConvention> ParsePoseConvention(std::string_view name);

struct PoseRecord {
  FrameId frame;
  Pose world_from_cam;                // always camera-to-world after parsing
  std::optional<double> confidence;   // 9th column, >= 0, when the file has one
  int line = 0;                       // 1-based line number in the file
};

struct PoseFileProblem {
  enum class Severity { kError, kWarning };
  Severity severity = Severity::kError;
  int line = 0;          // 1-based; 0 for whole-file problems
  std::string text;      // the offending line, truncated to 120 characters
  std::string message;   // what is wrong, quoting the value
  std::string hint;      // how to fix it
};

struct PoseFile {
  std::string name;                        // file name used in messages
  std::vector<PoseRecord> records;         // usable, finite poses in file order
  std::vector<PoseRecord> non_finite;      // NaN/Inf lines: counted as not predicted
  std::vector<PoseFileProblem> problems;   // errors and warnings in line order (capped)
  std::size_t problems_dropped = 0;        // problems beyond the cap, still counted
  std::size_t lines = 0;                   // physical lines read
  std::size_t comment_lines = 0;           // '#' and blank lines
  std::size_t normalised = 0;              // quaternions normalised with a warning
  bool has_confidence = false;             // every record had a 9th column
  std::size_t error_count() const;
  std::size_t warning_count() const;
  bool usable() const { return error_count() == 0 && !records.empty(); }
};

struct PoseFileOptions {
  PoseConvention convention = PoseConvention::kCameraToWorld;
  std::size_t max_problems = 1000;  // problems kept in `problems`; the rest only counted
};

// Parses file contents (plain text; a UTF-8 BOM, CRLF line ends and a missing final newline
// are accepted). Collects every problem instead of stopping at the first.
PoseFile ParsePoseFile(std::string_view contents, std::string_view name,
                       const PoseFileOptions& options = {});
// Reads and parses a file; gzip input is recognised by its magic bytes. Fails only when the
// file cannot be read or decompressed (parse problems are in the returned PoseFile).
Expected<PoseFile> ReadPoseFile(const std::filesystem::path& path,
                                const PoseFileOptions& options = {});

// Writes records in the default camera-to-world convention (confidence column if any record
// has one), full double precision, atomically.
std::string FormatPoseFile(const std::vector<PoseRecord>& records);
Status WritePoseFile(const std::filesystem::path& path, const std::vector<PoseRecord>& records);

}  // namespace rio10
