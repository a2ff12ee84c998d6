// Gzipped script bundles of the pages, keyed by file and rebuilt when the file's modification
// time or size changes (compressing the 200 KB chart bundle per request costs ~0.4 s).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>

namespace rio10 {

class BundleCache {
 public:
  // The gzip form of `bytes`, the current contents of `file`; empty when its time is unknown.
  std::string GzipOf(const std::filesystem::path& file, const std::string& bytes);

 private:
  struct Bundle {
    std::filesystem::file_time_type written;
    std::uintmax_t size_bytes = 0;
    std::string gzip;
  };
  std::mutex mutex_;
  std::map<std::filesystem::path, Bundle> bundles_;
};

}  // namespace rio10
