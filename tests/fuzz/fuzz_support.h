// Helpers shared by the fuzz targets (tests/fuzz/*_fuzz.cc): the input as text, a per-process
// scratch folder for APIs that take a path, and splitting one input into several files.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

namespace rio10::fuzz {

inline std::string_view AsText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// $TMPDIR/rio10_fuzz_<pid>/, created on first use and removed at exit.
const std::filesystem::path& ScratchDir();

// Writes `bytes` to ScratchDir()/name (replacing it) and returns the path. Aborts if the file
// cannot be written: that is a broken machine, not a finding.
std::filesystem::path WriteScratchFile(std::string_view name, std::string_view bytes);

// Splits `bytes` at every `separator` byte into at most `max_parts` parts (the last part keeps
// any further separators). Always returns at least one part.
std::vector<std::string_view> SplitInput(std::string_view bytes, char separator,
                                         std::size_t max_parts);

}  // namespace rio10::fuzz
