// Pose files (docs/FORMATS.md#pose-files): the one I/O layer for submissions, predictions and
// ground truth.
//   `frame_id qw qx qy qz tx ty tz [confidence]`, any run of spaces/tabs, '#' comments.
// Lives in eval/ (below submissions/) because the offline evaluator reads the same files;
// validation against a split and the user-facing report are in submissions/validation.h.
// The rules and their messages are documented in docs/FORMATS.md#pose-files.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "eval/formats/frame_id.h"
#include "metrics/base/expected.h"
#include "metrics/camera.h"

namespace rio10 {

// How the poses of a file are to be read. Never guessed: chosen by an explicit option.
enum class PoseConvention {
  kCameraToWorld,  // RIO10 default: q, t map camera to world, t is the camera centre
  kWorldToCamera,  // Long-Term Visual Localization benchmark convention, same 8 columns:
                   // q, t map world to camera; the parser inverts them
  kKapture,        // kapture trajectories.txt: `timestamp, device_id, qw, qx, qy, qz, tx, ty, tz`
                   // comma separated, '#' header lines, world-to-camera (inverted on reading).
                   // Mapping to RIO10 ids: device_id is the sequence id (`seq02_03`), timestamp
                   // the frame index (`42` -> `seq02_03/frame-000042`, 0..999999).
};
std::string_view PoseConventionName(PoseConvention convention);  // "camera-to-world", ...
// Accepts "camera-to-world", "world-to-camera", "kapture".
std::optional<PoseConvention> ParsePoseConvention(std::string_view name);
// The accepted names for messages: "camera-to-world, world-to-camera or kapture".
std::string PoseConventionChoices();

struct PoseRecord {
  FrameId frame;
  Pose world_from_cam;               // always camera-to-world after parsing, unit quaternion
  std::optional<double> confidence;  // 9th column, >= 0, when the line has one
  int line = 0;                      // 1-based line number in the file
};

struct PoseFileProblem {
  enum class Severity { kError, kWarning };
  Severity severity = Severity::kError;
  // Stable machine-readable kind (also used in JSON reports), see docs/FORMATS.md:
  // column-count, bad-number, bad-frame-id, bad-confidence, quaternion-norm,
  // quaternion-normalised, duplicate-frame, non-finite, mixed-confidence, no-poses,
  // bad-encoding, bad-compression, too-many-lines; validation adds its own
  // (submissions/validation.h).
  std::string code;
  int line = 0;         // 1-based; 0 for whole-file problems
  int other_line = 0;   // the first line of a duplicated frame, else 0
  std::string text;     // the offending line, truncated to 120 characters, valid UTF-8
  std::string message;  // what is wrong, quoting the value
  std::string hint;     // how to fix it
  bool is_error() const { return severity == Severity::kError; }
};

struct PoseFile {
  std::string name;                                            // file name used in messages
  PoseConvention convention = PoseConvention::kCameraToWorld;  // how it was read
  std::vector<PoseRecord> records;                             // usable, finite poses in file order
  std::vector<PoseRecord> non_finite;     // NaN/Inf lines: counted as not predicted
                                          // (frame and line set, pose left at identity)
  std::vector<PoseFileProblem> problems;  // errors and warnings in line order (capped)
  std::size_t problems_dropped = 0;       // problems beyond the cap, still counted
  std::size_t errors_dropped = 0;         // how many of those were errors
  std::size_t lines = 0;                  // physical lines read
  std::size_t comment_lines = 0;          // '#' and blank lines
  std::size_t normalised = 0;             // quaternions normalised with a warning
  bool has_confidence = false;            // every record had a 9th column
  std::size_t error_count() const;        // including dropped ones
  std::size_t warning_count() const;      // including dropped ones
  bool usable() const { return error_count() == 0 && !records.empty(); }
};

struct PoseFileOptions {
  PoseConvention convention = PoseConvention::kCameraToWorld;
  std::size_t max_problems = 1000;  // problems kept in `problems`; the rest only counted
  // Refuse gzip input that inflates beyond this (a decompression bomb in an upload).
  std::size_t max_decompressed_bytes = std::size_t{1} << 30;
  // The number of frames the file may predict, when known (the val and test frames of the
  // benchmark, so that one file of both splits passes for either): a text with more than
  // MaxPoseFileLines(*split_frames) lines is refused before any per-line work.
  std::optional<std::size_t> split_frames;
};

// The most lines a pose file that may predict `split_frames` frames may have: two per frame
// plus 1000. Every physical line counts, comment and blank lines too (each costs parsing
// time; a header needs a few): a file for the split needs one line per frame, and memory and
// time then follow the size of the split, not the size of the file.
std::size_t MaxPoseFileLines(std::size_t split_frames);
// Fails with "NAME has N lines, more than the M allowed ..." above MaxPoseFileLines; one pass
// over the bytes, no allocation. Lines are counted like PoseFile::lines.
Status CheckPoseFileLines(std::string_view text, std::string_view name, std::size_t split_frames);

// Parses file contents (plain text, or gzip recognised by its magic bytes: one layer, a gzip
// file inside it is refused; a UTF-8 BOM, CRLF line ends and a missing final newline are
// accepted). Collects every problem instead of stopping at the first. Never throws on bad
// input. Undecodable gzip is a `bad-compression` error, too many lines (`split_frames`) a
// `too-many-lines` error, both without parsing.
PoseFile ParsePoseFile(std::string_view contents, std::string_view name,
                       const PoseFileOptions& options = {});
// Reads and parses a file; gzip input is recognised by its magic bytes (one layer). Fails only
// when the file cannot be read or decompressed, or has too many lines for `split_frames`
// (parse problems are in the returned PoseFile, whose `name` is the file name without its
// folder).
Expected<PoseFile> ReadPoseFile(const std::filesystem::path& path,
                                const PoseFileOptions& options = {});

// Writes records (camera-to-world poses) in the given convention: a '#' header line, then
// one line per record, numbers in shortest round-trip form (full double precision); the
// confidence column is written when every record has one (never for kapture).
std::string FormatPoseFile(const std::vector<PoseRecord>& records,
                           PoseConvention convention = PoseConvention::kCameraToWorld);
// The same, written atomically.
Status WritePoseFile(const std::filesystem::path& path, const std::vector<PoseRecord>& records,
                     PoseConvention convention = PoseConvention::kCameraToWorld);

}  // namespace rio10
