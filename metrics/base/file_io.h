// Nothing half-written: every output file is written to a temporary sibling and renamed into
// place, so a crash or a full disk leaves either the old file or the new one.
#pragma once

#include <filesystem>
#include <string_view>

#include "metrics/base/expected.h"

namespace rio10 {

// Writes `contents` to `path` atomically, creating parent folders.
Status WriteFileAtomically(const std::filesystem::path& path, std::string_view contents);

}  // namespace rio10
