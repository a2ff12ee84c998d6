#include "metrics/scene_graph_similarity.h"

#include <algorithm>
#include <cctype>
#include <unordered_map>

namespace rio10 {

std::int64_t MultisetSize(const Multiset& set) {
  std::int64_t size = 0;
  for (const auto& [element, count] : set) size += count;
  return size;
}

std::int64_t IntersectionSize(const Multiset& a, const Multiset& b) {
  std::int64_t size = 0;
  for (const auto& [element, count] : a) {
    const auto it = b.find(element);
    if (it != b.end()) size += std::min(count, it->second);
  }
  return size;
}

std::int64_t UnionSize(const Multiset& a, const Multiset& b) {
  return MultisetSize(a) + MultisetSize(b) - IntersectionSize(a, b);  // max = a + b - min
}

double Jaccard(const Multiset& a, const Multiset& b) {
  if (a.empty() || b.empty()) return 0.0;
  return static_cast<double>(IntersectionSize(a, b)) / static_cast<double>(UnionSize(a, b));
}

double SzymkiewiczSimpson(const Multiset& a, const Multiset& b) {
  if (a.empty() || b.empty()) return 0.0;
  return static_cast<double>(IntersectionSize(a, b)) /
         static_cast<double>(std::min(MultisetSize(a), MultisetSize(b)));
}

double SetSimilarityOf(SetSimilarity kind, const Multiset& a, const Multiset& b) {
  return kind == SetSimilarity::kJaccard ? Jaccard(a, b) : SzymkiewiczSimpson(a, b);
}

SceneGraphMultisets BuildMultisets(const SceneGraph& graph) {
  SceneGraphMultisets sets;
  std::unordered_map<std::string, const std::string*> label_of;
  std::map<std::string, std::int64_t> label_counts;
  for (const SceneGraphNode& node : graph.nodes) {
    label_of.emplace(node.id, &node.label);
    ++label_counts[node.label];
  }
  for (const auto& [label, count] : label_counts) {
    sets.objects[{label, std::to_string(count)}] = 1;
  }
  std::set<std::pair<std::string, std::string>> edges_seen;
  for (const SceneGraphRelationship& relation : graph.relationships) {
    const auto subject = label_of.find(relation.subject_id);
    const auto object = label_of.find(relation.object_id);
    if (subject == label_of.end() || object == label_of.end()) continue;
    if (edges_seen.emplace(relation.subject_id, relation.object_id).second) {
      ++sets.edges[{*subject->second, *object->second}];
    }
    ++sets.relationships[{*subject->second, relation.predicate, *object->second}];
  }
  return sets;
}

double GraphSimilarity(const SceneGraphMultisets& a, const SceneGraphMultisets& b,
                       SetSimilarity kind, GraphParts parts) {
  const double objects = SetSimilarityOf(kind, a.objects, b.objects);
  if (parts == GraphParts::kNodes) return objects;
  return (objects + SetSimilarityOf(kind, a.edges, b.edges) +
          SetSimilarityOf(kind, a.relationships, b.relationships)) /
         3.0;
}

bool IsDirectionalPredicate(std::string_view predicate) {
  while (!predicate.empty() && std::isspace(static_cast<unsigned char>(predicate.front()))) {
    predicate.remove_prefix(1);
  }
  while (!predicate.empty() && std::isspace(static_cast<unsigned char>(predicate.back()))) {
    predicate.remove_suffix(1);
  }
  std::string lower(predicate);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return lower == "left" || lower == "right" || lower == "front" || lower == "behind";
}

SceneGraph FrameSubgraph(const SceneGraph& graph, const std::set<std::string>& visible_ids) {
  SceneGraph sub;
  for (const SceneGraphNode& node : graph.nodes) {
    if (visible_ids.contains(node.id)) sub.nodes.push_back(node);
  }
  for (const SceneGraphRelationship& relation : graph.relationships) {
    if (visible_ids.contains(relation.subject_id) && visible_ids.contains(relation.object_id) &&
        !IsDirectionalPredicate(relation.predicate)) {
      sub.relationships.push_back(relation);
    }
  }
  return sub;
}

}  // namespace rio10
