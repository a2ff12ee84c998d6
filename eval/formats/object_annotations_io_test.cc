#include "eval/formats/object_annotations_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numbers>

#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

// A 90 degree turn about z and a shift of (1, 2, 3), written column-major by hand:
// columns (0, 1, 0, 0), (-1, 0, 0, 0), (0, 0, 1, 0), (1, 2, 3, 1).
const char* kTurn = "[0, 1, 0, 0,  -1, 0, 0, 0,  0, 0, 1, 0,  1, 2, 3, 1]";

std::string Scene(const std::string& rigid_transform, const std::string& symmetry = "2") {
  return R"([{"reference": "ref", "type": "validation",
    "ambiguity": [[{"instance_source": 4, "instance_target": 5, "transform": )" +
         std::string(kTurn) + R"(}]],
    "scans": [{"reference": "re1", "transform": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1],
               "rigid": [{"instance_reference": 4, "instance_rescan": 4, "symmetry": )" +
         symmetry + R"(, "transform": )" + rigid_transform + R"(}],
               "removed": [9], "nonrigid": ["8"]}]}])";
}

TEST(ParseObjectAnnotations, ColumnMajorMatrixHasTranslationAt12To14) {
  const auto annotations = ParseObjectAnnotations(json::parse(Scene(kTurn)), "3RScan.json");
  ASSERT_TRUE(annotations.ok()) << annotations.message();
  ASSERT_EQ(annotations->scenes.size(), 1u);
  const SceneAnnotation& scene = annotations->scenes[0];
  EXPECT_EQ(scene.reference, "ref");
  EXPECT_EQ(scene.type, "validation");
  ASSERT_EQ(scene.rescans.size(), 1u);
  const RescanAnnotation& rescan = scene.rescans[0];
  EXPECT_EQ(rescan.id, "re1");
  EXPECT_EQ(rescan.removed, std::vector<int>{9});
  EXPECT_EQ(rescan.nonrigid, std::vector<int>{8});
  ASSERT_EQ(rescan.rigid.size(), 1u);
  EXPECT_EQ(rescan.rigid[0].symmetry, ObjectSymmetry::kFourFold);
  const Eigen::Matrix4d& m = rescan.rigid[0].rescan_from_reference;
  EXPECT_TRUE(m.col(3).head(3).isApprox(Eigen::Vector3d(1, 2, 3)));
  // The point (1, 0, 0) turns to (0, 1, 0) and shifts to (1, 3, 3).
  EXPECT_TRUE((m * Eigen::Vector4d(1, 0, 0, 1)).isApprox(Eigen::Vector4d(1, 3, 3, 1)));
  EXPECT_EQ(annotations->ReferenceOfRescan().at("re1"), "ref");
  EXPECT_EQ(ColumnMajorValues(m)[12], 1.0);
  EXPECT_EQ(ColumnMajorValues(m)[1], 1.0);
}

TEST(ParseObjectAnnotations, RowMajorMatrixIsAnErrorWithAHint) {
  const char* row_major = "[0, -1, 0, 1,  1, 0, 0, 2,  0, 0, 1, 3,  0, 0, 0, 1]";
  const auto annotations = ParseObjectAnnotations(json::parse(Scene(row_major)), "3RScan.json");
  ASSERT_FALSE(annotations.ok());
  EXPECT_THAT(annotations.message(), HasSubstr("3RScan.json: /0/scans/0/rigid/0/transform"));
  EXPECT_THAT(annotations.message(), HasSubstr("look row-major"));
}

TEST(ParseObjectAnnotations, BadValuesNameTheirPath) {
  EXPECT_THAT(ParseObjectAnnotations(json::parse(Scene(kTurn, "7")), "3RScan.json").message(),
              HasSubstr("/0/scans/0/rigid/0/symmetry: expected 0 (none), 1 (two-fold), 2 "
                        "(four-fold) or 3 (rotational), got 7"));
  EXPECT_THAT(ParseObjectAnnotations(json::parse(Scene("[1, 2, 3]")), "3RScan.json").message(),
              HasSubstr("/0/scans/0/rigid/0/transform: expected 16 numbers"));
  EXPECT_THAT(ParseObjectAnnotations(json::parse(R"({"reference": "x"})"), "3RScan.json").message(),
              HasSubstr("expected an array of scenes"));
  EXPECT_THAT(
      ParseObjectAnnotations(json::parse(R"([{"reference": "a", "scans": [{"reference": "a"}]}])"),
                             "3RScan.json")
          .message(),
      HasSubstr("/0/scans/0/reference: scan \"a\" appears twice (first at /0/reference)"));
  EXPECT_THAT(ParseObjectAnnotations(json::parse(R"([{"reference": "a", "scans": [{"reference": "b",
      "rigid": [{"instance_reference": "x1", "transform": [1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1]}]}]}])"),
                                     "3RScan.json")
                  .message(),
              HasSubstr("/0/scans/0/rigid/0/instance_reference: expected an instance id"));
}

TEST(LookAlikesOf, FollowsLinksBothWaysAndComposesThem) {
  SceneAnnotation scene;
  Eigen::Matrix4d shift_x = Eigen::Matrix4d::Identity();
  shift_x(0, 3) = 1.0;
  Eigen::Matrix4d shift_y = Eigen::Matrix4d::Identity();
  shift_y(1, 3) = 2.0;
  scene.ambiguity = {{{1, 2, shift_x}}, {{3, 2, shift_y}}};  // 1 -> 2 (+x), 3 -> 2 (+y)
  const auto from_1 = LookAlikesOf(scene, 1);
  ASSERT_EQ(from_1.size(), 2u);
  EXPECT_TRUE(from_1.at(2).col(3).head(3).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(from_1.at(3).col(3).head(3).isApprox(Eigen::Vector3d(1, -2, 0)));  // 1 -> 2 -> 3
  EXPECT_TRUE(LookAlikesOf(scene, 7).empty());
}

TEST(ReadObjectAnnotations, RoundTripsThroughAFile) {
  testing::TempDir dir;
  const auto annotations = ParseObjectAnnotations(json::parse(Scene(kTurn)), "x");
  ASSERT_TRUE(annotations.ok());
  ASSERT_TRUE(WriteObjectAnnotations(dir / "3RScan.json", *annotations).ok());
  const auto back = ReadObjectAnnotations(dir / "3RScan.json");
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_TRUE(back->scenes[0].rescans[0].rigid[0].rescan_from_reference.isApprox(
      annotations->scenes[0].rescans[0].rigid[0].rescan_from_reference));
  EXPECT_EQ(back->scenes[0].ambiguity[0][0].instance_target, 5);
}

}  // namespace
}  // namespace rio10
