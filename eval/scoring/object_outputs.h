// `rio10 objects` as one library call (docs/METRICS.md#object-re-localization): its inputs
// (annotations, predictions, instance centres, labels, categories) read from the paths given, the
// scores of eval/scoring/object_relocalization.h, and the outputs DIR/summary.json, summary.txt,
// instances.txt, report.html (eval/scoring/object_report.h).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "eval/scoring/object_relocalization.h"
#include "metrics/base/expected.h"

namespace rio10 {

struct ObjectScoringRequest {
  std::filesystem::path annotations;  // 3RScan.json with the true rigid changes
  std::filesystem::path predictions;  // text or JSON (docs/FORMATS.md, "Object predictions")
  std::filesystem::path objects;      // optional 3DSSG objects.json: labels of the references
  std::filesystem::path centers;      // optional `scan_id instance_id cx cy cz` (metres)
  // Optional dataset ROOT: centres from models/<reference>/labels.ply (where --centers has
  // none), labels from semantics/<reference>/instances.txt (without `objects`).
  std::filesystem::path data_root;
  std::filesystem::path categories;  // optional `label<TAB>category`; default the built-in
  ObjectEvaluationOptions options;
  std::size_t max_problems = 1000;  // prediction-file problems listed
  bool quiet = false;               // prediction-file warnings are not printed
  std::filesystem::path out_dir;
};

struct ObjectInputs {
  ObjectAnnotations annotations;
  ObjectPredictionFile predictions;
  ObjectCenters centers;
  ObjectLabels labels;
  ObjectCategories categories;
};

// Labels of the reference scans' instances from a 3DSSG objects.json (object id = instance id;
// nodes whose id is not a whole non-negative number are left out).
Expected<ObjectLabels> LabelsFromObjectsJson(const std::filesystem::path& path,
                                             const ObjectAnnotations& annotations);

// Prints the prediction file's problems to stderr; fails when it has an error.
Expected<ObjectInputs> ReadObjectInputs(const ObjectScoringRequest& request);

// The "options" object of summary.json: the paths given (null when not), the prediction form.
nlohmann::json ObjectOptionsJson(const ObjectScoringRequest& request,
                                 const ObjectPredictionFile& predictions);

Status WriteObjectOutputs(const ObjectScoringRequest& request,
                          const ObjectPredictionFile& predictions,
                          const ObjectEvaluation& evaluation);

// Reads, scores and writes; returns summary.txt.
Expected<std::string> ScoreObjectsToFolder(const ObjectScoringRequest& request);

}  // namespace rio10
