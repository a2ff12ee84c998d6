// The one way a pose file's problems are printed (rio10 eval, validate, render, stats and the
// messages of an unusable ground-truth file): `FILE:LINE: error|warning: MESSAGE`, then
// `  hint: HINT` when there is one, then `FILE: N more problems not shown` past the cap.
#pragma once

#include <cstddef>
#include <limits>
#include <string>

#include "eval/formats/pose_file.h"

namespace rio10 {

struct ProblemListing {
  bool errors_only = false;
  bool hints = true;
  std::size_t max_shown = std::numeric_limits<std::size_t>::max();
  std::string indent;  // put before every line (e.g. inside an error message)
};

// The problems of `file` (named by file.name), one per line, each line ending in '\n'.
std::string FormatPoseFileProblems(const PoseFile& file, const ProblemListing& listing = {});

}  // namespace rio10
