#include "eval/scoring/object_outputs.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

TEST(ObjectOutputs, LabelsFromObjectsJsonKeepWholeNumberIdsOnly) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "objects.json",
                         R"({"scans": [{"scan": "ref", "objects": [
                              {"id": "3", "label": "chair"}, {"id": 7, "label": "table"},
                              {"id": "4a", "label": "lamp"}, {"id": "99999999999", "label": "x"},
                              {"id": "door", "label": "door"}]},
                            {"scan": "other", "objects": [{"id": "1", "label": "bed"}]}]})");
  ObjectAnnotations annotations;
  annotations.scenes.push_back(SceneAnnotation{"ref", "", {}, {}});
  const Expected<ObjectLabels> labels = LabelsFromObjectsJson(dir / "objects.json", annotations);
  ASSERT_TRUE(labels.ok()) << labels.message();
  const ObjectLabels expected = {{{"ref", 3}, "chair"}, {{"ref", 7}, "table"}};
  EXPECT_EQ(*labels, expected);
}

TEST(ObjectOutputs, MissingInputsNameTheFile) {
  testing::TempDir dir;
  ObjectScoringRequest request;
  request.annotations = dir / "3RScan.json";
  request.predictions = dir / "predictions.txt";
  const Expected<ObjectInputs> inputs = ReadObjectInputs(request);
  ASSERT_FALSE(inputs.ok());
  EXPECT_THAT(inputs.message(), ::testing::HasSubstr("3RScan.json"));
}

TEST(ObjectOutputs, OptionsJsonNamesTheGivenPathsAndNullsTheOthers) {
  ObjectScoringRequest request;
  request.annotations = "a/3RScan.json";
  request.predictions = "p.json";
  request.options.scene_type = "test";
  ObjectPredictionFile predictions;
  predictions.json = true;
  const nlohmann::json options = ObjectOptionsJson(request, predictions);
  EXPECT_EQ(options["annotations"], "a/3RScan.json");
  EXPECT_EQ(options["prediction_form"], "json");
  EXPECT_TRUE(options["objects"].is_null());
  EXPECT_EQ(options["categories"], "built-in");
  EXPECT_EQ(options["type"], "test");
}

}  // namespace
}  // namespace rio10
