// Object instance re-localization scoring (docs/METRICS.md#object-re-localization, thesis
// Sec. 9.4.2): every rigid change of every re-scan in 3RScan.json is one instance to re-localize;
// the prediction for (re-scan, reference instance) is scored with the symmetry- and
// look-alike-aware error of metrics/object_pose_error.h; recall at (0.1 m, 10 deg) and (0.2 m, 20
// deg) (strictly below both), mean errors of the recalled, per category.
//
// Valid truths of instance r in a re-scan: its own rigid transform T_r, and for every
// look-alike s (ambiguity links, any chain, either direction) with alignment A (r onto s in the
// reference scan): T_s * A when s has a rigid change in that re-scan, A alone when s is neither
// moved, removed nor non-rigid there (it stayed; rigid transforms are in reference-scan
// coordinates). Removed and non-rigid look-alikes give no valid truth.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "eval/formats/object_annotations_io.h"
#include "eval/formats/object_predictions_io.h"
#include "eval/scoring/object_categories.h"
#include "eval/scoring/object_centers.h"
#include "metrics/base/expected.h"
#include "metrics/object_pose_error.h"

namespace rio10 {

struct RecallThreshold {
  double translation_m = 0.1;
  double rotation_deg = 10.0;
};

struct ObjectEvaluationOptions {
  std::vector<RecallThreshold> thresholds = {{0.1, 10.0}, {0.2, 20.0}};
  ObjectPoseErrorOptions error;           // how the best valid truth is chosen
  std::optional<std::string> scene_type;  // only scenes whose "type" is this (e.g. "test")
  std::size_t max_unknown_examples = 10;
};

struct ObjectInstanceResult {
  std::string reference;  // reference scan id
  std::string rescan;     // re-scan id
  int instance = 0;       // reference instance id
  std::string label;      // "" when no label source knows it
  std::string category;
  ObjectSymmetry symmetry = ObjectSymmetry::kNone;
  bool predicted = false;
  double rotation_deg = 0;   // valid only when predicted
  double translation_m = 0;  // valid only when predicted
  int matched_instance = 0;  // the instance whose valid truth was closest (r or a look-alike)
};

// One row of the recall table (all instances, or one category).
struct ObjectRecallRow {
  std::string name;  // "all" or the category
  std::size_t instances = 0;
  std::size_t predicted = 0;
  std::vector<std::size_t> recalled;       // per threshold
  std::vector<double> recall;              // recalled / instances (0 for no instance)
  std::vector<double> mean_rotation_deg;   // of the recalled; NaN when none
  std::vector<double> mean_translation_m;  // of the recalled; NaN when none
};

struct ObjectEvaluation {
  std::vector<RecallThreshold> thresholds;
  std::vector<ObjectInstanceResult> instances;  // annotation order
  ObjectRecallRow overall;
  std::vector<ObjectRecallRow> categories;  // mapping order, then "other"; only non-empty
  std::size_t scenes = 0;
  std::size_t rescans = 0;
  std::size_t matched_predictions = 0;
  std::size_t not_predicted_non_finite = 0;   // annotated instances whose prediction was NaN/null
  std::size_t unknown_predictions = 0;        // (rescan, instance) pairs not annotated: ignored
  std::vector<std::string> unknown_examples;  // first few, "rescan instance (line N)"
  std::size_t look_alike_matches = 0;         // recalled-or-not predictions closest to a twin
};

// Labels of reference-scan instances: (reference scan id, instance id) -> label.
using ObjectLabels = std::map<std::pair<std::string, int>, std::string>;

// Fails when an evaluated instance has no centre (naming the first few), when no instance is
// evaluated, or when no prediction matches an annotated (re-scan, instance).
// `centers` is keyed by reference scan id.
Expected<ObjectEvaluation> EvaluateObjects(const ObjectAnnotations& annotations,
                                           const ObjectPredictionFile& predictions,
                                           const ObjectCenters& centers, const ObjectLabels& labels,
                                           const ObjectCategories& categories,
                                           const ObjectEvaluationOptions& options = {});

}  // namespace rio10
