#include "eval/dataset/dataset.h"

#include <gtest/gtest.h>

#include <clocale>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "eval/dataset/depth_png.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;
using testing::WriteTextFile;

constexpr const char* kIdentityPose = "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";

TEST(Dataset, ListsFramesOfASequence) {
  TempDir root;
  const fs::path seq = root / "seq01" / "seq01_02";
  WriteTextFile(seq / "frame-000002.pose.txt", kIdentityPose);
  WriteTextFile(seq / "frame-000000.pose.txt", kIdentityPose);
  WriteTextFile(seq / "frame-000001.color.jpg", "x");
  WriteTextFile(seq / "notes.txt", "not a frame");
  const auto dataset = Dataset::Open(root.path());
  ASSERT_TRUE(dataset) << dataset.message();
  const auto frames = dataset->ListFrames(SequenceId{1, 2});
  ASSERT_TRUE(frames) << frames.message();
  ASSERT_EQ(frames->size(), 3u);
  EXPECT_EQ((*frames)[0].ToString(), "seq01_02/frame-000000");
  EXPECT_EQ((*frames)[2].ToString(), "seq01_02/frame-000002");
  EXPECT_EQ(dataset->DepthPath((*frames)[1]), seq / "frame-000001.rendered.depth.png");
  EXPECT_EQ(dataset->InstancesPath((*frames)[1]),
            root / "semantics" / "seq01_02" / "frame-000001.instances.png");
}

TEST(Dataset, MissingSequenceNamesTheFolder) {
  TempDir root;
  const auto dataset = Dataset::Open(root.path());
  ASSERT_TRUE(dataset);
  const auto frames = dataset->ListFrames(SequenceId{3, 2});
  ASSERT_FALSE(frames);
  EXPECT_NE(frames.message().find("seq03/seq03_02"), std::string::npos) << frames.message();
}

TEST(Dataset, MissingRootIsAnError) { EXPECT_FALSE(Dataset::Open("/nonexistent/rio10/root")); }

TEST(PoseMatrixFile, ReadsAndWritesRoundTrip) {
  TempDir dir;
  Pose pose;
  pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  pose.translation = {0.5, -1.25, 2.0};
  ASSERT_TRUE(WritePoseMatrixFile(dir / "frame-000000.pose.txt", pose));
  const auto read = ReadPoseMatrixFile(dir / "frame-000000.pose.txt");
  ASSERT_TRUE(read) << read.message();
  EXPECT_LT((read->translation - pose.translation).norm(), 1e-8);
  EXPECT_LT(read->rotation.angularDistance(pose.rotation), 1e-8);
}

