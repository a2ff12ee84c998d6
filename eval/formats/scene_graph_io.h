// Scene graphs in the 3DSSG format (docs/METRICS.md#scene-retrieval):
//   objects.json       {"scans": [{"scan": id, "objects": [{"id": "1", "label": "floor", ...}]}]}
//   relationships.json {"scans": [{"scan": id, "relationships": [[subject_id, object_id,
//                                   predicate_id, "predicate name"], ...]}]}
// Object ids are strings in objects.json; relationships.json may spell them as integers (the
// real 3DSSG files do): both are read as the same string id. Other keys are ignored.
// Errors name the file and the JSON path of the bad value, e.g.
//   "objects.json: /scans/3/objects/5/label: expected a non-empty string, got 12".
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "metrics/base/expected.h"
#include "metrics/scene_graph_similarity.h"

namespace rio10 {

struct ScanGraph {
  std::string scan;  // scan id (a 3RScan id, or seqXX_YY for RIO10)
  SceneGraph graph;
};

struct SceneGraphs {
  std::vector<ScanGraph> scans;  // in objects.json order, scan ids unique
  // nullptr when the scan has no graph.
  const SceneGraph* Find(std::string_view scan) const;
};

// Validates both documents together: every relationships.json scan must be in objects.json,
// every relationship must name objects of its scan; duplicate scans or object ids are errors.
// A scan of objects.json without a relationships entry has no relationships.
Expected<SceneGraphs> ParseSceneGraphs(const nlohmann::json& objects, std::string_view objects_name,
                                       const nlohmann::json& relationships,
                                       std::string_view relationships_name);
// Reads the two files (names in messages are the paths as given).
Expected<SceneGraphs> ReadSceneGraphs(const std::filesystem::path& objects_path,
                                      const std::filesystem::path& relationships_path);

// The two documents of `graphs` (predicate ids numbered from 0 in sorted name order).
nlohmann::json ObjectsJson(const SceneGraphs& graphs);
nlohmann::json RelationshipsJson(const SceneGraphs& graphs);
// Writes both files atomically.
Status WriteSceneGraphs(const std::filesystem::path& objects_path,
                        const std::filesystem::path& relationships_path, const SceneGraphs& graphs);

}  // namespace rio10
