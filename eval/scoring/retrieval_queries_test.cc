#include "eval/scoring/retrieval_queries.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;

SceneGraph Graph(std::vector<SceneGraphNode> nodes, std::vector<SceneGraphRelationship> rels = {}) {
  return {std::move(nodes), std::move(rels)};
}

SceneGraph KitchenA() {
  return Graph({{"1", "floor"}, {"2", "chair"}, {"3", "chair"}, {"4", "table"}},
               {{"2", "1", "standing on"},
                {"3", "1", "standing on"},
                {"4", "1", "standing on"},
                {"2", "4", "left"}});
}
SceneGraph BedroomB() {
  return Graph({{"1", "floor"}, {"2", "bed"}, {"3", "lamp"}},
               {{"2", "1", "standing on"}, {"3", "2", "close by"}});
}
SceneGraph LivingC() {
  return Graph({{"1", "floor"}, {"2", "sofa"}, {"3", "chair"}},
               {{"2", "1", "standing on"}, {"3", "2", "close by"}});
}

// Three references; their re-scans carry the ground-truth graphs of the references (re-a, re-c)
// or a changed one (re-b lost its lamp).
SceneGraphs World() {
  SceneGraph b_changed = BedroomB();
  b_changed.nodes.pop_back();
  b_changed.relationships.pop_back();
  return {{{"ref-a", KitchenA()},
           {"ref-b", BedroomB()},
           {"ref-c", LivingC()},
           {"re-a", KitchenA()},
           {"re-b", b_changed},
           {"re-c", LivingC()}}};
}

ScanRoles Roles() {
  ScanRoles roles;
  roles.references = {"ref-a", "ref-b", "ref-c"};
  roles.reference_of_rescan = {
      {"re-a", "ref-a"}, {"re-b", "ref-b"}, {"re-c", "ref-c"}, {"re-d", "ref-a"}};
  roles.source = "test";
  return roles;
}

TEST(EvaluateRetrieval, GroundTruthGraphsFindTheirScenes) {
  for (const SetSimilarity similarity :
       {SetSimilarity::kJaccard, SetSimilarity::kSzymkiewiczSimpson}) {
    for (const GraphParts parts : {GraphParts::kNodes, GraphParts::kGraph}) {
      RetrievalOptions options;
      options.similarity = similarity;
      options.parts = parts;
      const auto evaluation = EvaluateRetrieval(World(), Roles(), {}, options);
      ASSERT_TRUE(evaluation.ok()) << evaluation.message();
      ASSERT_EQ(evaluation->queries.size(), 3u);
      EXPECT_EQ(evaluation->top_k.at(1), 1.0);
      EXPECT_EQ(evaluation->rescans_without_graph, 1u);  // re-d
      EXPECT_EQ(evaluation->queries[0].query, "re-a");
      EXPECT_EQ(evaluation->queries[0].best_match, "ref-a");
      EXPECT_DOUBLE_EQ(evaluation->queries[0].best_score, 1.0);  // a graph against itself
    }
  }
}

