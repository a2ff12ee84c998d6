// Image files the renderer writes (SPEC sections 2 and 6): 16-bit grey PNG for depth (mm) and
// instance/class ids, 8-bit colour as JPG or PNG. Files are written to a temporary sibling and
// renamed into place (nothing half-written). The default 16-bit PNG encoder was chosen by
// measurement (tests/bench/render_bench.cc, docs/PERFORMANCE.md "Renderer").
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "metrics/base/expected.h"
#include "metrics/base/image.h"

namespace rio10 {

enum class PngEncoder {
  kSpng,    // libspng at zlib `level`, libspng's default filter choice
  kOpenCv,  // cv::imencode with IMWRITE_PNG_COMPRESSION = level
  kOiio,    // OpenImageIO with its default PNG settings (the slow reference)
};
// OpenCV at level 1 measured fastest (540x960 depth: OpenCV 7.0 ms, libspng 11.9 ms,
// OpenImageIO 15.4 ms CPU per image; docs/PERFORMANCE.md "Renderer").
inline constexpr PngEncoder kDefaultPngEncoder = PngEncoder::kOpenCv;

// A 16-bit single-channel PNG in memory. `level` is the zlib level (ignored by kOiio).
Expected<std::string> EncodePng16(const Image<std::uint16_t>& image,
                                  PngEncoder encoder = kDefaultPngEncoder, int level = 1);
// An 8-bit RGB image as ".png" (level 1) or ".jpg"/".jpeg" (quality 0..100) in memory.
Expected<std::string> EncodeColor(const ColorImage& image, std::string_view extension,
                                  int jpeg_quality = 95);

// Writes `bytes` to `path` through a temporary sibling and a rename; creates parent folders.
Status WriteBytesReplacing(const std::filesystem::path& path, std::string_view bytes);

// 16-bit PNG of depth in millimetres or ids (0 = none).
Status WritePng16(const std::filesystem::path& path, const Image<std::uint16_t>& image);
// Colour image, format by extension (.png, .jpg, .jpeg).
Status WriteColorImage(const std::filesystem::path& path, const ColorImage& image,
                       int jpeg_quality = 95);

}  // namespace rio10
