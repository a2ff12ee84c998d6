#include "eval/formats/pose_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <fstream>
#include <string>

#include "metrics/base/gzip.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;
using testing::WriteTextFile;

constexpr const char* kLine0 = "seq02_03/frame-000000 1 0 0 0 0.5 -1.25 2\n";
constexpr const char* kLine1 = "seq02_03/frame-000001 0 1 0 0 1 2 3\n";

// A gzip file written by zlib's own gz* API (independent of the code under test).
void WriteGzipFixture(const std::filesystem::path& path, const std::string& contents) {
  gzFile out = gzopen(path.c_str(), "wb");
  ASSERT_NE(out, nullptr);
  ASSERT_EQ(gzwrite(out, contents.data(), static_cast<unsigned>(contents.size())),
            static_cast<int>(contents.size()));
  ASSERT_EQ(gzclose(out), Z_OK);
}

Pose SomePose(int i) {
  Pose pose;
  pose.rotation = Eigen::Quaterniond(
      Eigen::AngleAxisd(0.3 + 0.1 * i, Eigen::Vector3d(1, -2, 0.5 + i).normalized()));
  pose.translation = {0.25 * i - 1, 1.5 - 0.125 * i, 0.1 * i * i};
  return pose;
}

std::vector<PoseRecord> SomeRecords(int count, bool confidence) {
  std::vector<PoseRecord> records;
  for (int i = 0; i < count; ++i) {
    PoseRecord record;
    record.frame = FrameId{SequenceId{2, 3 + i % 2}, 10 * i};
    record.world_from_cam = SomePose(i);
    if (confidence) record.confidence = 0.5 * i;
    records.push_back(record);
  }
  return records;
}

void ExpectSamePose(const Pose& a, const Pose& b, double tolerance) {
  EXPECT_LT((a.translation - b.translation).norm(), tolerance);
  EXPECT_LT(std::abs(std::abs(a.rotation.dot(b.rotation)) - 1), tolerance);
}

TEST(PoseFile, ParsesTheSpecExample) {
  const PoseFile file = ParsePoseFile(
      "# optional comment lines start with '#'\n"
      "seq02_03/frame-000000 0.468 -0.841 -0.238 0.123 -2.371 -0.590 0.044\n",
      "PRED.txt");
  EXPECT_EQ(file.name, "PRED.txt");
  ASSERT_EQ(file.records.size(), 1u);
  EXPECT_EQ(file.lines, 2u);
  EXPECT_EQ(file.comment_lines, 1u);
  const PoseRecord& r = file.records[0];
  EXPECT_EQ(r.frame.ToString(), "seq02_03/frame-000000");
  EXPECT_EQ(r.line, 2);
  EXPECT_FALSE(r.confidence.has_value());
  EXPECT_FALSE(file.has_confidence);
  // Norm sqrt(0.468^2 + 0.841^2 + 0.238^2 + 0.123^2) = 0.999... within 1e-3: silently unit.
  EXPECT_NEAR(r.world_from_cam.rotation.norm(), 1.0, 1e-12);
  EXPECT_NEAR(r.world_from_cam.rotation.w(),
              0.468 / std::sqrt(0.468 * 0.468 + 0.841 * 0.841 + 0.238 * 0.238 + 0.123 * 0.123),
              1e-12);
  EXPECT_EQ(r.world_from_cam.translation, Eigen::Vector3d(-2.371, -0.590, 0.044));
  EXPECT_TRUE(file.problems.empty());
  EXPECT_EQ(file.normalised, 0u);
  EXPECT_TRUE(file.usable());
}

TEST(PoseFile, AnyRunOfSpacesAndTabsSeparates) {
  const PoseFile file =
      ParsePoseFile("  seq02_03/frame-000007\t\t1  0 \t0 0   0.5\t-1.25 2  \t\n", "p.txt");
  ASSERT_EQ(file.records.size(), 1u) << (file.problems.empty() ? "" : file.problems[0].message);
  EXPECT_EQ(file.records[0].frame.index, 7);
  EXPECT_EQ(file.records[0].world_from_cam.translation, Eigen::Vector3d(0.5, -1.25, 2));
}