TEST(PoseMatrixFile, ErrorsNameThePathAndTheProblem) {
  TempDir dir;
  WriteTextFile(dir / "truncated.txt", "1 0 0 0\n0 1 0 0\n0 0 1");
  WriteTextFile(dir / "nan.txt", "1 0 0 0\n0 1 0 nan\n0 0 1 0\n0 0 0 1\n");
  WriteTextFile(dir / "notrot.txt", "2 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  WriteTextFile(dir / "lastrow.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 1 1\n");
  WriteTextFile(dir / "extra.txt", std::string(kIdentityPose) + "5\n");
  const std::pair<const char*, const char*> cases[] = {
      {"truncated.txt", "found 11"},    {"nan.txt", "'nan'"},
      {"notrot.txt", "not a rotation"}, {"lastrow.txt", "0 0 0 1"},
      {"extra.txt", "more than 16"},    {"missing.txt", "not found"}};
  for (const auto& [name, expected] : cases) {
    const auto pose = ReadPoseMatrixFile(dir / name);
    ASSERT_FALSE(pose) << name;
    EXPECT_NE(pose.message().find(name), std::string::npos) << pose.message();
    EXPECT_NE(pose.message().find(expected), std::string::npos) << pose.message();
  }
}

// The numbers are read with std::from_chars: the same bits as strtod in the "C" locale,
// whatever the process locale; strtod-only spellings (hex floats) are not numbers.
TEST(PoseMatrixFile, NumbersAreLocaleFreeAndBitIdentical) {
  TempDir dir;
  const char* text =
      "0.36 -0.48 0.8 1.0000000000000002\r\n0.8 0.6 0 -2.5e-3\r\n-0.48 0.64 0.6 +3.25\r\n"
      "0 0 0 1\r\n";
  WriteTextFile(dir / "p.txt", text);
  const char* previous = std::setlocale(LC_NUMERIC, nullptr);
  const std::string saved = previous != nullptr ? previous : "C";
  for (const char* name : {"de_DE.UTF-8", "de_DE.utf8", "de_DE"}) {
    if (std::setlocale(LC_NUMERIC, name) != nullptr) break;
  }
  const auto pose = ReadPoseMatrixFile(dir / "p.txt");
  std::setlocale(LC_NUMERIC, saved.c_str());
  ASSERT_TRUE(pose) << pose.message();
  EXPECT_EQ(pose->translation.x(), std::strtod("1.0000000000000002", nullptr));
  EXPECT_EQ(pose->translation.y(), std::strtod("-2.5e-3", nullptr));
  EXPECT_EQ(pose->translation.z(), 3.25);
  WriteTextFile(dir / "hex.txt", "1 0 0 0x0p0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  const auto hex = ReadPoseMatrixFile(dir / "hex.txt");
  ASSERT_FALSE(hex);
  EXPECT_NE(hex.message().find("'0x0p0' is not a finite number"), std::string::npos)
      << hex.message();
}

TEST(DepthPng, ReadsSixteenBitMillimetres) {
  TempDir dir;
  DepthImage depth(4, 3);
  depth.at(1, 2) = 65535;
  depth.at(3, 0) = 1234;
  testing::WriteDepthPngFixture(dir / "d.png", depth);
  const auto read = ReadDepthPng(dir / "d.png");
  ASSERT_TRUE(read) << read.message();
  EXPECT_EQ(read->width, 4);
  EXPECT_EQ(read->height, 3);
  EXPECT_EQ(read->pixels, depth.pixels);
}

TEST(DepthPng, RejectsEightBitTruncatedAndMissingFiles) {
  TempDir dir;
  ColorImage color(4, 4, Rgb8{10, 20, 30});
  testing::WriteColorFixture(dir / "color.png", color);
  const auto wrong_type = ReadDepthPng(dir / "color.png");
  ASSERT_FALSE(wrong_type);
  EXPECT_NE(wrong_type.message().find("16-bit single-channel"), std::string::npos);

  DepthImage depth(64, 64, 1000);
  testing::WriteDepthPngFixture(dir / "full.png", depth);
  std::ifstream in(dir / "full.png", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  WriteTextFile(dir / "truncated.png", bytes.substr(0, bytes.size() / 3));
  const auto truncated = ReadDepthPng(dir / "truncated.png");
  ASSERT_FALSE(truncated);
  EXPECT_NE(truncated.message().find("truncated.png"), std::string::npos);

  WriteTextFile(dir / "empty.png", "");
  EXPECT_NE(ReadDepthPng(dir / "empty.png").message().find("empty"), std::string::npos);
  EXPECT_NE(ReadDepthPng(dir / "none.png").message().find("not found"), std::string::npos);
}

TEST(ColorImage, ReadsRgbOrder) {
  TempDir dir;
  ColorImage color(3, 2, Rgb8{200, 100, 50});
  testing::WriteColorFixture(dir / "c.png", color);
  const auto read = ReadColorImage(dir / "c.png");
  ASSERT_TRUE(read) << read.message();
  EXPECT_EQ(read->at(2, 1), (Rgb8{200, 100, 50}));
}

TEST(ColorImage, TruncatedMissingAndEmptyFilesNameThePath) {
  TempDir dir;
  ColorImage color(64, 48);
  for (int row = 0; row < 48; ++row) {
    for (int col = 0; col < 64; ++col) {
      color.at(col, row) =
          Rgb8{static_cast<std::uint8_t>(col * 4), static_cast<std::uint8_t>(row * 5),
               static_cast<std::uint8_t>((col * row) % 256)};
    }
  }
  testing::WriteColorFixture(dir / "full.jpg", color);
  std::ifstream in(dir / "full.jpg", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_TRUE(ReadColorImage(dir / "full.jpg"));
  WriteTextFile(dir / "truncated.jpg", bytes.substr(0, bytes.size() * 2 / 3));
  const auto truncated = ReadColorImage(dir / "truncated.jpg");
  ASSERT_FALSE(truncated) << "a JPG cut to 2/3 decoded without an error";
  EXPECT_NE(truncated.message().find("truncated.jpg"), std::string::npos) << truncated.message();
  EXPECT_NE(truncated.message().find("truncated"), std::string::npos) << truncated.message();
  WriteTextFile(dir / "empty.jpg", "");
  EXPECT_NE(ReadColorImage(dir / "empty.jpg").message().find("empty.jpg: file is empty"),
            std::string::npos);
  EXPECT_NE(ReadColorImage(dir / "none.jpg").message().find("none.jpg: file not found"),
            std::string::npos);
  WriteTextFile(dir / "text.jpg", "not an image at all");
  EXPECT_NE(ReadColorImage(dir / "text.jpg").message().find("text.jpg: not a PNG or JPEG file"),
            std::string::npos);
}

TEST(InstancePng, TruncatedWrongTypeAndBadLabelFilesNameThePath) {
  TempDir dir;
  InstanceImage ids(64, 64);
  for (std::size_t i = 0; i < ids.pixels.size(); ++i)
    ids.pixels[i] = static_cast<std::uint16_t>(i % 700);
  testing::WriteInstancePngFixture(dir / "full.png", ids);
  std::ifstream in(dir / "full.png", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  WriteTextFile(dir / "truncated.png", bytes.substr(0, bytes.size() / 2));
  const auto truncated = ReadInstancePng(dir / "truncated.png");
  ASSERT_FALSE(truncated);
  EXPECT_NE(truncated.message().find("truncated.png"), std::string::npos) << truncated.message();
  testing::WriteColorFixture(dir / "color.png", ColorImage(4, 4, Rgb8{1, 2, 3}));
  const auto wrong_type = ReadInstancePng(dir / "color.png");
  ASSERT_FALSE(wrong_type);
  EXPECT_NE(wrong_type.message().find("single-channel instance PNG, found 8-bit 3-channel"),
            std::string::npos)
      << wrong_type.message();
  EXPECT_NE(ReadInstanceLabels(dir / "none.txt").message().find("none.txt: file not found"),
            std::string::npos);
  WriteTextFile(dir / "twice.txt", "1 floor\n1 wall\n");
  EXPECT_NE(ReadInstanceLabels(dir / "twice.txt").message().find("twice.txt:2: instance id 1"),
            std::string::npos);
}

TEST(InstancePng, ReadsIdsAndLabels) {
  TempDir dir;
  InstanceImage ids(5, 5);
  ids.at(2, 2) = 300;
  testing::WriteInstancePngFixture(dir / "i.png", ids);
  const auto read = ReadInstancePng(dir / "i.png");
  ASSERT_TRUE(read) << read.message();
  EXPECT_EQ(read->at(2, 2), 300);
  WriteTextFile(dir / "instances.txt", "1 floor\r\n300 office chair\n");
  const auto labels = ReadInstanceLabels(dir / "instances.txt");
  ASSERT_TRUE(labels) << labels.message();
  EXPECT_EQ(labels->at(300), "office chair");
  EXPECT_EQ(labels->at(1), "floor");
  WriteTextFile(dir / "bad.txt", "1 floor\nchair 2\n");
  const auto bad = ReadInstanceLabels(dir / "bad.txt");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.message().find("bad.txt:2"), std::string::npos) << bad.message();
}

// Only PNG (and JPEG for colour) bytes are decoded: a 223-byte DICOM file named depth.png
// used to reach OpenCV's DICOM reader (2 GB, then an abort of `rio10 eval`); a forged PNG size
// is refused before decoding. Both depth readers (the eval fast path too) say so.
TEST(DatasetImages, OnlyPngOrJpegBytesAreDecoded) {
  testing::TempDir dir;
  std::string dicom(128, '\0');
  dicom += "DICM";
  dicom += std::string(223 - dicom.size(), '\x01');
  testing::WriteTextFile(dir / "frame-000000.rendered.depth.png", dicom);
  const auto depth = ReadDepthPng(dir / "frame-000000.rendered.depth.png");
  ASSERT_FALSE(depth.ok());
  EXPECT_NE(depth.message().find("frame-000000.rendered.depth.png: not a PNG file"),
            std::string::npos)
      << depth.message();
  DepthImage fast;
  const Status fast_read = ReadDepthPngFast(dir / "frame-000000.rendered.depth.png", &fast);
  ASSERT_FALSE(fast_read.ok());
  EXPECT_EQ(fast_read.message(), depth.message());
  const auto color = ReadColorImage(dir / "frame-000000.rendered.depth.png");
  ASSERT_FALSE(color.ok());
  EXPECT_NE(color.message().find("not a PNG or JPEG file"), std::string::npos) << color.message();

  std::string huge = "\x89PNG\r\n\x1a\n";
  huge += std::string("\0\0\0\x0dIHDR", 8);
  huge += std::string("\x00\x00\x7f\xff\x00\x00\x7f\xff\x10\x00\x00\x00\x00", 13);
  testing::WriteTextFile(dir / "huge.png", huge);
  const auto forged = ReadDepthPng(dir / "huge.png");
  ASSERT_FALSE(forged.ok());
  EXPECT_NE(forged.message().find("32767 x 32767 pixels"), std::string::npos) << forged.message();
  const Status forged_fast = ReadDepthPngFast(dir / "huge.png", &fast);
  ASSERT_FALSE(forged_fast.ok());
  EXPECT_NE(forged_fast.message().find("32767 x 32767 pixels"), std::string::npos)
      << forged_fast.message();
}

}  // namespace
}  // namespace rio10
