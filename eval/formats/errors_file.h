// errors.txt: `frame_id dt dr dcre` per predicted frame (dt in metres, dr in degrees), the
// official evaluator's per-frame output. One writer serves `rio10 eval` and the leaderboard's
// errors answer, so both give the same bytes (docs/FORMATS.md, "errors.txt").
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "eval/formats/frame_id.h"
#include "metrics/base/expected.h"

namespace rio10 {

struct FrameErrors {
  FrameId frame;
  double dt_m = 0;
  double dr_deg = 0;
  double dcre = 0;
  std::optional<double> confidence;
};

// The official evaluator writes DCRE -1 for a frame it could not measure (no depth map).
inline constexpr double kUnmeasuredDcre = -1;
inline bool DcreMeasured(const FrameErrors& e) { return e.dcre != kUnmeasuredDcre; }

// errors.txt contents: one line per entry in the given order, numbers in shortest round-trip
// form (a non-finite value as `nan`).
std::string FormatErrorsFile(const std::vector<FrameErrors>& errors);

// Parses an errors file (ours or the official evaluator's): `frame_id dt dr dcre` per line,
// '#' comments, an optional `frame dt dr dcre` header before the first row. Errors name
// `name` and the line: wrong column count, bad frame id, a value that is not a number, a
// negative DCRE other than -1 (kUnmeasuredDcre), a frame listed twice.
Expected<std::vector<FrameErrors>> ParseErrorsFile(std::string_view text, const std::string& name);
Expected<std::vector<FrameErrors>> ReadErrorsFile(const std::filesystem::path& path);

}  // namespace rio10
