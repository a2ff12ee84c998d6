// Image files the renderer writes (docs/FORMATS.md#meshes-and-rendered-views): 16-bit grey PNG for
// depth (mm) and instance/class ids, 8-bit colour as JPG or PNG. Files are written to a temporary
// sibling and renamed into place (nothing half-written). PNG through libpng, JPEG through
// TurboJPEG, with the settings cv::imencode used: the bytes are the ones OpenCV wrote
// (render/image_writers_test.cc compares them). zlib level 1 for PNG was chosen by measurement
// (tests/bench/render_bench.cc, docs/PERFORMANCE.md "Renderer").
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "metrics/base/expected.h"
#include "metrics/base/image.h"

namespace rio10 {

// A 16-bit single-channel PNG in memory (zlib `level`).
Expected<std::string> EncodePng16(const Image<std::uint16_t>& image, int level = 1);
// An 8-bit RGB image as ".png" (level 1) or ".jpg"/".jpeg" (quality 0..100) in memory.
Expected<std::string> EncodeColor(const ColorImage& image, std::string_view extension,
                                  int jpeg_quality = 95);

// 16-bit PNG of depth in millimetres or ids (0 = none).
Status WritePng16(const std::filesystem::path& path, const Image<std::uint16_t>& image);
// Colour image, format by extension (.png, .jpg, .jpeg).
Status WriteColorImage(const std::filesystem::path& path, const ColorImage& image,
                       int jpeg_quality = 95);

}  // namespace rio10
