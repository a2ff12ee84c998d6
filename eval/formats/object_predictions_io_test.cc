#include "eval/formats/object_predictions_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;
using Severity = ObjectPredictionProblem::Severity;

const char* kIdentity16 = "1 0 0 0 0 1 0 0 0 0 1 0 0.5 0.25 -1 1";

TEST(ParseObjectPredictions, TextFormQuaternionAndMatrixLines) {
  const std::string text = std::string("\xEF\xBB\xBF# comment\r\n\n") +
                           "re1 4 1 0 0 0 0.1 0.2 0.3\r\n"
                           "re1\t5\t" +
                           kIdentity16 +
                           "\n"
                           "re2 4 0.7071067811865476 0 0 0.7071067811865476 0 0 0";  // no newline
  const ObjectPredictionFile file = ParseObjectPredictions(text, "pred.txt");
  EXPECT_FALSE(file.json);
  EXPECT_TRUE(file.usable());
  EXPECT_TRUE(file.problems.empty());
  ASSERT_EQ(file.records.size(), 3u);
  EXPECT_EQ(file.lines, 5u);
  EXPECT_EQ(file.comment_lines, 2u);
  EXPECT_EQ(file.records[0].rescan, "re1");
  EXPECT_EQ(file.records[0].instance, 4);
  EXPECT_EQ(file.records[0].line, 3);
  EXPECT_TRUE(file.records[0].rescan_from_reference.col(3).head(3).isApprox(
      Eigen::Vector3d(0.1, 0.2, 0.3)));
  EXPECT_EQ(file.records[1].rescan_from_reference.col(3).head(3), Eigen::Vector3d(0.5, 0.25, -1));
  // 90 degrees about z: x goes to y.
  EXPECT_TRUE((file.records[2].rescan_from_reference.topLeftCorner(3, 3) * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d::UnitY()));
}

const ObjectPredictionProblem& OnlyProblem(const ObjectPredictionFile& file) {
  EXPECT_EQ(file.problems.size(), 1u);
  return file.problems.front();
}

TEST(ParseObjectPredictions, LineRulesCollectEveryProblem) {
  const std::string text =
      "re1 4 1 0 0 0 0.1 0.2\n"                    // 1: 8 columns
      "re1 x4 1 0 0 0 0 0 0\n"                     // 2: bad instance id
      "re1 4 1 0 zero 0 0 0 0\n"                   // 3: bad number
      "re1 6 1 0 0 0 0 0 0\n"                      // 4: ok
      "re1 6 1 0 0 0 1 1 1\n"                      // 5: duplicate of 4
      "re1 7 nan 0 0 0 0 0 0\n"                    // 6: not predicted
      "re1 8 1.01 0 0 0 0 0 0\n"                   // 7: normalised with a warning
      "re1 9 0 0 0 0.1 0 0 0\n"                    // 8: norm far from 1
      "re1 10 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n";  // 9: row-major-looking matrix? (valid)
  const ObjectPredictionFile file = ParseObjectPredictions(text, "pred.txt");
  EXPECT_FALSE(file.usable());
  ASSERT_EQ(file.problems.size(), 6u);
  EXPECT_EQ(file.problems[0].line, 1);
  EXPECT_THAT(file.problems[0].message, HasSubstr("8 columns, expected 9 or 18"));
  EXPECT_EQ(file.problems[0].text, "re1 4 1 0 0 0 0.1 0.2");
  EXPECT_FALSE(file.problems[0].hint.empty());
  EXPECT_THAT(file.problems[1].message, HasSubstr("instance id \"x4\""));
  EXPECT_THAT(file.problems[2].message, HasSubstr("column 5: \"zero\" is not a number"));
  EXPECT_EQ(file.problems[3].line, 5);
  EXPECT_THAT(file.problems[3].message, HasSubstr("appears twice: line 4 and line 5"));
  EXPECT_EQ(file.problems[4].severity, Severity::kWarning);
  EXPECT_EQ(file.problems[4].line, 7);
  EXPECT_THAT(file.problems[4].message, HasSubstr("norm 1.01 is not 1: normalised"));
  EXPECT_EQ(file.problems[5].line, 8);
  EXPECT_THAT(file.problems[5].message, HasSubstr("norm 0.1 is far from 1"));
  EXPECT_EQ(file.error_count(), 5u);
  EXPECT_EQ(file.warning_count(), 1u);
  EXPECT_EQ(file.normalised, 1u);
  ASSERT_EQ(file.non_finite.size(), 1u);
  EXPECT_EQ(file.non_finite[0].instance, 7);
  ASSERT_EQ(file.records.size(), 3u);  // lines 4, 7, 9
}