TEST(PoseFile, CrlfBomAndMissingFinalNewline) {
  const std::string text = std::string("\xEF\xBB\xBF") + "# header\r\n" +
                           "seq02_03/frame-000000 1 0 0 0 0.5 -1.25 2\r\n" +
                           "seq02_03/frame-000001 0 1 0 0 1 2 3";
  const PoseFile file = ParsePoseFile(text, "p.txt");
  EXPECT_TRUE(file.problems.empty()) << file.problems[0].message;
  ASSERT_EQ(file.records.size(), 2u);
  EXPECT_EQ(file.lines, 3u);
  EXPECT_EQ(file.comment_lines, 1u);
  EXPECT_EQ(file.records[1].line, 3);
  EXPECT_EQ(file.records[1].world_from_cam.translation, Eigen::Vector3d(1, 2, 3));
}

TEST(PoseFile, BlankLinesCountAsComments) {
  const PoseFile file = ParsePoseFile(std::string("\n   \n") + kLine0 + "\t\n", "p.txt");
  EXPECT_EQ(file.comment_lines, 3u);
  EXPECT_EQ(file.records.size(), 1u);
  EXPECT_EQ(file.records[0].line, 3);
}

TEST(PoseFile, WrongColumnCountIsAnErrorWithLineAndText) {
  const PoseFile file =
      ParsePoseFile(std::string(kLine0) + "seq02_03/frame-000001 1 0 0 0 0.5 -1.25\n", "p.txt");
  ASSERT_EQ(file.problems.size(), 1u);
  const PoseFileProblem& p = file.problems[0];
  EXPECT_TRUE(p.is_error());
  EXPECT_EQ(p.code, "column-count");
  EXPECT_EQ(p.line, 2);
  EXPECT_EQ(p.text, "seq02_03/frame-000001 1 0 0 0 0.5 -1.25");
  EXPECT_THAT(p.message, HasSubstr("found 7"));
  EXPECT_THAT(p.hint, HasSubstr("frame_id qw qx qy qz tx ty tz"));
  EXPECT_EQ(file.records.size(), 1u);
  EXPECT_FALSE(file.usable());
}

TEST(PoseFile, CommaSeparatedLineHintsAtKapture) {
  const PoseFile file = ParsePoseFile("0, seq02_03, 1, 0, 0, 0, 1, 2, 3\n", "p.txt");
  ASSERT_EQ(file.problems.size(), 1u);
  EXPECT_EQ(file.problems[0].code, "column-count");
  EXPECT_THAT(file.problems[0].hint, HasSubstr("--convention kapture"));
}

TEST(PoseFile, UnparsableNumberQuotesTheValue) {
  const PoseFile file = ParsePoseFile("seq02_03/frame-000000 1 0 0,5 0 0.5 -1.25 2\n", "p.txt");
  ASSERT_EQ(file.problems.size(), 1u);
  const PoseFileProblem& p = file.problems[0];
  EXPECT_EQ(p.code, "bad-number");
  EXPECT_EQ(p.line, 1);
  EXPECT_THAT(p.message, HasSubstr("column 4 (qy) \"0,5\" is not a number"));
  EXPECT_FALSE(p.hint.empty());
  EXPECT_TRUE(file.records.empty());
}

TEST(PoseFile, NumbersWithPlusSignAndExponentParse) {
  const PoseFile file = ParsePoseFile("seq02_03/frame-000000 +1 0 0 0 5e-1 -1.25E0 +2\n", "p");
  ASSERT_EQ(file.records.size(), 1u);
  EXPECT_EQ(file.records[0].world_from_cam.translation, Eigen::Vector3d(0.5, -1.25, 2));
}

TEST(PoseFile, HugeNumberIsOutOfRange) {
  const PoseFile file = ParsePoseFile("seq02_03/frame-000000 1 0 0 0 1e999 0 0\n", "p");
  ASSERT_EQ(file.problems.size(), 1u);
  EXPECT_EQ(file.problems[0].code, "bad-number");
  EXPECT_THAT(file.problems[0].message, HasSubstr("out of the range"));
}

