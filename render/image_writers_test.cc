#include "render/image_writers.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <utility>
#include <vector>

#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

Image<std::uint16_t> Ramp16() {
  Image<std::uint16_t> image(37, 23);
  for (int row = 0; row < 23; ++row) {
    for (int col = 0; col < 37; ++col) {
      image.at(col, row) = static_cast<std::uint16_t>(col * 1700 + row * 13 + (row == 5 ? 0 : 1));
    }
  }
  image.at(0, 0) = 65535;
  image.at(1, 0) = 0;
  return image;
}

TEST(ImageWriters, PngRoundTripsThroughOpenCvAtEveryLevel) {
  const Image<std::uint16_t> image = Ramp16();
  for (int level : {1, 6, 9}) {
    Expected<std::string> bytes = EncodePng16(image, level);
    ASSERT_TRUE(bytes.ok()) << bytes.message();
    const cv::Mat raw(1, static_cast<int>(bytes->size()), CV_8UC1, bytes->data());
    const cv::Mat decoded = cv::imdecode(raw, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(decoded.type(), CV_16UC1) << level;
    ASSERT_EQ(decoded.cols, 37);
    ASSERT_EQ(decoded.rows, 23);
    for (int row = 0; row < 23; ++row) {
      for (int col = 0; col < 37; ++col) {
        ASSERT_EQ(decoded.at<std::uint16_t>(row, col), image.at(col, row))
            << level << " " << col << "," << row;
      }
    }
  }
}

// The encoders write the bytes cv::imencode wrote with the parameters used before (PNG: zlib
// level, default strategy; JPEG: quality), so every file rio10 writes is unchanged.
std::string OpenCvEncode(const std::string& ext, const cv::Mat& mat,
                         const std::vector<int>& params) {
  std::vector<uchar> buffer;
  if (!cv::imencode(ext, mat, buffer, params)) return "";
  return std::string(buffer.begin(), buffer.end());
}

cv::Mat Bgr(const ColorImage& color) {
  cv::Mat bgr(color.height, color.width, CV_8UC3);
  for (int row = 0; row < color.height; ++row) {
    for (int col = 0; col < color.width; ++col) {
      const Rgb8 p = color.at(col, row);
      bgr.at<cv::Vec3b>(row, col) = cv::Vec3b(p.b, p.g, p.r);
    }
  }
  return bgr;
}

ColorImage Picture(int width, int height, unsigned seed) {
  ColorImage image(width, height);
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col) {
      seed = seed * 1664525u + 1013904223u;
      image.at(col, row) = Rgb8{static_cast<std::uint8_t>(col * 255 / width + (seed >> 28)),
                                static_cast<std::uint8_t>(row * 255 / height),
                                static_cast<std::uint8_t>(seed >> 24)};
    }
  }
  return image;
}

TEST(ImageWriters, BytesAreThoseOpenCvWrote) {
  for (const auto& [width, height] :
       std::vector<std::pair<int, int>>{{1, 1}, {37, 23}, {96, 54}, {540, 960}}) {
    SCOPED_TRACE(std::to_string(width) + "x" + std::to_string(height));
    Image<std::uint16_t> depth(width, height);
    unsigned seed = 11;
    for (std::size_t i = 0; i < depth.pixels.size(); ++i) {
      seed = seed * 1664525u + 1013904223u;
      depth.pixels[i] =
          i % 7 == 0 ? 0 : static_cast<std::uint16_t>(1500 + (i % width) * 3 + (seed >> 29));
    }
    const cv::Mat mat16(height, width, CV_16UC1, depth.pixels.data());
    for (const int level : {0, 1, 6, 9}) {
      Expected<std::string> png = EncodePng16(depth, level);
      ASSERT_TRUE(png.ok()) << png.message();
      EXPECT_TRUE(*png == OpenCvEncode(".png", mat16, {cv::IMWRITE_PNG_COMPRESSION, level}))
          << "16-bit PNG, level " << level;
    }
    const ColorImage color = Picture(width, height, 5);
    const cv::Mat bgr = Bgr(color);
    Expected<std::string> png = EncodeColor(color, ".png");
    ASSERT_TRUE(png.ok()) << png.message();
    EXPECT_TRUE(*png == OpenCvEncode(".png", bgr, {cv::IMWRITE_PNG_COMPRESSION, 1})) << "RGB PNG";
    for (const int quality : {0, 1, 50, 75, 92, 95, 96, 100}) {
      Expected<std::string> jpg = EncodeColor(color, "jpg", quality);
      ASSERT_TRUE(jpg.ok()) << jpg.message();
      EXPECT_TRUE(*jpg == OpenCvEncode(".jpg", bgr, {cv::IMWRITE_JPEG_QUALITY, quality}))
          << "JPEG quality " << quality;
    }
  }
}

TEST(ImageWriters, WritesFilesAtomicallyAndColourByExtension) {
  testing::TempDir dir;
  const Image<std::uint16_t> depth = Ramp16();
  ASSERT_TRUE(WritePng16(dir / "sub" / "d.png", depth).ok());
  const cv::Mat d = cv::imread((dir / "sub" / "d.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(d.type(), CV_16UC1);
  EXPECT_EQ(d.at<std::uint16_t>(0, 0), 65535);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir / "sub"),
                          std::filesystem::directory_iterator()),
            1);  // no temporary left behind

  ColorImage color(8, 4, Rgb8{200, 100, 50});
  color.at(3, 2) = {1, 2, 3};
  ASSERT_TRUE(WriteColorImage(dir / "c.png", color).ok());
  const cv::Mat png = cv::imread((dir / "c.png").string(), cv::IMREAD_COLOR);
  EXPECT_EQ(png.at<cv::Vec3b>(2, 3), cv::Vec3b(3, 2, 1));  // BGR on disk order of OpenCV
  EXPECT_EQ(png.at<cv::Vec3b>(0, 0), cv::Vec3b(50, 100, 200));
  ASSERT_TRUE(WriteColorImage(dir / "c.jpg", ColorImage(16, 16, Rgb8{200, 100, 50})).ok());
  const cv::Mat jpg = cv::imread((dir / "c.jpg").string(), cv::IMREAD_COLOR);
  EXPECT_NEAR(jpg.at<cv::Vec3b>(8, 8)[2], 200, 3);
  EXPECT_NEAR(jpg.at<cv::Vec3b>(8, 8)[0], 50, 3);

  EXPECT_THAT(WriteColorImage(dir / "c.bmp", color).message(), ::testing::HasSubstr("c.bmp"));
  EXPECT_FALSE(WritePng16(dir / "e.png", Image<std::uint16_t>()).ok());
}

}  // namespace
}  // namespace rio10
