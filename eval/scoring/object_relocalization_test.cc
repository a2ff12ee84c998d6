#include "eval/scoring/object_relocalization.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace rio10 {
namespace {

using ::testing::HasSubstr;

Eigen::Matrix4d Shift(double x, double y, double z) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topRightCorner<3, 1>() = Eigen::Vector3d(x, y, z);
  return m;
}

Eigen::Matrix4d TurnZAbout(double angle_deg, const Eigen::Vector3d& centre) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(angle_deg * std::numbers::pi / 180, Eigen::Vector3d::UnitZ()).matrix();
  m.topLeftCorner<3, 3>() = r;
  m.topRightCorner<3, 1>() = centre - r * centre;
  return m;
}

// Two look-alike chairs 1 (at x = 0) and 2 (at x = 2) that both moved, a four-fold box 3 and a
// plain lamp 4. Chair 1 moved +1 m in y, chair 2 +1 m in x.
struct World {
  ObjectAnnotations annotations;
  ObjectCenters centers;
  ObjectLabels labels;
  World() {
    SceneAnnotation scene;
    scene.reference = "ref";
    scene.type = "test";
    scene.ambiguity = {{{1, 2, Shift(2, 0, 0)}}};
    RescanAnnotation rescan;
    rescan.id = "re1";
    rescan.rigid = {{1, 1, ObjectSymmetry::kNone, Shift(0, 1, 0)},
                    {2, 2, ObjectSymmetry::kNone, Shift(1, 0, 0)},
                    {3, 3, ObjectSymmetry::kFourFold, Shift(0, 0, 0.5)},
                    {4, 4, ObjectSymmetry::kNone, Shift(-1, 0, 0)}};
    scene.rescans = {rescan};
    annotations.scenes = {scene};
    centers = {{{"ref", 1}, {0, 0, 0.5}},
               {{"ref", 2}, {2, 0, 0.5}},
               {{"ref", 3}, {5, 5, 0.2}},
               {{"ref", 4}, {-3, 1, 1.0}}};
    labels = {{{"ref", 1}, "chair"},
              {{"ref", 2}, "Chair"},
              {{"ref", 3}, "box"},
              {{"ref", 4}, "mystery thing"}};
  }
};

ObjectPrediction Predict(const std::string& rescan, int instance, const Eigen::Matrix4d& m) {
  ObjectPrediction p;
  p.rescan = rescan;
  p.instance = instance;
  p.rescan_from_reference = m;
  p.where = "line " + std::to_string(instance);
  return p;
}

TEST(EvaluateObjects, SwappingTwoLookAlikesIsCorrect) {
  const World world;
  ObjectPredictionFile predictions;
  // Chair 1 predicted where chair 2 went (x = 3): 2's truth composed with "1 onto 2" = +3 in x.
  // Chair 2 predicted where chair 1 went (x = 0, y = 1): 1's truth composed with "2 onto 1".
  predictions.records = {Predict("re1", 1, Shift(3, 0, 0)), Predict("re1", 2, Shift(-2, 1, 0))};
  const auto evaluation = EvaluateObjects(world.annotations, predictions, world.centers,
                                          world.labels, DefaultObjectCategories());
  ASSERT_TRUE(evaluation.ok()) << evaluation.message();
  ASSERT_EQ(evaluation->instances.size(), 4u);
  EXPECT_TRUE(evaluation->instances[0].predicted);
  EXPECT_NEAR(evaluation->instances[0].translation_m, 0.0, 1e-12);
  EXPECT_EQ(evaluation->instances[0].matched_instance, 2);
  EXPECT_NEAR(evaluation->instances[1].translation_m, 0.0, 1e-12);
  EXPECT_EQ(evaluation->instances[1].matched_instance, 1);
  EXPECT_EQ(evaluation->look_alike_matches, 2u);
  // 2 of 4 instances recalled at both thresholds; the box and the lamp were not predicted.
  EXPECT_EQ(evaluation->overall.instances, 4u);
  EXPECT_EQ(evaluation->overall.predicted, 2u);
  EXPECT_DOUBLE_EQ(evaluation->overall.recall[0], 0.5);
  EXPECT_DOUBLE_EQ(evaluation->overall.recall[1], 0.5);
}