TEST(PoseFile, BadFrameIdsAreErrorsWithHints) {
  const PoseFile file = ParsePoseFile(
      "seq2_03/frame-000000 1 0 0 0 0 0 0\n"
      "frame-000001 1 0 0 0 0 0 0\n"
      "seq02_03/frame-42 1 0 0 0 0 0 0\n"
      "seq02_03/frame-000003.color.jpg 1 0 0 0 0 0 0\n"
      "0.5 1 0 0 0 0 0 0\n",
      "p.txt");
  ASSERT_EQ(file.problems.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(file.problems[i].code, "bad-frame-id");
    EXPECT_EQ(file.problems[i].line, i + 1);
  }
  EXPECT_THAT(file.problems[0].message, HasSubstr("\"seq2_03/frame-000000\""));
  EXPECT_THAT(file.problems[1].hint, HasSubstr("prefix the sequence id"));
  EXPECT_THAT(file.problems[2].message, HasSubstr("6 digits"));
  EXPECT_THAT(file.problems[3].hint, HasSubstr("seq02_03/frame-000003"));
  EXPECT_THAT(file.problems[4].hint, HasSubstr("first column must be the frame id"));
  EXPECT_TRUE(file.records.empty());
}

TEST(PoseFile, AllProblemsOfALineAreReported) {
  const PoseFile file = ParsePoseFile("seq2_03/frame-000000 1 x 0 0 0 y 0\n", "p.txt");
  ASSERT_EQ(file.problems.size(), 3u);
  EXPECT_EQ(file.problems[0].code, "bad-frame-id");
  EXPECT_EQ(file.problems[1].code, "bad-number");
  EXPECT_THAT(file.problems[1].message, HasSubstr("(qx) \"x\""));
  EXPECT_THAT(file.problems[2].message, HasSubstr("(ty) \"y\""));
}

TEST(PoseFile, NonFiniteFramesAreCountedAsNotPredicted) {
  const PoseFile file = ParsePoseFile(std::string(kLine0) +
                                          "seq02_03/frame-000001 nan 0 0 0 0 0 0\n"
                                          "seq02_03/frame-000002 1 0 0 0 inf 0 0\n"
                                          "seq02_03/frame-000003 1 0 0 0 0 -Infinity 0\n",
                                      "p.txt");
  ASSERT_EQ(file.records.size(), 1u);
  ASSERT_EQ(file.non_finite.size(), 3u);
  EXPECT_EQ(file.non_finite[0].frame.index, 1);
  EXPECT_EQ(file.non_finite[0].line, 2);
  EXPECT_EQ(file.non_finite[2].line, 4);
  EXPECT_EQ(file.error_count(), 0u);
  ASSERT_EQ(file.warning_count(), 1u);
  const PoseFileProblem& p = file.problems[0];
  EXPECT_EQ(p.code, "non-finite");
  EXPECT_EQ(p.line, 2);
  EXPECT_THAT(p.message, HasSubstr("3 lines hold NaN or Inf"));
  EXPECT_TRUE(file.usable());
}

TEST(PoseFile, SlightlyOffQuaternionIsNormalisedWithAWarning) {
  const PoseFile file = ParsePoseFile("seq02_03/frame-000000 0 0 0 1.01 1 2 3\n", "p.txt");
  ASSERT_EQ(file.records.size(), 1u);
  EXPECT_EQ(file.normalised, 1u);
  ASSERT_EQ(file.problems.size(), 1u);
  EXPECT_EQ(file.problems[0].code, "quaternion-normalised");
  EXPECT_FALSE(file.problems[0].is_error());
  EXPECT_THAT(file.problems[0].message, HasSubstr("1.01"));
  EXPECT_NEAR(file.records[0].world_from_cam.rotation.z(), 1.0, 1e-15);
  EXPECT_TRUE(file.usable());
}