TEST(ParseObjectPredictions, MatrixRules) {
  // Row-major: translation in the last column, last row 0 0 0 1 -> column-major last row wrong.
  const auto row_major =
      ParseObjectPredictions("re1 4 1 0 0 0.5 0 1 0 0.25 0 0 1 -1 0 0 0 1\n", "p.txt");
  EXPECT_THAT(OnlyProblem(row_major).message,
              HasSubstr("not 0 0 0 1 (the matrix looks row-major)"));
  EXPECT_THAT(OnlyProblem(row_major).hint, HasSubstr("indices 12-14"));
  const auto scaled = ParseObjectPredictions("re1 4 2 0 0 0 0 2 0 0 0 0 2 0 0 0 0 1\n", "p.txt");
  EXPECT_THAT(OnlyProblem(scaled).message, HasSubstr("the rotation part is not a rotation"));
  const auto inf = ParseObjectPredictions("re1 4 1 0 0 0 0 1 0 0 0 0 1 0 inf 0 0 1\n", "p.txt");
  EXPECT_TRUE(inf.problems.empty());
  EXPECT_EQ(inf.non_finite.size(), 1u);
}

TEST(ParseObjectPredictions, LongLinesAreTruncatedInProblems) {
  const std::string text = "re1 4 " + std::string(300, '1') + "\n";
  const auto file = ParseObjectPredictions(text, "p.txt");
  EXPECT_EQ(OnlyProblem(file).text.size(), 123u);  // 120 + "..."
}

// The cut counts characters and never splits one (it cut bytes, leaving half an "é").
TEST(ParseObjectPredictions, TruncationKeepsMultiByteCharactersWhole) {
  const std::string start = "re1 4 " + std::string(113, 'x');  // 119 characters
  const auto file = ParseObjectPredictions(start + "\xC3\xA9tail 1 2\n", "p.txt");
  EXPECT_EQ(OnlyProblem(file).text, start + "\xC3\xA9...");
  const auto invalid = ParseObjectPredictions("re1 4 \xFF 1 2\n", "p.txt");
  EXPECT_EQ(OnlyProblem(invalid).text, "re1 4 ? 1 2");
}

TEST(ParseObjectPredictions, JsonForm) {
  const std::string text = R"({"scans": [{"rescan": "re1", "instances": [
      {"instance": 4, "transform": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0.5,0.25,-1,1]},
      {"instance": 5, "quaternion": [1, 0, 0, 0], "translation": [1, 2, 3]},
      {"instance": 6, "transform": null},
      {"instance": 4, "quaternion": [1, 0, 0, 0], "translation": [1, 2, 3]},
      {"instance": "7", "transform": null},
      {"instance": 8, "quaternion": [1, 0, 0], "translation": [1, 2, 3]}]}]})";
  const ObjectPredictionFile file = ParseObjectPredictions(text, "pred.json");
  EXPECT_TRUE(file.json);
  ASSERT_EQ(file.records.size(), 2u);
  EXPECT_EQ(file.records[0].rescan_from_reference(1, 3), 0.25);
  EXPECT_EQ(file.records[1].rescan_from_reference(2, 3), 3.0);
  EXPECT_EQ(file.records[1].where, "/scans/0/instances/1");
  ASSERT_EQ(file.non_finite.size(), 1u);
  ASSERT_EQ(file.problems.size(), 3u);
  EXPECT_THAT(file.problems[0].message,
              HasSubstr("appears twice: /scans/0/instances/0 and /scans/0/instances/3"));
  EXPECT_EQ(file.problems[1].where, "/scans/0/instances/4/instance");
  EXPECT_EQ(file.problems[2].where, "/scans/0/instances/5/quaternion");
  EXPECT_THAT(ParseObjectPredictions("{\"scans\": [", "p.json").problems[0].message,
              HasSubstr("not valid JSON"));
}

TEST(ObjectPredictions, WriteAndReadBack) {
  testing::TempDir dir;
  ObjectPrediction p;
  p.rescan = "re1";
  p.instance = 12;
  p.rescan_from_reference.topLeftCorner(3, 3) =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized()).matrix();
  p.rescan_from_reference.col(3).head(3) = Eigen::Vector3d(0.1, -0.2, 0.3);
  ASSERT_TRUE(WriteObjectPredictions(dir / "p.txt", {p}).ok());
  const auto back = ReadObjectPredictions(dir / "p.txt");
  ASSERT_TRUE(back.ok());
  ASSERT_EQ(back->records.size(), 1u);
  EXPECT_TRUE(back->records[0].rescan_from_reference.isApprox(p.rescan_from_reference, 1e-12));
  EXPECT_FALSE(ReadObjectPredictions(dir / "missing.txt").ok());
}

}  // namespace
}  // namespace rio10
