// The exit code of a verb whose --data ROOT did not open: a folder that does not exist is a
// bad argument (2, like a missing file in every verb), one that exists but is no usable
// dataset is unusable input (1).
#pragma once

#include <filesystem>

namespace rio10 {

inline int DatasetOpenExitCode(const std::filesystem::path& root) {
  std::error_code ec;
  return std::filesystem::is_directory(root, ec) ? 1 : 2;
}

}  // namespace rio10