TEST(PoseFile, QuaternionWithin1e3IsNormalisedSilently) {
  const PoseFile file = ParsePoseFile("seq02_03/frame-000000 1.0009 0 0 0 1 2 3\n", "p.txt");
  EXPECT_TRUE(file.problems.empty());
  EXPECT_EQ(file.normalised, 0u);
  EXPECT_NEAR(file.records[0].world_from_cam.rotation.w(), 1.0, 1e-15);
}

TEST(PoseFile, QuaternionNormFarFromOneIsAnError) {
  const PoseFile file = ParsePoseFile(
      "seq02_03/frame-000000 0.4 0 0 0 1 2 3\n"
      "seq02_03/frame-000001 2.1 0 0 0 1 2 3\n"
      // translation first: columns 5-8 are a unit quaternion
      "seq02_03/frame-000002 -2.371 -0.590 0.044 0.468 -0.841 -0.238 0.123\n",
      "p.txt");
  ASSERT_EQ(file.problems.size(), 3u);
  for (const PoseFileProblem& p : file.problems) EXPECT_EQ(p.code, "quaternion-norm");
  EXPECT_THAT(file.problems[0].message, HasSubstr("norm 0.4"));
  EXPECT_THAT(file.problems[0].hint, HasSubstr("x y z w"));
  EXPECT_THAT(file.problems[2].hint, HasSubstr("translation seems to come first"));
  EXPECT_TRUE(file.records.empty());
}

TEST(PoseFile, DuplicateFrameNamesBothLines) {
  const PoseFile file = ParsePoseFile(std::string(kLine0) + kLine1 + "# c\n" + kLine0, "p.txt");
  ASSERT_EQ(file.problems.size(), 1u);
  const PoseFileProblem& p = file.problems[0];
  EXPECT_EQ(p.code, "duplicate-frame");
  EXPECT_EQ(p.line, 4);
  EXPECT_EQ(p.other_line, 1);
  EXPECT_THAT(p.message, HasSubstr("seq02_03/frame-000000 appears twice: on line 1 and line 4"));
  EXPECT_EQ(file.records.size(), 2u);
  EXPECT_FALSE(file.usable());
}

TEST(PoseFile, ConfidenceColumn) {
  const PoseFile file = ParsePoseFile(
      "seq02_03/frame-000000 1 0 0 0 0 0 0 0.75\nseq02_03/frame-000001 1 0 0 0 0 0 0 0\n", "p");
  ASSERT_EQ(file.records.size(), 2u);
  EXPECT_TRUE(file.has_confidence);
  EXPECT_EQ(file.records[0].confidence, 0.75);
  EXPECT_EQ(file.records[1].confidence, 0.0);
  EXPECT_TRUE(file.problems.empty());
}

TEST(PoseFile, NegativeConfidenceIsAnError) {
  const PoseFile file = ParsePoseFile("seq02_03/frame-000000 1 0 0 0 0 0 0 -0.5\n", "p");
  ASSERT_EQ(file.problems.size(), 1u);
  EXPECT_EQ(file.problems[0].code, "bad-confidence");
  EXPECT_THAT(file.problems[0].message, HasSubstr("\"-0.5\" is negative"));
  EXPECT_TRUE(file.records.empty());
}

TEST(PoseFile, NonFiniteConfidenceCountsAsNotPredicted) {
  const PoseFile file = ParsePoseFile("seq02_03/frame-000000 1 0 0 0 0 0 0 nan\n", "p");
  EXPECT_EQ(file.non_finite.size(), 1u);
  EXPECT_EQ(file.error_count(), 0u);
}

TEST(PoseFile, MixedConfidenceIsAWarningAndDisablesIt) {
  const PoseFile file = ParsePoseFile(
      "seq02_03/frame-000000 1 0 0 0 0 0 0 0.5\nseq02_03/frame-000001 1 0 0 0 0 0 0\n", "p");
  EXPECT_FALSE(file.has_confidence);
  ASSERT_EQ(file.problems.size(), 1u);
  EXPECT_EQ(file.problems[0].code, "mixed-confidence");
  EXPECT_EQ(file.problems[0].line, 2);
  EXPECT_EQ(file.error_count(), 0u);
}

