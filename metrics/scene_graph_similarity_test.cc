#include "metrics/scene_graph_similarity.h"

#include <gtest/gtest.h>

namespace rio10 {
namespace {

Multiset Of(std::initializer_list<std::pair<std::string, std::int64_t>> items) {
  Multiset set;
  for (const auto& [element, count] : items) set[{element}] = count;
  return set;
}

TEST(Multiset, SizesIntersectionAndUnion) {
  // A = {a, a, b}, B = {a, b, b, c}: |A n B| = 2, |A u B| = 5.
  const Multiset a = Of({{"a", 2}, {"b", 1}});
  const Multiset b = Of({{"a", 1}, {"b", 2}, {"c", 1}});
  EXPECT_EQ(MultisetSize(a), 3);
  EXPECT_EQ(MultisetSize(b), 4);
  EXPECT_EQ(IntersectionSize(a, b), 2);
  EXPECT_EQ(UnionSize(a, b), 5);
  EXPECT_DOUBLE_EQ(Jaccard(a, b), 2.0 / 5.0);
  EXPECT_DOUBLE_EQ(SzymkiewiczSimpson(a, b), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(SetSimilarityOf(SetSimilarity::kJaccard, b, a), 2.0 / 5.0);
}

TEST(Multiset, SubsetScoresOneWithSimpsonButNotJaccard) {
  const Multiset small = Of({{"a", 1}});
  const Multiset large = Of({{"a", 1}, {"b", 3}});
  EXPECT_DOUBLE_EQ(SzymkiewiczSimpson(small, large), 1.0);
  EXPECT_DOUBLE_EQ(Jaccard(small, large), 0.25);
}

TEST(Multiset, EmptySideScoresZero) {
  const Multiset empty;
  const Multiset a = Of({{"a", 1}});
  EXPECT_EQ(Jaccard(empty, a), 0.0);
  EXPECT_EQ(SzymkiewiczSimpson(a, empty), 0.0);
  EXPECT_EQ(Jaccard(empty, empty), 0.0);
}

SceneGraph Room() {
  SceneGraph g;
  g.nodes = {{"1", "floor"}, {"2", "chair"}, {"3", "chair"}, {"4", "table"}};
  g.relationships = {{"2", "1", "standing on"}, {"3", "1", "standing on"},
                     {"4", "1", "standing on"}, {"2", "4", "close by"},
                     {"2", "4", "left"},        {"3", "2", "behind"}};
  return g;
}

TEST(BuildMultisets, ObjectsAreLabelCountPairs) {
  const SceneGraphMultisets sets = BuildMultisets(Room());
  const Multiset expected_objects = {{{"chair", "2"}, 1}, {{"floor", "1"}, 1}, {{"table", "1"}, 1}};
  EXPECT_EQ(sets.objects, expected_objects);
  // Edges: distinct id pairs (2,1) (3,1) (4,1) (2,4) (3,2); (2,4) carries two predicates.
  const Multiset expected_edges = {{{"chair", "floor"}, 2},
                                   {{"table", "floor"}, 1},
                                   {{"chair", "table"}, 1},
                                   {{"chair", "chair"}, 1}};
  EXPECT_EQ(sets.edges, expected_edges);
  EXPECT_EQ(MultisetSize(sets.relationships), 6);
  EXPECT_EQ((sets.relationships.at({"chair", "standing on", "floor"})), 2);
}

TEST(GraphSimilarity, GraphAgainstItselfScoresOne) {
  const SceneGraphMultisets sets = BuildMultisets(Room());
  for (const SetSimilarity kind : {SetSimilarity::kJaccard, SetSimilarity::kSzymkiewiczSimpson}) {
    EXPECT_DOUBLE_EQ(GraphSimilarity(sets, sets, kind, GraphParts::kNodes), 1.0);
    EXPECT_DOUBLE_EQ(GraphSimilarity(sets, sets, kind, GraphParts::kGraph), 1.0);
  }
}

TEST(GraphSimilarity, EmptyGraphScoresZero) {
  const SceneGraphMultisets sets = BuildMultisets(Room());
  const SceneGraphMultisets empty = BuildMultisets(SceneGraph{});
  EXPECT_EQ(GraphSimilarity(sets, empty, SetSimilarity::kJaccard, GraphParts::kGraph), 0.0);
  EXPECT_EQ(GraphSimilarity(empty, sets, SetSimilarity::kSzymkiewiczSimpson, GraphParts::kNodes),
            0.0);
  EXPECT_EQ(GraphSimilarity(empty, empty, SetSimilarity::kJaccard, GraphParts::kGraph), 0.0);
}

TEST(GraphSimilarity, HandComputedMeanOfThreeComponents) {
  // The room with one chair removed (node 3 and its two relationships).
  SceneGraph changed = Room();
  changed.nodes.erase(changed.nodes.begin() + 2);
  changed.relationships = {{"2", "1", "standing on"},
                           {"4", "1", "standing on"},
                           {"2", "4", "close by"},
                           {"2", "4", "left"}};
  const SceneGraphMultisets a = BuildMultisets(Room());
  const SceneGraphMultisets b = BuildMultisets(changed);
  // objects: {(chair,2),(floor,1),(table,1)} vs {(chair,1),(floor,1),(table,1)}: J = 2/4.
  // edges: {cf x2, tf, ct, cc} vs {cf, tf, ct}: J = 3/5.
  // relationships: 6 vs 4 with 4 in common: J = 4/6.
  EXPECT_DOUBLE_EQ(GraphSimilarity(a, b, SetSimilarity::kJaccard, GraphParts::kNodes), 0.5);
  EXPECT_DOUBLE_EQ(GraphSimilarity(a, b, SetSimilarity::kJaccard, GraphParts::kGraph),
                   (0.5 + 0.6 + 4.0 / 6.0) / 3.0);
  // Simpson: objects 2/3, edges 3/3, relationships 4/4.
  EXPECT_DOUBLE_EQ(GraphSimilarity(a, b, SetSimilarity::kSzymkiewiczSimpson, GraphParts::kGraph),
                   (2.0 / 3.0 + 1.0 + 1.0) / 3.0);
}

TEST(FrameSubgraph, KeepsVisibleNodesAndNonDirectionalEdgesAmongThem) {
  const SceneGraph sub = FrameSubgraph(Room(), {"1", "2", "4"});
  ASSERT_EQ(sub.nodes.size(), 3u);
  EXPECT_EQ(sub.nodes[1].label, "chair");
  // (2,1) standing on, (4,1) standing on, (2,4) close by; "left" dropped; node 3's edges gone.
  ASSERT_EQ(sub.relationships.size(), 3u);
  EXPECT_EQ(sub.relationships[2].predicate, "close by");
}

TEST(IsDirectionalPredicate, TheFourProximityPredicates) {
  EXPECT_TRUE(IsDirectionalPredicate("left"));
  EXPECT_TRUE(IsDirectionalPredicate(" Behind "));
  EXPECT_TRUE(IsDirectionalPredicate("FRONT"));
  EXPECT_TRUE(IsDirectionalPredicate("right"));
  EXPECT_FALSE(IsDirectionalPredicate("close by"));
  EXPECT_FALSE(IsDirectionalPredicate("standing on"));
}

}  // namespace
}  // namespace rio10
