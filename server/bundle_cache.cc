#include "server/bundle_cache.h"

#include "eval/formats/pose_file.h"
#include "metrics/base/gzip.h"

namespace rio10 {

std::string BundleCache::GzipOf(const std::filesystem::path& file, const std::string& bytes) {
  std::error_code ec;
  const std::filesystem::file_time_type written = std::filesystem::last_write_time(file, ec);
  if (ec) return {};
  const std::lock_guard<std::mutex> lock(mutex_);
  Bundle& bundle = bundles_[file];
  if (bundle.gzip.empty() || bundle.written != written || bundle.size_bytes != bytes.size()) {
    bundle = {written, bytes.size(), Gzip(bytes)};
  }
  return bundle.gzip;
}

}  // namespace rio10