TEST(PoseFile, EmptyFileIsAnError) {
  const PoseFile file = ParsePoseFile("# only a comment\n\n", "p");
  ASSERT_EQ(file.problems.size(), 1u);
  EXPECT_EQ(file.problems[0].code, "no-poses");
  EXPECT_EQ(file.problems[0].line, 0);
  EXPECT_FALSE(file.usable());
}

TEST(PoseFile, BinaryAndUtf16AreRefused) {
  EXPECT_EQ(ParsePoseFile(std::string("seq\0x", 5), "p").problems.at(0).code, "bad-encoding");
  EXPECT_EQ(ParsePoseFile("\xFF\xFEs\0e\0", "p").problems.at(0).code, "bad-encoding");
  EXPECT_THAT(ParsePoseFile("PK\x03\x04zzz", "p").problems.at(0).message, HasSubstr("zip"));
}

TEST(PoseFile, ProblemTextIsTruncatedAndValidUtf8) {
  const std::string line = "seq02_03/frame-000000 1 0 0 0 0 0 \xC3\xA9\xFF" + std::string(200, 'x');
  const PoseFile file = ParsePoseFile(line + "\n", "p");
  ASSERT_EQ(file.problems.size(), 1u);
  const std::string& text = file.problems[0].text;
  EXPECT_EQ(text.substr(0, 34), "seq02_03/frame-000000 1 0 0 0 0 0 ");
  EXPECT_EQ(text.substr(34, 3), "\xC3\xA9?");  // é kept, the invalid byte replaced
  EXPECT_TRUE(text.ends_with("..."));
  EXPECT_EQ(text.size(), 120u + 1u /* two-byte é */ + 3u);
}

TEST(PoseFile, ProblemListIsCappedButCounted) {
  std::string text;
  for (int i = 0; i < 50; ++i) text += "garbage line\n";
  PoseFileOptions options;
  options.max_problems = 10;
  const PoseFile file = ParsePoseFile(text, "p", options);
  EXPECT_EQ(file.problems.size(), 10u);
  EXPECT_EQ(file.problems_dropped, 40u);
  EXPECT_EQ(file.errors_dropped, 40u);
  EXPECT_EQ(file.error_count(), 50u);
  EXPECT_EQ(file.problems.back().line, 10);
}

TEST(PoseFile, CappedSummaryStillCountsAsWarning) {
  std::string text;
  for (int i = 0; i < 5; ++i) text += "garbage\n";
  text += "seq02_03/frame-000009 nan 0 0 0 0 0 0\n";
  PoseFileOptions options;
  options.max_problems = 5;
  const PoseFile file = ParsePoseFile(text, "p", options);
  EXPECT_EQ(file.problems.size(), 5u);
  EXPECT_EQ(file.error_count(), 5u);
  EXPECT_EQ(file.warning_count(), 1u);
}

