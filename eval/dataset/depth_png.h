// The eval path's depth reader for the 16-bit greyscale depth PNGs of the RIO10 layout
// (docs/FORMATS.md#dataset-layout): ReadDepthPng (eval/dataset/dataset.h) with the file bytes
// in a thread's buffer and the pixels in the caller's, so reading one depth map a frame
// allocates nothing. The same checks, decoder (metrics/base/image_decode.h, whose fast path
// metrics/base/png_plain_decode.h is the one PNG inflate and unfilter code) and messages.
#pragma once

#include <filesystem>

#include "metrics/base/expected.h"
#include "metrics/base/image.h"

namespace rio10 {

// Reads `path` into `depth_mm` (reusing its buffer). Thread-safe. Errors name the file.
Status ReadDepthPngFast(const std::filesystem::path& path, DepthImage* depth_mm);

}  // namespace rio10
