#include "tests/testing/temp_dir.h"

#include <cstdlib>
#include <stdexcept>

namespace rio10::testing {

TempDir::TempDir(const std::string& prefix) {
  std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    throw std::runtime_error("cannot create a temporary folder from " + pattern);
  }
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::filesystem::path SourceDir() {
  const char* dir = std::getenv("RIO10_SOURCE_DIR");
  return dir != nullptr ? dir : ".";
}

std::filesystem::path BinaryDir() {
  const char* dir = std::getenv("RIO10_BINARY_DIR");
  return dir != nullptr ? dir : ".";
}

}  // namespace rio10::testing