TEST(PoseFile, WorldToCameraIsInverted) {
  // world_from_cam: rotation 90 deg about z, camera centre (1, 2, 3). Its inverse cam_from_world
  // has q = conj, t = -R^T c = -(2, -1, 3) = (-2, 1, -3).
  const double h = std::sqrt(0.5);
  const std::string line =
      "seq02_03/frame-000000 " + std::to_string(h) + " 0 0 " + std::to_string(-h) + " -2 1 -3\n";
  PoseFileOptions options;
  options.convention = PoseConvention::kWorldToCamera;
  const PoseFile file = ParsePoseFile(line, "p", options);
  ASSERT_EQ(file.records.size(), 1u);
  EXPECT_EQ(file.convention, PoseConvention::kWorldToCamera);
  const Pose& pose = file.records[0].world_from_cam;
  EXPECT_LT((pose.translation - Eigen::Vector3d(1, 2, 3)).norm(), 1e-5);
  EXPECT_LT((pose.rotation * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-5);
}

TEST(PoseFile, KaptureMapsDeviceAndTimestampAndInverts) {
  PoseFileOptions options;
  options.convention = PoseConvention::kKapture;
  const PoseFile file = ParsePoseFile(
      "# kapture format: 1.0\n"
      "# timestamp, device_id, qw, qx, qy, qz, tx, ty, tz\n"
      "42, seq02_03, 1, 0, 0, 0, -1, -2, -3\n"
      "7,seq05_04,0,1,0,0,1,2,3\n",
      "trajectories.txt", options);
  ASSERT_TRUE(file.problems.empty()) << file.problems[0].message;
  ASSERT_EQ(file.records.size(), 2u);
  EXPECT_EQ(file.comment_lines, 2u);
  EXPECT_EQ(file.records[0].frame.ToString(), "seq02_03/frame-000042");
  EXPECT_EQ(file.records[0].world_from_cam.translation, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(file.records[1].frame.ToString(), "seq05_04/frame-000007");
  // 180 deg about x: inverse centre = -R^T t = -(1, -2, -3).
  EXPECT_LT((file.records[1].world_from_cam.translation - Eigen::Vector3d(-1, 2, 3)).norm(), 1e-12);
}

TEST(PoseFile, KaptureErrors) {
  PoseFileOptions options;
  options.convention = PoseConvention::kKapture;
  const PoseFile file = ParsePoseFile(
      "1234567890, seq02_03, 1, 0, 0, 0, 0, 0, 0\n"
      "1, cam0, 1, 0, 0, 0, 0, 0, 0\n"
      "seq02_03/frame-000000 1 0 0 0 0 0 0\n",
      "t.txt", options);
  ASSERT_EQ(file.problems.size(), 3u);
  EXPECT_EQ(file.problems[0].code, "bad-frame-id");
  EXPECT_THAT(file.problems[0].message, HasSubstr("timestamp \"1234567890\""));
  EXPECT_EQ(file.problems[1].code, "bad-frame-id");
  EXPECT_THAT(file.problems[1].message, HasSubstr("device_id \"cam0\""));
  EXPECT_EQ(file.problems[2].code, "column-count");
  EXPECT_THAT(file.problems[2].hint, HasSubstr("drop --convention kapture"));
}

TEST(PoseFile, ConventionNames) {
  for (const PoseConvention c :
       {PoseConvention::kCameraToWorld, PoseConvention::kWorldToCamera, PoseConvention::kKapture}) {
    EXPECT_EQ(ParsePoseConvention(PoseConventionName(c)), c);
  }
  EXPECT_EQ(PoseConventionName(PoseConvention::kWorldToCamera), "world-to-camera");
  EXPECT_FALSE(ParsePoseConvention("cam2world"));
  EXPECT_EQ(PoseConventionChoices(), "camera-to-world, world-to-camera or kapture");
}

class RoundTrip : public ::testing::TestWithParam<PoseConvention> {};

TEST_P(RoundTrip, WriteThenReadGivesTheSamePoses) {
  const PoseConvention convention = GetParam();
  const bool confidence = convention != PoseConvention::kKapture;
  const std::vector<PoseRecord> records = SomeRecords(20, confidence);
  TempDir dir;
  const auto path = dir / "poses.txt";
  ASSERT_TRUE(WritePoseFile(path, records, convention));
  PoseFileOptions options;
  options.convention = convention;
  const auto file = ReadPoseFile(path, options);
  ASSERT_TRUE(file) << file.message();
  EXPECT_EQ(file->name, "poses.txt");
  EXPECT_TRUE(file->problems.empty()) << file->problems[0].message;
  EXPECT_EQ(file->has_confidence, confidence);
  ASSERT_EQ(file->records.size(), records.size());
  for (std::size_t i = 0; i < records.size(); ++i) {
    EXPECT_EQ(file->records[i].frame, records[i].frame);
    EXPECT_EQ(file->records[i].confidence, records[i].confidence);
    ExpectSamePose(file->records[i].world_from_cam, records[i].world_from_cam, 1e-12);
  }
  if (convention == PoseConvention::kCameraToWorld) {  // shortest round-trip digits: exact
    for (std::size_t i = 0; i < records.size(); ++i) {
      EXPECT_EQ(file->records[i].world_from_cam.translation, records[i].world_from_cam.translation);
    }
  }
}

TEST(PoseFile, ReadingWorldToCameraAsDefaultGivesInvertedPoses) {
  const std::vector<PoseRecord> records = SomeRecords(3, false);
  const std::string text = FormatPoseFile(records, PoseConvention::kWorldToCamera);
  const PoseFile as_default = ParsePoseFile(text, "p");
  ASSERT_EQ(as_default.records.size(), 3u);
  ExpectSamePose(as_default.records[1].world_from_cam, records[1].world_from_cam.Inverse(), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(AllConventions, RoundTrip,
                         ::testing::Values(PoseConvention::kCameraToWorld,
                                           PoseConvention::kWorldToCamera,
                                           PoseConvention::kKapture),
                         [](const auto& info) {
                           std::string name(PoseConventionName(info.param));
                           std::erase(name, '-');
                           return name;
                         });

TEST(PoseFile, FormatWritesHeaderAndOneLinePerRecord) {
  std::vector<PoseRecord> records(1);
  records[0].frame = FrameId{SequenceId{1, 2}, 5};
  records[0].world_from_cam.translation = {0.5, -1.25, 2};
  EXPECT_EQ(FormatPoseFile(records),
            "# frame_id qw qx qy qz tx ty tz (camera-to-world)\n"
            "seq01_02/frame-000005 1 0 0 0 0.5 -1.25 2\n");
}

TEST(PoseFile, ReadsGzipByMagicBytes) {
  TempDir dir;
  const std::string text = std::string(kLine0) + kLine1;
  WriteGzipFixture(dir / "pred.txt", text);  // no .gz suffix: detected by content
  ASSERT_TRUE(IsGzip(testing::ReadTextFile(dir / "pred.txt")));
  const auto file = ReadPoseFile(dir / "pred.txt");
  ASSERT_TRUE(file) << file.message();
  EXPECT_EQ(file->records.size(), 2u);
  EXPECT_TRUE(file->problems.empty());
  // The upload path: ParsePoseFile on the raw bytes inflates as well.
  const PoseFile parsed = ParsePoseFile(testing::ReadTextFile(dir / "pred.txt"), "upload");
  EXPECT_EQ(parsed.records.size(), 2u);
}

TEST(PoseFile, ConcatenatedGzipMembersAreRead) {
  TempDir dir;
  WriteGzipFixture(dir / "a.gz", kLine0);
  WriteGzipFixture(dir / "b.gz", kLine1);
  WriteTextFile(dir / "ab.gz",
                testing::ReadTextFile(dir / "a.gz") + testing::ReadTextFile(dir / "b.gz"));
  const auto file = ReadPoseFile(dir / "ab.gz");
  ASSERT_TRUE(file) << file.message();
  EXPECT_EQ(file->records.size(), 2u);
}

TEST(PoseFile, TruncatedGzipIsAnError) {
  TempDir dir;
  std::string text;
  for (int i = 0; i < 200; ++i) text += kLine0;
  WriteGzipFixture(dir / "p.gz", text);
  const std::string bytes = testing::ReadTextFile(dir / "p.gz");
  WriteTextFile(dir / "cut.gz", bytes.substr(0, bytes.size() / 2));
  const auto file = ReadPoseFile(dir / "cut.gz");
  ASSERT_FALSE(file);
  EXPECT_THAT(file.message(), HasSubstr("cut.gz"));
  EXPECT_THAT(file.message(), HasSubstr("truncated"));
  const PoseFile parsed = ParsePoseFile(bytes.substr(0, bytes.size() / 2), "upload.gz");
  ASSERT_EQ(parsed.problems.size(), 1u);
  EXPECT_EQ(parsed.problems[0].code, "bad-compression");
}

TEST(PoseFile, GzipBombIsRefused) {
  TempDir dir;
  WriteGzipFixture(dir / "big.gz", std::string(1 << 20, '#'));
  PoseFileOptions options;
  options.max_decompressed_bytes = 1000;
  const auto file = ReadPoseFile(dir / "big.gz", options);
  ASSERT_FALSE(file);
  EXPECT_THAT(file.message(), HasSubstr("refused"));
}

// Replays the nested-gzip finding: gzip(gzip(text)) was inflated twice (once by ReadPoseFile or
// the upload decoder, again by ParsePoseFile), so a cap on the first layer capped nothing.
TEST(PoseFile, AGzipFileInsideAGzipFileIsRefusedNamingTheFile) {
  TempDir dir;
  const std::string text = std::string(kLine0) + kLine1;
  WriteGzipFixture(dir / "pred.txt.gz", Gzip(text));
  const auto file = ReadPoseFile(dir / "pred.txt.gz");
  ASSERT_FALSE(file);
  EXPECT_THAT(file.message(), HasSubstr((dir / "pred.txt.gz").string()));
  EXPECT_THAT(file.message(), HasSubstr("a gzip file inside a gzip file"));
  const PoseFile parsed = ParsePoseFile(Gzip(Gzip(text)), "upload.gz");
  ASSERT_EQ(parsed.problems.size(), 1u);
  EXPECT_EQ(parsed.problems[0].code, "bad-compression");
  EXPECT_THAT(parsed.problems[0].message, HasSubstr("upload.gz: a gzip file inside a gzip file"));
  EXPECT_TRUE(parsed.records.empty());
}

TEST(PoseFile, LinesAreBoundedByTheSplitBeforeParsing) {
  EXPECT_EQ(MaxPoseFileLines(0), 1000u);
  EXPECT_EQ(MaxPoseFileLines(40000), 81000u);
  // Exactly at the bound: parsed. Blank and comment lines count like pose lines.
  const std::string at_bound = std::string(kLine0) + std::string(1001, '\n');
  PoseFileOptions options;
  options.split_frames = 1;
  EXPECT_TRUE(CheckPoseFileLines(at_bound, "p.txt", 1).ok());
  EXPECT_FALSE(
      CheckPoseFileLines(at_bound + "# a last line without newline counts", "p.txt", 1).ok());
  const PoseFile parsed = ParsePoseFile(at_bound, "p.txt", options);
  EXPECT_TRUE(parsed.usable());
  EXPECT_EQ(parsed.lines, 1002u);
  // One line more: refused with the count and the limit, nothing parsed.
  const PoseFile refused = ParsePoseFile(at_bound + "\n", "p.txt", options);
  ASSERT_EQ(refused.problems.size(), 1u);
  EXPECT_EQ(refused.problems[0].code, "too-many-lines");
  EXPECT_THAT(refused.problems[0].message,
              HasSubstr("p.txt has 1003 lines, more than the 1002 allowed for 1 frames"
                        " (2 per frame + 1000, comment and blank lines included)"));
  EXPECT_TRUE(refused.records.empty());
  EXPECT_EQ(refused.lines, 0u);
  // ReadPoseFile returns it as its error, after decoding gzip (a gzip of many newlines).
  TempDir dir;
  WriteTextFile(dir / "newlines.gz", Gzip(std::string(1u << 20, '\n'), 9));
  options.split_frames = 100;
  const auto read = ReadPoseFile(dir / "newlines.gz", options);
  ASSERT_FALSE(read);
  EXPECT_THAT(read.message(), HasSubstr("newlines.gz has 1048576 lines, more than the 1200 "
                                        "allowed for 100 frames"));
  options.split_frames.reset();  // no split: no bound
  EXPECT_TRUE(ReadPoseFile(dir / "newlines.gz", options).ok());
}

TEST(PoseFile, MissingFileAndFolderAreErrors) {
  TempDir dir;
  const auto missing = ReadPoseFile(dir / "nope.txt");
  ASSERT_FALSE(missing);
  EXPECT_THAT(missing.message(), HasSubstr("nope.txt"));
  EXPECT_THAT(ReadPoseFile(dir.path()).message(), HasSubstr("is a folder"));
}

}  // namespace
}  // namespace rio10
