#include "eval/formats/scene_graph_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

const char* kObjects = R"({"scans": [
  {"scan": "ref-1", "objects": [{"id": "1", "global_id": "6", "label": "floor"},
                                {"id": "2", "label": "chair", "attributes": {}}]},
  {"scan": "ref-2", "objects": [{"id": "7", "label": "bed"}]}]})";
const char* kRelationships = R"({"scans": [
  {"scan": "ref-1", "relationships": [[2, 1, 15, "standing on"], ["2", "1", 4, "front"]]}]})";

TEST(ParseSceneGraphs, ReadsNodesAndRelationshipsWithStringOrIntegerIds) {
  const auto graphs = ParseSceneGraphs(json::parse(kObjects), "objects.json",
                                       json::parse(kRelationships), "relationships.json");
  ASSERT_TRUE(graphs.ok()) << graphs.message();
  ASSERT_EQ(graphs->scans.size(), 2u);
  const SceneGraph* ref1 = graphs->Find("ref-1");
  ASSERT_NE(ref1, nullptr);
  ASSERT_EQ(ref1->nodes.size(), 2u);
  EXPECT_EQ(ref1->nodes[1].label, "chair");
  ASSERT_EQ(ref1->relationships.size(), 2u);
  EXPECT_EQ(ref1->relationships[0].subject_id, "2");
  EXPECT_EQ(ref1->relationships[0].object_id, "1");
  EXPECT_EQ(ref1->relationships[0].predicate, "standing on");
  EXPECT_TRUE(graphs->Find("ref-2")->relationships.empty());
  EXPECT_EQ(graphs->Find("nope"), nullptr);
}

Error ParseError(const std::string& objects, const std::string& relationships) {
  const auto graphs = ParseSceneGraphs(json::parse(objects), "objects.json",
                                       json::parse(relationships), "relationships.json");
  EXPECT_FALSE(graphs.ok());
  return graphs.ok() ? Error{} : graphs.error();
}

TEST(ParseSceneGraphs, ErrorsNameTheFileAndTheJsonPath) {
  const std::string no_relations = R"({"scans": []})";
  EXPECT_EQ(ParseError(R"({"scans": [{"scan": "a", "objects": [{"id": "1", "label": 12}]}]})",
                       no_relations)
                .message,
            "objects.json: /scans/0/objects/0/label: expected a non-empty string, got 12");
  EXPECT_THAT(ParseError(R"({"scans": [{"scan": "a", "objects": [{"id": [1], "label": "x"}]}]})",
                         no_relations)
                  .message,
              HasSubstr("objects.json: /scans/0/objects/0/id: expected an id"));
  EXPECT_THAT(
      ParseError(R"({"scans": [{"scan": "a", "objects": []}, {"scan": "a", "objects": []}]})",
                 no_relations)
          .message,
      HasSubstr("/scans/1/scan: scan \"a\" appears twice"));
  EXPECT_THAT(ParseError(R"({"scans": [{"scan": "a", "objects": [{"id": "1", "label": "x"},
                                                                  {"id": "1", "label": "y"}]}]})",
                         no_relations)
                  .message,
              HasSubstr("/scans/0/objects/1/id: object id \"1\" appears twice"));
  EXPECT_THAT(
      ParseError(kObjects, R"({"scans": [{"scan": "ref-1", "relationships": [[2, 9, 1, "x"]]}]})")
          .message,
      HasSubstr("relationships.json: /scans/0/relationships/0/1: object id \"9\" is not "
                "an object of scan \"ref-1\""));
  EXPECT_THAT(ParseError(kObjects, R"({"scans": [{"scan": "zzz", "relationships": []}]})").message,
              HasSubstr("relationships.json: /scans/0/scan: scan \"zzz\" is not in objects.json"));
  EXPECT_THAT(
      ParseError(kObjects, R"({"scans": [{"scan": "ref-1", "relationships": [[2, 1]]}]})").message,
      HasSubstr("/scans/0/relationships/0: expected [subject_id"));
  EXPECT_THAT(ParseError(R"({"scan": []})", no_relations).message,
              HasSubstr("objects.json: /: missing key \"scans\""));
}

TEST(ReadSceneGraphs, RoundTripsThroughFilesAndNamesBadFiles) {
  testing::TempDir dir;
  const auto graphs =
      ParseSceneGraphs(json::parse(kObjects), "o", json::parse(kRelationships), "r");
  ASSERT_TRUE(graphs.ok());
  ASSERT_TRUE(WriteSceneGraphs(dir / "objects.json", dir / "relationships.json", *graphs).ok());
  const auto back = ReadSceneGraphs(dir / "objects.json", dir / "relationships.json");
  ASSERT_TRUE(back.ok()) << back.message();
  ASSERT_EQ(back->scans.size(), 2u);
  EXPECT_EQ(back->Find("ref-1")->relationships[1].predicate, "front");

  testing::WriteTextFile(dir / "broken.json", "{\"scans\": [");
  const auto broken = ReadSceneGraphs(dir / "broken.json", dir / "relationships.json");
  ASSERT_FALSE(broken.ok());
  EXPECT_THAT(broken.message(), HasSubstr("broken.json: not valid JSON"));
  const auto missing = ReadSceneGraphs(dir / "missing.json", dir / "relationships.json");
  EXPECT_THAT(missing.message(), HasSubstr("missing.json: cannot open"));
}

}  // namespace
}  // namespace rio10
