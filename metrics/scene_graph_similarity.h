// Scene-graph similarity for scene retrieval (docs/METRICS.md#scene-retrieval, thesis Ch. 7
// eq. 7.1-7.6). Pure: std only. A graph is reduced to three multisets:
//   objects:       the set of (label, count of that label) pairs (eq. 7.3; each distinct label
//                  once, so {chair, chair, table} -> {(chair, 2), (table, 1)});
//   edges:         one (subject label, object label) pair per distinct ordered (subject id,
//                  object id) pair that has at least one relationship (eq. 7.4);
//   relationships: one (subject label, predicate, object label) triple per relationship.
// Multiset size sums multiplicities, intersection takes the minimum, union the maximum.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace rio10 {

struct SceneGraphNode {
  std::string id;     // instance id within its scan (3DSSG ids are strings)
  std::string label;  // semantic label, e.g. "chair"
};

struct SceneGraphRelationship {
  std::string subject_id;
  std::string object_id;
  std::string predicate;  // predicate name, e.g. "standing on"
};

struct SceneGraph {
  std::vector<SceneGraphNode> nodes;                  // ids unique
  std::vector<SceneGraphRelationship> relationships;  // ids refer to nodes
};

// Element -> multiplicity (> 0). An element is a tuple of strings.
using Multiset = std::map<std::vector<std::string>, std::int64_t>;

std::int64_t MultisetSize(const Multiset& set);
std::int64_t IntersectionSize(const Multiset& a, const Multiset& b);
std::int64_t UnionSize(const Multiset& a, const Multiset& b);

enum class SetSimilarity { kJaccard, kSzymkiewiczSimpson };
// Which multisets a graph similarity averages: objects only, or all three.
enum class GraphParts { kNodes, kGraph };

// |A n B| / |A u B|; 0 when a side is empty.
double Jaccard(const Multiset& a, const Multiset& b);
// |A n B| / min(|A|, |B|); 0 when a side is empty.
double SzymkiewiczSimpson(const Multiset& a, const Multiset& b);
double SetSimilarityOf(SetSimilarity kind, const Multiset& a, const Multiset& b);

struct SceneGraphMultisets {
  Multiset objects;
  Multiset edges;
  Multiset relationships;
};

// Relationships whose ids name no node are skipped (readers reject them before this).
SceneGraphMultisets BuildMultisets(const SceneGraph& graph);

// Mean of the component similarities used: objects only (kNodes) or objects, edges and
// relationships (kGraph). A graph without relationships therefore scores at most 1/3 against
// itself with kGraph (the empty components score 0).
double GraphSimilarity(const SceneGraphMultisets& a, const SceneGraphMultisets& b,
                       SetSimilarity kind, GraphParts parts);

// The directional proximity predicates dropped from 2D (per-frame) graphs: "left", "right",
// "front", "behind" (compared case-insensitively, surrounding spaces ignored).
bool IsDirectionalPredicate(std::string_view predicate);

// The graph of what one frame sees (docs/METRICS.md#scene-retrieval, 2D-3D queries): the nodes
// whose ids are in `visible_ids`, the relationships among them, directional predicates dropped.
SceneGraph FrameSubgraph(const SceneGraph& graph, const std::set<std::string>& visible_ids);

}  // namespace rio10
