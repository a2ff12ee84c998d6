#include "render/image_writers.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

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
