// `rio10 objects` on small real files written into a TempDir.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "eval/cli/verbs.h"
#include "render/mesh_io.h"
#include "tests/testing/json_schema_check.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;

int RunVerb(std::vector<std::string> args) {
  args.insert(args.begin(), "objects");
  args.push_back("--quiet");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  return RunObjects(static_cast<int>(argv.size()), argv.data());
}

// Problems of DIR/summary.json against schemas/objects_summary.schema.json ("" when valid).
std::string SchemaProblems(const nlohmann::json& summary) {
  testing::JsonSchemaChecker checker;
  return testing::JsonSchemaChecker::Join(
      checker.Check(summary, testing::SourceDir() / "schemas/objects_summary.schema.json"));
}

// One scene: chair 1 moved +1 m in y, two-fold table 2 turned 180 degrees about its own axis
// through (2, 0, 0.4) (so the transform is a half turn about z plus a shift of (4, 0, 0)).
void WriteAnnotations(const testing::TempDir& dir) {
  testing::WriteTextFile(dir / "3RScan.json", R"([{"reference": "ref", "type": "test",
    "ambiguity": [], "scans": [{"reference": "re1", "rigid": [
      {"instance_reference": 1, "instance_rescan": 1, "symmetry": 0,
       "transform": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,1,0,1]},
      {"instance_reference": 2, "instance_rescan": 2, "symmetry": 1,
       "transform": [-1,0,0,0, 0,-1,0,0, 0,0,1,0, 4,0,0,1]}], "removed": [], "nonrigid": []}]}])");
  testing::WriteTextFile(dir / "centers.txt",
                         "# scan instance cx cy cz\nref 1 0 0 0.5\nref 2 2 0 0.4\n");
  testing::WriteTextFile(dir / "objects.json", R"({"scans": [{"scan": "ref", "objects": [
    {"id": "1", "label": "chair"}, {"id": "2", "label": "table"}]}]})");
}

TEST(ObjectsVerb, ScoresATextPredictionFile) {
  testing::TempDir dir;
  WriteAnnotations(dir);
  // Chair: 5 cm off in x (recalled at both). Table: left unturned = correct for two-fold.
  testing::WriteTextFile(dir / "pred.txt",
                         "re1 1 1 0 0 0 0.05 1 0\n"
                         "re1 2 1 0 0 0 0 0 0\n"
                         "re7 3 1 0 0 0 0 0 0\n");
  ASSERT_EQ(
      RunVerb({"--annotations", (dir / "3RScan.json").string(), "--predictions",
               (dir / "pred.txt").string(), "--centers", (dir / "centers.txt").string(),
               "--objects", (dir / "objects.json").string(), "--out", (dir / "out").string()}),
      0);
  for (const char* name : {"summary.json", "summary.txt", "report.html", "instances.txt"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / name)) << name;
  }
  const auto summary = nlohmann::json::parse(testing::ReadTextFile(dir / "out/summary.json"));
  EXPECT_EQ(summary["counts"]["instances"], 2);
  EXPECT_EQ(summary["counts"]["predicted"], 2);
  EXPECT_EQ(summary["counts"]["unknown_predictions"], 1);
  EXPECT_EQ(summary["overall"]["recall"][0], 1.0);
  EXPECT_NEAR(summary["overall"]["mean_translation_m"][0].get<double>(), 0.025, 1e-9);
  EXPECT_NEAR(summary["overall"]["mean_rotation_deg"][0].get<double>(), 0.0, 1e-6);
  ASSERT_EQ(summary["categories"].size(), 2u);
  EXPECT_EQ(summary["categories"][0]["name"], "seating");
  EXPECT_EQ(summary["categories"][1]["name"], "tables");
  EXPECT_THAT(testing::ReadTextFile(dir / "out/instances.txt"), HasSubstr("re1 2 table tables two-fold 1 "));
  EXPECT_THAT(testing::ReadTextFile(dir / "out/summary.txt"), HasSubstr("seating"));
  EXPECT_THAT(testing::ReadTextFile(dir / "out/report.html"), HasSubstr("Object instance re-localization"));
  EXPECT_EQ(SchemaProblems(summary), "");
}

