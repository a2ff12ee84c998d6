// Every image of a synthetic world decodes through metrics/base/image_decode.h (what the dataset
// readers and the mesh loader use) to the same bytes as the decoders used before: cv::imdecode
// (IMREAD_COLOR for colour, IMREAD_UNCHANGED for depth and instances) and OpenImageIO for the
// textures. Full-size frames (540 x 960), as `rio10 synth` writes them.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "eval/synth/synth_dataset.h"
#include "metrics/base/image_decode.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/reference_decode.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

bool EndsWith(const std::string& text, std::string_view suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

TEST(SynthImages, DecodeAsOpenCvAndOpenImageIoDid) {
  testing::TempDir dir;
  SynthOptions options;
  options.root = dir / "world";
  options.scenes = 1;
  options.rescans = 2;
  options.frames = 3;
  options.quiet = true;
  ASSERT_TRUE(GenerateSynthDataset(options));
  int colour = 0, grey = 0, textures = 0;
  for (const auto& entry : fs::recursive_directory_iterator(options.root)) {
    const std::string path = entry.path().string();
    if (!entry.is_regular_file() || !(EndsWith(path, ".png") || EndsWith(path, ".jpg"))) continue;
    SCOPED_TRACE(path);
    const std::string bytes = testing::ReadTextFile(entry.path());
    if (EndsWith(path, ".color.jpg")) {
      const auto decoded = DecodeColorImage(bytes, path);
      const auto expected = testing::OpenCvColor(bytes);
      ASSERT_TRUE(decoded.ok()) << decoded.message();
      ASSERT_TRUE(expected.has_value());
      EXPECT_EQ(decoded->width, expected->width);
      EXPECT_TRUE(decoded->pixels == expected->pixels);
      ++colour;
    } else if (EndsWith(path, ".depth.png") || EndsWith(path, ".instances.png")) {
      const auto decoded = DecodeGreyPng(bytes, path);
      const auto expected = testing::OpenCvUnchangedDecode(bytes);
      ASSERT_TRUE(decoded.ok()) << decoded.message();
      ASSERT_TRUE(expected.has_value());
      EXPECT_EQ(expected->channels, 1);
      EXPECT_EQ(decoded->width, expected->grey.width);
      EXPECT_TRUE(decoded->pixels == expected->grey.pixels);
      ++grey;
    } else {  // mesh.refined_0.png
      const auto decoded = DecodeTextureImage(bytes, path);
      const auto expected = testing::OiioTexture(entry.path());
      ASSERT_TRUE(decoded.ok()) << decoded.message();
      ASSERT_TRUE(expected.has_value());
      EXPECT_EQ(decoded->width, expected->width);
      EXPECT_TRUE(decoded->pixels == expected->pixels);
      // The same texture read as a colour image (cv::imdecode) too.
      const auto as_colour = testing::OpenCvColor(bytes);
      ASSERT_TRUE(as_colour.has_value());
      EXPECT_TRUE(decoded->pixels == as_colour->pixels);
      ++textures;
    }
  }
  EXPECT_EQ(colour, 3 * 3);  // train, val and test sequences x 3 frames
  EXPECT_GE(grey, 3 * 3);
  EXPECT_EQ(textures, 3);  // one per model
}

}  // namespace
}  // namespace rio10
