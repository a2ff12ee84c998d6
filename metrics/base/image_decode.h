// The one decoder of dataset images and mesh textures: PNG through libspng, JPEG through
// libjpeg-turbo's TurboJPEG API, nothing else. The first bytes decide; no other format's
// decoder ever sees the bytes (a DICOM file named .png is refused here). Pixels are those
// OpenCV 4's cv::imdecode (IMREAD_COLOR, IMREAD_UNCHANGED) and OpenImageIO's 8-bit texture
// read returned before, bit for bit (metrics/base/image_decode_test.cc compares them).
// Every error names the file; sizes are bounded before anything is allocated.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "metrics/base/expected.h"
#include "metrics/base/image.h"

namespace rio10 {

// A dataset image is 540 x 960; this bound only keeps a forged header from allocating GBs.
inline constexpr std::uint64_t kMaxImagePixels = std::uint64_t{1} << 26;

enum class ImageFormat { kPng, kJpeg };
// By the signature: PNG (89 'PNG' 0D 0A 1A 0A) or JPEG (FF D8 FF); nullopt for anything else.
std::optional<ImageFormat> SniffImageFormat(std::string_view bytes);

// Refuses (naming `name`) bytes that are not `allowed`'s signature, a PNG whose header is cut
// or declares more than kMaxImagePixels, and a JPEG without an end-of-image marker after its
// last scan (libjpeg would fill the missing rows with grey and report nothing).
Status CheckImageBytes(std::string_view bytes, std::string_view name, bool jpeg_allowed);

// A PNG as cv::imdecode(IMREAD_UNCHANGED) returns it: 1 channel (grey, also with tRNS),
// 3 (RGB, palette) or 4 (with alpha, or a tRNS chunk on RGB/palette); 8 or 16 bits.
struct PngLayout {
  int width = 0;
  int height = 0;
  int channels = 0;
  int bit_depth = 0;
  std::string Describe() const;  // "16-bit 1-channel"
};
Expected<PngLayout> ReadPngLayout(std::string_view bytes, std::string_view name);

// The samples of a one-channel PNG (`layout.channels == 1`) as IMREAD_UNCHANGED: 16-bit
// values as stored, 8-bit values, 1/2/4-bit values scaled to 8 bits (x 255, 85, 17).
Expected<Image<std::uint16_t>> DecodeGreyPng(std::string_view bytes, std::string_view name);
// DecodeGreyPng into `image`, whose pixel buffer is reused (a reader of one depth map a frame
// allocates it once); `image` is unspecified after an error.
Status DecodeGreyPngInto(std::string_view bytes, std::string_view name,
                         Image<std::uint16_t>& image);

// 8-bit RGB of a PNG or JPEG as cv::imdecode(IMREAD_COLOR) (which orders it BGR): alpha
// dropped, 16-bit samples cut to their high byte, grey repeated, palettes expanded, the EXIF
// orientation applied. CMYK JPEGs are refused (RIO10 has none).
Expected<ColorImage> DecodeColorImage(std::string_view bytes, std::string_view name);

// 8-bit RGB of a PNG or JPEG texture as OpenImageIO read it into 8-bit RGB: pixels as stored
// (no EXIF rotation), grey repeated. Refused: alpha (OpenImageIO premultiplied it), 16-bit
// samples (it rescaled them) and CMYK; RIO10's textures are 8-bit RGB.
Expected<ColorImage> DecodeTextureImage(std::string_view bytes, std::string_view name);

}  // namespace rio10
