// Scene retrieval (docs/METRICS.md#scene-retrieval, thesis Ch. 7): every query graph ranks the pool
// of reference-scan graphs by graph similarity (metrics/scene_graph_similarity.h); the rank of its
// true reference is pessimistic on ties (metrics/retrieval_ranking.h).
//   3D-3D: a query is a re-scan's whole graph.
//   2D-3D: a query is one frame of a re-scan: the nodes whose instance ids appear in
//          ROOT/semantics/<rescan>/frame-NNNNNN.instances.png (at least min_visible_px pixels),
//          the relationships among them, directional proximity predicates dropped.
// Which scans are references: from 3RScan.json-style annotations (each scene's "reference" is
// the reference of its "scans"), or, without annotations, from RIO10 ids (seqXX_01 is the
// reference of every seqXX_YY).
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "eval/formats/object_annotations_io.h"
#include "eval/formats/scene_graph_io.h"
#include "metrics/base/expected.h"
#include "metrics/scene_graph_similarity.h"

namespace rio10 {

struct ScanRoles {
  std::vector<std::string> references;                     // pool candidates, in order
  std::map<std::string, std::string> reference_of_rescan;  // re-scan -> its reference
  std::string source;                                      // "annotations" or "rio10-ids"
};

ScanRoles ScanRolesFromAnnotations(const ObjectAnnotations& annotations);
// Every scan id of `graphs` that parses as seqXX_YY; fails naming the first other id.
Expected<ScanRoles> ScanRolesFromRio10Ids(const SceneGraphs& graphs);

enum class RetrievalQueries { kRescans, kFrames };

struct RetrievalOptions {
  RetrievalQueries queries = RetrievalQueries::kRescans;
  SetSimilarity similarity = SetSimilarity::kJaccard;
  GraphParts parts = GraphParts::kGraph;
  int min_visible_px = 1;  // 2D-3D: pixels an instance needs to count as visible
  bool quiet = false;      // no progress line
};

struct RetrievalQueryResult {
  std::string query;       // re-scan id, or "rescan/frame-NNNNNN"
  std::string truth;       // its reference scan id
  int rank = 0;            // pessimistic rank of the truth in the pool (1 = best)
  std::string best_match;  // highest-scoring pool scan (first in pool order on ties)
  double best_score = 0;
  double truth_score = 0;
};

struct RetrievalEvaluation {
  std::vector<std::string> pool;  // reference scans with a graph
  std::vector<RetrievalQueryResult> queries;
  std::map<int, double> top_k;  // k in {1, 3, 5} -> accuracy
  std::string reference_source;
  std::size_t rescans = 0;                          // re-scans known to the roles
  std::size_t rescans_without_graph = 0;            // skipped: not in objects.json
  std::size_t rescans_without_reference_graph = 0;  // skipped: their reference has no graph
  std::size_t rescans_without_frames = 0;           // 2D-3D: no semantics folder / no image
  std::size_t frames_without_instances = 0;         // 2D-3D: empty query graphs (still ranked)
  std::size_t unassigned_scans = 0;                 // graphs neither reference nor re-scan
};

// Fails when the pool or the query list is empty, or (2D-3D) an instance image is unreadable.
Expected<RetrievalEvaluation> EvaluateRetrieval(const SceneGraphs& graphs, const ScanRoles& roles,
                                                const std::filesystem::path& frames_root,
                                                const RetrievalOptions& options);

}  // namespace rio10
