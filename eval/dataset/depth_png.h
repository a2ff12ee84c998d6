// Fast reader for the 16-bit greyscale depth PNGs of the RIO10 layout
// (docs/FORMATS.md#dataset-layout): chunks parsed here, the zlib stream inflated with libdeflate
// (about 2-3x faster than zlib, which libspng uses), PNG row filters undone in place.
// Only what depth maps use: 16-bit, greyscale, not interlaced; anything else falls back to the
// general decoder (eval/dataset/dataset.h ReadDepthPng), so every valid PNG is still read.
#pragma once

#include <filesystem>

#include "metrics/base/expected.h"
#include "metrics/base/image.h"

namespace rio10 {

// Reads `path` into `depth_mm` (reusing its buffer). Thread-safe. Errors name the file.
Status ReadDepthPngFast(const std::filesystem::path& path, DepthImage* depth_mm);

}  // namespace rio10
