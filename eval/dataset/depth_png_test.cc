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

// The IDAT chunks of a PNG file (by their type bytes; the test images hold no such text).
int IdatCount(const fs::path& path) {
  const std::string bytes = testing::ReadTextFile(path);
  int count = 0;
  for (std::size_t at = bytes.find("IDAT"); at != std::string::npos;
       at = bytes.find("IDAT", at + 4))
    ++count;
  return count;
}

TEST(ReadDepthPngFast, SameAsOpenCvAtEveryCompressionLevel) {
  testing::TempDir dir;
  const DepthImage depth = Pattern(135, 240);
  cv::Mat mat(depth.height, depth.width, CV_16UC1, const_cast<std::uint16_t*>(depth.pixels.data()));
  bool several_idats = false;
  // A small one in one IDAT chunk (libpng writes chunks of 8 KiB).
  testing::WriteDepthPngFixture(dir / "small.png", Pattern(9, 7));
  ASSERT_EQ(IdatCount(dir / "small.png"), 1);
  DepthImage small;
  ASSERT_TRUE(ReadDepthPngFast(dir / "small.png", &small).ok());
  EXPECT_EQ(small.pixels, Pattern(9, 7).pixels);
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
      if (IdatCount(path) > 1) several_idats = true;
    }
  }
  EXPECT_TRUE(several_idats);
}

// A flipped byte anywhere (the compressed data, its CRC, the header): the same verdict and
// message as ReadDepthPng, which decides through libspng on every file not certainly intact.
TEST(ReadDepthPngFast, DamagedFilesAreRefusedAsByReadDepthPng) {
  testing::TempDir dir;
  testing::WriteDepthPngFixture(dir / "d.png", Pattern(54, 96));
  const std::string bytes = testing::ReadTextFile(dir / "d.png");
  int refused = 0;
  DepthImage fast;
  for (std::size_t at = 8; at < bytes.size(); at += 5) {
    std::string damaged = bytes;
    damaged[at] = static_cast<char>(damaged[at] ^ 0x24);
    testing::WriteTextFile(dir / "damaged.png", damaged);
    const Status read = ReadDepthPngFast(dir / "damaged.png", &fast);
    const auto general = ReadDepthPng(dir / "damaged.png");
    ASSERT_EQ(read.ok(), general.ok())
        << at << ": " << (read.ok() ? general.message() : read.message());
    if (!read.ok()) {
      ++refused;
      EXPECT_EQ(read.message(), general.message()) << at;
      EXPECT_NE(read.message().find("damaged.png: "), std::string::npos) << read.message();
    } else {
      EXPECT_EQ(fast.pixels, general->pixels) << at;
    }
  }
  EXPECT_GT(refused, static_cast<int>(bytes.size() / 5) * 9 / 10);  // a CRC fails nearly always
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
