// `rio10 retrieval` as one library call (docs/METRICS.md#scene-retrieval): scene graphs and scan
// roles read from the paths given, the scores of eval/scoring/retrieval_queries.h, and the outputs
// DIR/summary.json, summary.txt, ranks.txt, report.html (eval/scoring/retrieval_report.h).
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "eval/scoring/retrieval_queries.h"
#include "metrics/base/expected.h"

namespace rio10 {

struct RetrievalScoringRequest {
  std::filesystem::path objects;        // 3DSSG objects.json (every scan's nodes)
  std::filesystem::path relationships;  // 3DSSG relationships.json
  // Optional 3RScan.json naming each re-scan's reference; default the RIO10 ids (seqXX_01).
  std::filesystem::path annotations;
  std::filesystem::path frames_root;  // dataset ROOT with semantics/ (2D-3D queries)
  RetrievalOptions options;
  std::filesystem::path out_dir;
};

// The true reference of every re-scan: from the annotations when given, else the RIO10 ids.
Expected<ScanRoles> ReadScanRoles(const std::filesystem::path& annotations,
                                  const SceneGraphs& graphs);

// The "options" object of summary.json: the paths given (null when not) and the option names.
nlohmann::json RetrievalOptionsJson(const RetrievalScoringRequest& request);

Status WriteRetrievalOutputs(const RetrievalScoringRequest& request,
                             const RetrievalEvaluation& evaluation);

// Reads, scores and writes; returns summary.txt.
Expected<std::string> ScoreRetrievalToFolder(const RetrievalScoringRequest& request);

}  // namespace rio10
