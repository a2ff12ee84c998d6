// A fresh folder under the system temp dir, removed with everything in it on destruction.
#pragma once

#include <filesystem>
#include <string>

namespace rio10::testing {

class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "rio10-test");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// The source tree root (RIO10_SOURCE_DIR, set by CTest) and the build folder (RIO10_BINARY_DIR).
std::filesystem::path SourceDir();
std::filesystem::path BinaryDir();

}  // namespace rio10::testing
