#include "render/image_writers.h"

#include <algorithm>
#include <cctype>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "metrics/base/file_io.h"

namespace rio10 {
namespace {

std::string LowerExtension(std::string_view extension) {
  std::string ext(extension);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (!ext.empty() && ext[0] != '.') ext.insert(ext.begin(), '.');
  return ext;
}

Expected<std::string> EncodeOpenCv16(const Image<std::uint16_t>& image, int level) {
  const cv::Mat mat(image.height, image.width, CV_16UC1,
                    const_cast<std::uint16_t*>(image.pixels.data()));
  std::vector<uchar> buffer;
  if (!cv::imencode(".png", mat, buffer, {cv::IMWRITE_PNG_COMPRESSION, level})) {
    return Error{"OpenCV: cannot encode a 16-bit PNG"};
  }
  return std::string(buffer.begin(), buffer.end());
}

}  // namespace

Expected<std::string> EncodePng16(const Image<std::uint16_t>& image, int level) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * image.height) {
    return Error{"cannot encode an empty or inconsistent image as PNG"};
  }
  return EncodeOpenCv16(image, level);
}

Expected<std::string> EncodeColor(const ColorImage& image, std::string_view extension,
                                  int jpeg_quality) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * image.height) {
    return Error{"cannot encode an empty or inconsistent colour image"};
  }
  const std::string ext = LowerExtension(extension);
  std::vector<int> params;
  if (ext == ".png") {
    params = {cv::IMWRITE_PNG_COMPRESSION, 1};
  } else if (ext == ".jpg" || ext == ".jpeg") {
    params = {cv::IMWRITE_JPEG_QUALITY, std::clamp(jpeg_quality, 0, 100)};
  } else {
    return Error{"colour images are written as .png or .jpg, not '" + ext + "'"};
  }
  cv::Mat bgr(image.height, image.width, CV_8UC3);
  for (int row = 0; row < image.height; ++row) {
    auto* out = bgr.ptr<cv::Vec3b>(row);
    for (int col = 0; col < image.width; ++col) {
      const Rgb8& c = image.at(col, row);
      out[col] = cv::Vec3b(c.b, c.g, c.r);
    }
  }
  std::vector<uchar> buffer;
  if (!cv::imencode(ext, bgr, buffer, params)) return Error{"OpenCV: cannot encode " + ext};
  return std::string(buffer.begin(), buffer.end());
}

Status WritePng16(const std::filesystem::path& path, const Image<std::uint16_t>& image) {
  Expected<std::string> bytes = EncodePng16(image);
  if (!bytes.ok()) return Error{path.string() + ": " + bytes.message()};
  return WriteFileAtomically(path, *bytes);
}

Status WriteColorImage(const std::filesystem::path& path, const ColorImage& image,
                       int jpeg_quality) {
  Expected<std::string> bytes = EncodeColor(image, path.extension().string(), jpeg_quality);
  if (!bytes.ok()) return Error{path.string() + ": " + bytes.message()};
  return WriteFileAtomically(path, *bytes);
}

}  // namespace rio10