TEST(EvaluateRetrieval, TiesRankPessimistically) {
  SceneGraphs graphs = World();
  graphs.scans.push_back({"ref-twin", KitchenA()});  // a second reference identical to ref-a
  ScanRoles roles = Roles();
  roles.references.push_back("ref-twin");
  const auto evaluation = EvaluateRetrieval(graphs, roles, {}, RetrievalOptions{});
  ASSERT_TRUE(evaluation.ok());
  EXPECT_EQ(evaluation->queries[0].rank, 2);  // re-a ties with ref-twin
  EXPECT_EQ(evaluation->queries[0].best_match, "ref-a");
  EXPECT_DOUBLE_EQ(evaluation->top_k.at(1), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(evaluation->top_k.at(3), 1.0);
}

TEST(EvaluateRetrieval, FrameQueriesUseTheVisibleInstances) {
  testing::TempDir root;
  // re-a frame 0 sees the floor (1) and both chairs (2, 3); frame 1 sees nothing; re-c frame 3
  // sees the sofa (2) with 2 pixels and the chair (3) with 1 pixel.
  InstanceImage frame0(4, 2, 0);
  frame0.pixels = {1, 1, 2, 2, 3, 3, 0, 0};
  testing::WriteInstancePngFixture(root / "semantics/re-a/frame-000000.instances.png", frame0);
  testing::WriteInstancePngFixture(root / "semantics/re-a/frame-000001.instances.png",
                                   InstanceImage(4, 2, 0));
  InstanceImage frame3(4, 2, 0);
  frame3.pixels = {2, 2, 3, 0, 0, 0, 0, 0};
  testing::WriteInstancePngFixture(root / "semantics/re-c/frame-000003.instances.png", frame3);
  testing::WriteTextFile(root / "semantics/re-c/frame-000003.color.jpg", "not an instance image");
  RetrievalOptions options;
  options.queries = RetrievalQueries::kFrames;
  options.similarity = SetSimilarity::kSzymkiewiczSimpson;
  options.quiet = true;
  const auto evaluation = EvaluateRetrieval(World(), Roles(), root.path(), options);
  ASSERT_TRUE(evaluation.ok()) << evaluation.message();
  ASSERT_EQ(evaluation->queries.size(), 3u);
  EXPECT_EQ(evaluation->queries[0].query, "re-a/frame-000000");
  EXPECT_EQ(evaluation->queries[0].rank, 1);
  // Frame 0: objects {(floor,1),(chair,2)} all in ref-a (1); edges {cf x2} (1); relationships
  // {chair standing on floor x2} (1): score 1 with Simpson.
  EXPECT_DOUBLE_EQ(evaluation->queries[0].truth_score, 1.0);
  // The empty frame scores 0 everywhere: last of 3 (pessimistic).
  EXPECT_EQ(evaluation->queries[1].rank, 3);
  EXPECT_EQ(evaluation->frames_without_instances, 1u);
  EXPECT_EQ(evaluation->rescans_without_frames, 1u);  // re-b has no semantics folder
  EXPECT_EQ(evaluation->queries[2].query, "re-c/frame-000003");
  EXPECT_EQ(evaluation->queries[2].rank, 1);

  options.min_visible_px = 2;  // now frame 3 sees the sofa alone: (sofa,1) only in ref-c
  const auto stricter = EvaluateRetrieval(World(), Roles(), root.path(), options);
  ASSERT_TRUE(stricter.ok());
  EXPECT_EQ(stricter->queries[2].rank, 1);
  EXPECT_DOUBLE_EQ(stricter->queries[2].truth_score, 1.0 / 3.0);  // no edge among visible nodes
}

TEST(ScanRolesFromRio10Ids, Seq01IsTheReference) {
  const SceneGraphs graphs = {{{"seq01_01", KitchenA()},
                               {"seq01_02", KitchenA()},
                               {"seq02_01", BedroomB()},
                               {"seq02_03", BedroomB()}}};
  const auto roles = ScanRolesFromRio10Ids(graphs);
  ASSERT_TRUE(roles.ok());
  EXPECT_EQ(roles->references, (std::vector<std::string>{"seq01_01", "seq02_01"}));
  EXPECT_EQ(roles->reference_of_rescan.at("seq02_03"), "seq02_01");
  EXPECT_EQ(roles->reference_of_rescan.size(), 2u);
  const SceneGraphs other = {{{"531cff08-0021", KitchenA()}}};
  EXPECT_THAT(ScanRolesFromRio10Ids(other).message(),
              HasSubstr("\"531cff08-0021\" is not a RIO10 id"));
}

TEST(EvaluateRetrieval, FailsWithoutPoolOrQueries) {
  ScanRoles roles = Roles();
  roles.references = {"nope"};
  EXPECT_THAT(EvaluateRetrieval(World(), roles, {}, {}).message(), HasSubstr("no reference scan"));
  roles = Roles();
  roles.reference_of_rescan = {{"re-x", "ref-a"}};
  EXPECT_THAT(EvaluateRetrieval(World(), roles, {}, {}).message(), HasSubstr("no query"));
}

}  // namespace
}  // namespace rio10