TEST(ObjectsVerb, JsonPredictionsAndCentresFromLabelsPly) {
  testing::TempDir dir;
  WriteAnnotations(dir);
  // labels.ply of the reference: chair vertices spanning a box around (0, 0, 0.5), table
  // around (2, 0, 0.4).
  Mesh mesh;
  mesh.vertices = {{-0.2f, -0.2f, 0.0f}, {0.2f, 0.2f, 1.0f}, {0, 0, 0.5f},
                   {1.5f, -0.5f, 0.0f},  {2.5f, 0.5f, 0.8f}, {2, 0, 0.4f}};
  mesh.triangles = {{0, 1, 2}, {3, 4, 5}};
  mesh.vertex_instance_ids = {1, 1, 1, 2, 2, 2};
  mesh.vertex_class_ids = {5, 5, 5, 7, 7, 7};
  ASSERT_TRUE(WritePly(mesh, dir / "data/models/ref/labels.ply", /*binary=*/false).ok());
  testing::WriteTextFile(dir / "data/semantics/ref/instances.txt", "1 chair\n2 coffee table\n");
  // The chair 0.15 m off (recalled only at 0.2 m); the table not predicted (null).
  testing::WriteTextFile(dir / "pred.json", R"({"scans": [{"rescan": "re1", "instances": [
      {"instance": 1, "quaternion": [1, 0, 0, 0], "translation": [0.15, 1, 0]},
      {"instance": 2, "transform": null}]}]})");
  ASSERT_EQ(RunVerb({"--annotations", (dir / "3RScan.json").string(), "--predictions",
                     (dir / "pred.json").string(), "--data", (dir / "data").string(), "--out",
                     (dir / "out").string()}),
            0);
  const auto summary = nlohmann::json::parse(testing::ReadTextFile(dir / "out/summary.json"));
  EXPECT_EQ(summary["counts"]["predicted"], 1);
  EXPECT_EQ(summary["counts"]["not_predicted_non_finite"], 1);
  EXPECT_EQ(summary["overall"]["recall"][0], 0.0);
  EXPECT_EQ(summary["overall"]["recall"][1], 0.5);
  EXPECT_TRUE(summary["overall"]["mean_rotation_deg"][0].is_null());
  EXPECT_EQ(summary["categories"][1]["name"], "tables");  // "coffee table" from instances.txt
  EXPECT_EQ(summary["options"]["prediction_form"], "json");
  EXPECT_EQ(SchemaProblems(summary), "");  // with null mean errors
}

TEST(ObjectsVerb, ExitCodes) {
  testing::TempDir dir;
  WriteAnnotations(dir);
  const std::string annotations = (dir / "3RScan.json").string();
  const std::string centers = (dir / "centers.txt").string();
  const std::string out = (dir / "out").string();
  testing::WriteTextFile(dir / "good.txt", "re1 1 1 0 0 0 0 1 0\n");
  testing::WriteTextFile(dir / "bad.txt", "re1 1 1 0 0 0 0 1\nre1 1 1 0 0 0 0 1 0\n");
  testing::WriteTextFile(dir / "unknown.txt", "re9 1 1 0 0 0 0 1 0\n");
  const std::string good = (dir / "good.txt").string();
  EXPECT_EQ(RunVerb({"--annotations", annotations, "--out", out}), 2);  // --predictions missing
  EXPECT_EQ(RunVerb({"--annotations", annotations, "--predictions", good, "--out", out}),
            2);  // no centres
  EXPECT_EQ(RunVerb({"--annotations", annotations, "--predictions", (dir / "none.txt").string(),
                     "--centers", centers, "--out", out}),
            2);
  EXPECT_EQ(RunVerb({"--annotations", annotations, "--predictions", (dir / "bad.txt").string(),
                     "--centers", centers, "--out", out}),
            1);
  EXPECT_EQ(RunVerb({"--annotations", annotations, "--predictions", (dir / "unknown.txt").string(),
                     "--centers", centers, "--out", out}),
            1);
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  EXPECT_EQ(RunVerb({"--annotations", annotations, "--predictions", good, "--centers", centers,
                     "--out", out}),
            0);
}

}  // namespace
}  // namespace rio10
