#include "tests/testing/fixture_files.h"

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "metrics/base/file_io.h"

namespace rio10::testing {
namespace {

void CreateParent(const std::filesystem::path& path) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
}

void WriteMat(const std::filesystem::path& path, const cv::Mat& image) {
  CreateParent(path);
  if (!cv::imwrite(path.string(), image)) {
    throw std::runtime_error("fixture: cannot write " + path.string());
  }
}

cv::Mat Wrap16(const Image<std::uint16_t>& image) {
  return cv::Mat(image.height, image.width, CV_16UC1,
                 const_cast<std::uint16_t*>(image.pixels.data()))
      .clone();
}

}  // namespace

void WriteTextFile(const std::filesystem::path& path, std::string_view contents) {
  CreateParent(path);
  std::ofstream out(path, std::ios::binary);
  out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
  if (!out) throw std::runtime_error("fixture: cannot write " + path.string());
}

std::string ReadTextFile(const std::filesystem::path& path) {
  Expected<std::string> bytes = ReadFile(path);
  return bytes.ok() ? std::move(*bytes) : std::string();
}

void WriteDepthPngFixture(const std::filesystem::path& path, const DepthImage& depth_mm) {
  WriteMat(path, Wrap16(depth_mm));
}

void WriteInstancePngFixture(const std::filesystem::path& path, const InstanceImage& ids) {
  WriteMat(path, Wrap16(ids));
}

void WriteColorFixture(const std::filesystem::path& path, const ColorImage& color) {
  cv::Mat bgr(color.height, color.width, CV_8UC3);
  for (int row = 0; row < color.height; ++row) {
    for (int col = 0; col < color.width; ++col) {
      const Rgb8 p = color.at(col, row);
      bgr.at<cv::Vec3b>(row, col) = cv::Vec3b(p.b, p.g, p.r);
    }
  }
  WriteMat(path, bgr);
}

ColorImage ReadColorFixture(const std::filesystem::path& path) {
  const cv::Mat bgr = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (bgr.empty()) throw std::runtime_error("fixture: cannot read " + path.string());
  ColorImage color(bgr.cols, bgr.rows);
  for (int row = 0; row < bgr.rows; ++row) {
    for (int col = 0; col < bgr.cols; ++col) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(row, col);
      color.at(col, row) = Rgb8{p[2], p[1], p[0]};
    }
  }
  return color;
}

}  // namespace rio10::testing
