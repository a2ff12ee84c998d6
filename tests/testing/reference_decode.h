// Tests only (header-only): the decoders rio10 used before metrics/base/image_decode.h, as
// references the new decoders must equal byte for byte: cv::imdecode with the flags the dataset
// readers passed, and OpenImageIO's 8-bit read of a mesh texture. A test including this links
// opencv_imgcodecs and PkgConfig::OIIO.
#pragma once

#include <OpenImageIO/imageio.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string_view>
#include <vector>

#include "metrics/base/image.h"

namespace rio10::testing {

inline cv::Mat OpenCvDecode(std::string_view bytes, int flags) {
  const std::vector<unsigned char> buffer(bytes.begin(), bytes.end());
  try {
    return cv::imdecode(buffer, flags);
  } catch (const cv::Exception&) {
    return cv::Mat();
  }
}

// cv::imdecode(IMREAD_COLOR), turned from BGR into RGB; nullopt when OpenCV fails.
inline std::optional<ColorImage> OpenCvColor(std::string_view bytes) {
  const cv::Mat bgr = OpenCvDecode(bytes, cv::IMREAD_COLOR);
  if (bgr.empty()) return std::nullopt;
  ColorImage color(bgr.cols, bgr.rows);
  for (int row = 0; row < bgr.rows; ++row) {
    for (int col = 0; col < bgr.cols; ++col) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(row, col);
      color.at(col, row) = Rgb8{p[2], p[1], p[0]};
    }
  }
  return color;
}

// cv::imdecode(IMREAD_UNCHANGED): channels, bits, and for one channel the samples.
struct OpenCvUnchanged {
  int channels = 0;
  int bit_depth = 0;
  Image<std::uint16_t> grey;  // one-channel images only
};
inline std::optional<OpenCvUnchanged> OpenCvUnchangedDecode(std::string_view bytes) {
  const cv::Mat mat = OpenCvDecode(bytes, cv::IMREAD_UNCHANGED);
  if (mat.empty()) return std::nullopt;
  OpenCvUnchanged out;
  out.channels = mat.channels();
  out.bit_depth = mat.depth() == CV_16U ? 16 : mat.depth() == CV_8U ? 8 : 0;
  if (out.channels == 1) {
    cv::Mat wide;
    mat.convertTo(wide, CV_16U);
    out.grey = Image<std::uint16_t>(wide.cols, wide.rows);
    for (int row = 0; row < wide.rows; ++row) {
      for (int col = 0; col < wide.cols; ++col)
        out.grey.at(col, row) = wide.at<std::uint16_t>(row, col);
    }
  }
  return out;
}

// OpenImageIO's read into 8-bit (render/obj_io.cc's texture reader until it was replaced):
// the first three channels, or the first repeated for fewer than three.
inline std::optional<ColorImage> OiioTexture(const std::filesystem::path& path) {
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) {
    (void)OIIO::geterror();
    return std::nullopt;
  }
  const OIIO::ImageSpec& spec = in->spec();
  const int channels = spec.nchannels;
  if (spec.width <= 0 || spec.height <= 0 || channels <= 0) return std::nullopt;
  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(spec.width) * spec.height * channels);
  if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::UINT8, pixels.data())) {
    (void)in->geterror();
    return std::nullopt;
  }
  ColorImage image(spec.width, spec.height);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    const std::uint8_t* p = &pixels[i * channels];
    image.pixels[i] = channels >= 3 ? Rgb8{p[0], p[1], p[2]} : Rgb8{p[0], p[0], p[0]};
  }
  return image;
}

}  // namespace rio10::testing
