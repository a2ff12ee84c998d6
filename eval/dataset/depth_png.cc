#include "eval/dataset/depth_png.h"

#include <string>

#include "eval/dataset/dataset.h"

namespace rio10 {

Status ReadDepthPngFast(const std::filesystem::path& path, DepthImage* depth_mm) {
  thread_local std::string file_bytes;
  return ReadDepthPngInto(path, file_bytes, *depth_mm);
}

}  // namespace rio10