TEST(EvaluateObjects, RecallMeansCategoriesAndCounts) {
  const World world;
  ObjectPredictionFile predictions;
  predictions.name = "pred.txt";
  Eigen::Matrix4d chair1 = Shift(0, 1, 0);
  chair1(0, 3) += 0.15;  // 0.15 m off: only within (0.2 m, 20 deg)
  // The box turned a quarter about its own vertical axis: correct for a four-fold box.
  const Eigen::Matrix4d box = Shift(0, 0, 0.5) * TurnZAbout(90, {5, 5, 0.2});
  predictions.records = {Predict("re1", 1, chair1), Predict("re1", 2, Shift(1.05, 0, 0)),
                         Predict("re1", 3, box), Predict("re9", 1, Shift(0, 0, 0)),
                         Predict("re1", 77, Shift(0, 0, 0))};
  predictions.non_finite = {Predict("re1", 4, Shift(0, 0, 0))};
  const auto evaluation = EvaluateObjects(world.annotations, predictions, world.centers,
                                          world.labels, DefaultObjectCategories());
  ASSERT_TRUE(evaluation.ok()) << evaluation.message();
  EXPECT_EQ(evaluation->overall.predicted, 3u);
  EXPECT_EQ(evaluation->not_predicted_non_finite, 1u);
  EXPECT_EQ(evaluation->unknown_predictions, 2u);
  EXPECT_THAT(evaluation->unknown_examples[0], HasSubstr("re9 1"));
  EXPECT_NEAR(evaluation->instances[2].rotation_deg, 0.0, 1e-6);
  // (0.1 m, 10 deg): chair 2 (0.05 m) and the box; (0.2 m, 20 deg): also chair 1 (0.15 m).
  EXPECT_EQ(evaluation->overall.recalled, (std::vector<std::size_t>{2, 3}));
  EXPECT_DOUBLE_EQ(evaluation->overall.recall[0], 0.5);
  EXPECT_DOUBLE_EQ(evaluation->overall.recall[1], 0.75);
  EXPECT_NEAR(evaluation->overall.mean_translation_m[0], 0.025, 1e-9);
  EXPECT_NEAR(evaluation->overall.mean_translation_m[1], 0.2 / 3, 1e-9);
  // Categories: seating (2 chairs, labels compared case-insensitively), items (box), other.
  ASSERT_EQ(evaluation->categories.size(), 3u);
  EXPECT_EQ(evaluation->categories[0].name, "seating");
  EXPECT_EQ(evaluation->categories[0].instances, 2u);
  EXPECT_DOUBLE_EQ(evaluation->categories[0].recall[0], 0.5);
  EXPECT_EQ(evaluation->categories[1].name, "items");
  EXPECT_EQ(evaluation->categories[2].name, "other");
  EXPECT_TRUE(std::isnan(evaluation->categories[2].mean_rotation_deg[0]));
}

TEST(EvaluateObjects, StaticLookAlikeIsAValidTruthButRemovedIsNot) {
  World world;
  RescanAnnotation& rescan = world.annotations.scenes[0].rescans[0];
  rescan.rigid.erase(rescan.rigid.begin() + 1);  // chair 2 stayed where it was
  ObjectPredictionFile predictions;
  predictions.records = {Predict("re1", 1, Shift(2, 0, 0))};  // chair 1 put onto chair 2
  auto evaluation = EvaluateObjects(world.annotations, predictions, world.centers, world.labels,
                                    DefaultObjectCategories());
  ASSERT_TRUE(evaluation.ok());
  EXPECT_NEAR(evaluation->instances[0].translation_m, 0.0, 1e-12);
  rescan.removed = {2};
  evaluation = EvaluateObjects(world.annotations, predictions, world.centers, world.labels,
                               DefaultObjectCategories());
  ASSERT_TRUE(evaluation.ok());
  EXPECT_NEAR(evaluation->instances[0].translation_m, std::sqrt(5.0), 1e-12);  // vs (0, 1, 0)
}

TEST(EvaluateObjects, FailsWithoutCentresOrMatchingPredictions) {
  World world;
  ObjectPredictionFile predictions;
  predictions.name = "pred.txt";
  predictions.records = {Predict("re9", 1, Shift(0, 0, 0))};
  const auto none = EvaluateObjects(world.annotations, predictions, world.centers, world.labels,
                                    DefaultObjectCategories());
  ASSERT_FALSE(none.ok());
  EXPECT_THAT(none.message(), HasSubstr("pred.txt: no prediction matches"));
  world.centers.erase({"ref", 3});
  const auto no_centre = EvaluateObjects(world.annotations, predictions, world.centers,
                                         world.labels, DefaultObjectCategories());
  EXPECT_THAT(no_centre.message(),
              HasSubstr("1 annotated instance(s) have no centre (e.g. ref instance 3)"));
  ObjectEvaluationOptions options;
  options.scene_type = "validation";
  const auto no_scene = EvaluateObjects(world.annotations, predictions, world.centers, world.labels,
                                        DefaultObjectCategories(), options);
  EXPECT_THAT(no_scene.message(), HasSubstr("no rigid change to evaluate in scenes of type"));
}

}  // namespace
}  // namespace rio10
