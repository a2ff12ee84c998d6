#include "eval/dataset/depth_png.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "eval/dataset/dataset.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

DepthImage Pattern(int width, int height) {
  std::mt19937 rng(4);
  DepthImage depth(width, height);
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col) {
      // Smooth ramps, noise, holes and high bytes: every PNG row filter gets used.
      const bool hole = (row / 7 + col / 5) % 9 == 0;
      depth.at(col, row) =
          hole ? 0
               : static_cast<std::uint16_t>(1000 + 37 * row + 11 * col + rng() % 50 +
                                            (col % 64 == 0 ? 40000 : 0));
    }
  }
  return depth;
}

TEST(ReadDepthPngFast, SameAsOpenCvAtEveryCompressionLevel) {
  testing::TempDir dir;
  const DepthImage depth = Pattern(135, 240);
  cv::Mat mat(depth.height, depth.width, CV_16UC1, const_cast<std::uint16_t*>(depth.pixels.data()));
  for (const int level : {0, 1, 6, 9}) {
    for (const int strategy : {cv::IMWRITE_PNG_STRATEGY_DEFAULT, cv::IMWRITE_PNG_STRATEGY_FILTERED,
                               cv::IMWRITE_PNG_STRATEGY_RLE}) {
      char name[32];
      std::snprintf(name, sizeof(name), "d%d_%d.png", level, strategy);
      const fs::path path = dir / name;
      ASSERT_TRUE(
          cv::imwrite(path.string(), mat,
                      {cv::IMWRITE_PNG_COMPRESSION, level, cv::IMWRITE_PNG_STRATEGY, strategy}));
      DepthImage fast;
      const Status s = ReadDepthPngFast(path, &fast);
      ASSERT_TRUE(s.ok()) << s.message();
      EXPECT_EQ(fast.width, depth.width);
      EXPECT_EQ(fast.height, depth.height);
      EXPECT_EQ(fast.pixels, depth.pixels) << "level " << level << " strategy " << strategy;
      EXPECT_EQ(fast.pixels, ReadDepthPng(path)->pixels);
    }
  }
}

TEST(ReadDepthPngFast, OtherPngKindsFallBackToTheGeneralReader) {
  testing::TempDir dir;
  ColorImage color(8, 8, Rgb8{1, 2, 3});
  testing::WriteColorFixture(dir / "c.png", color);
  DepthImage depth;
  const Status s = ReadDepthPngFast(dir / "c.png", &depth);
  ASSERT_FALSE(s.ok());  // the general reader says what is wrong
  EXPECT_NE(s.message().find("16-bit"), std::string::npos) << s.message();
}

TEST(ReadDepthPngFast, MissingAndTruncatedFilesAreErrorsNamingTheFile) {
  testing::TempDir dir;
  DepthImage depth;
  const Status missing = ReadDepthPngFast(dir / "absent.png", &depth);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("absent.png: file not found"), std::string::npos);
  testing::WriteDepthPngFixture(dir / "d.png", Pattern(54, 96));
  fs::resize_file(dir / "d.png", fs::file_size(dir / "d.png") / 2);
  const Status truncated = ReadDepthPngFast(dir / "d.png", &depth);
  ASSERT_FALSE(truncated.ok());
  EXPECT_NE(truncated.message().find("d.png"), std::string::npos);
  EXPECT_NE(truncated.message().find("truncated"), std::string::npos) << truncated.message();
}

}  // namespace
}  // namespace rio10
