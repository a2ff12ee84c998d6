#include "eval/scoring/object_relocalization.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace rio10 {
namespace {

using Key = std::pair<std::string, int>;

ObjectRecallRow MakeRow(const std::string& name,
                        const std::vector<const ObjectInstanceResult*>& rows,
                        const std::vector<RecallThreshold>& thresholds) {
  ObjectRecallRow row;
  row.name = name;
  row.instances = rows.size();
  for (const ObjectInstanceResult* r : rows) row.predicted += r->predicted ? 1 : 0;
  for (const RecallThreshold& threshold : thresholds) {
    std::size_t recalled = 0;
    double rotation_sum = 0, translation_sum = 0;
    for (const ObjectInstanceResult* r : rows) {
      if (r->predicted && r->translation_m < threshold.translation_m &&
          r->rotation_deg < threshold.rotation_deg) {
        ++recalled;
        rotation_sum += r->rotation_deg;
        translation_sum += r->translation_m;
      }
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    row.recalled.push_back(recalled);
    row.recall.push_back(rows.empty() ? 0.0 : static_cast<double>(recalled) / rows.size());
    row.mean_rotation_deg.push_back(recalled == 0 ? nan : rotation_sum / recalled);
    row.mean_translation_m.push_back(recalled == 0 ? nan : translation_sum / recalled);
  }
  return row;
}

// The usable predictions by (rescan, instance) and the keys of the non-finite ones.
struct PredictionIndex {
  std::map<Key, const ObjectPrediction*> usable;
  std::set<Key> non_finite;
};

PredictionIndex IndexPredictions(const ObjectPredictionFile& predictions) {
  PredictionIndex index;
  for (const ObjectPrediction& p : predictions.records) index.usable[{p.rescan, p.instance}] = &p;
  for (const ObjectPrediction& p : predictions.non_finite) {
    index.non_finite.insert({p.rescan, p.instance});
  }
  return index;
}

// What a re-scan says about the reference's instances.
struct RescanChanges {
  std::map<int, const RigidChange*> change_of;  // by reference instance
  std::set<int> gone, deformed;
};

RescanChanges ChangesOf(const RescanAnnotation& rescan) {
  RescanChanges changes;
  for (const RigidChange& change : rescan.rigid) {
    changes.change_of[change.instance_reference] = &change;
  }
  changes.gone = std::set<int>(rescan.removed.begin(), rescan.removed.end());
  changes.deformed = std::set<int>(rescan.nonrigid.begin(), rescan.nonrigid.end());
  return changes;
}

// The poses a prediction of `change`'s instance may match: its own, then those of its
// look-alikes that are still rigid in the re-scan (moved or in place).
struct CandidateTruths {
  std::vector<Eigen::Matrix4d> rescan_from_reference;
  std::vector<int> instances;  // parallel
};

CandidateTruths CandidateTruthsOf(const SceneAnnotation& scene, const RescanChanges& changes,
                                  const RigidChange& change) {
  CandidateTruths truths{{change.rescan_from_reference}, {change.instance_reference}};
  for (const auto& [twin, twin_from_instance] : LookAlikesOf(scene, change.instance_reference)) {
    if (const auto twin_change = changes.change_of.find(twin);
        twin_change != changes.change_of.end()) {
      truths.rescan_from_reference.push_back(twin_change->second->rescan_from_reference *
                                             twin_from_instance);
    } else if (!changes.gone.contains(twin) && !changes.deformed.contains(twin)) {
      truths.rescan_from_reference.push_back(twin_from_instance);
    } else {
      continue;
    }
    truths.instances.push_back(twin);
  }
  return truths;
}

// An instance's result before scoring: ids, symmetry, label and category.
ObjectInstanceResult UnscoredResult(const SceneAnnotation& scene, const RescanAnnotation& rescan,
                                    const RigidChange& change, const ObjectLabels& labels,
                                    const ObjectCategories& categories) {
  ObjectInstanceResult result;
  result.reference = scene.reference;
  result.rescan = rescan.id;
  result.instance = change.instance_reference;
  result.symmetry = change.symmetry;
  result.matched_instance = change.instance_reference;
  if (const auto label = labels.find({scene.reference, change.instance_reference});
      label != labels.end()) {
    result.label = label->second;
    result.category = categories.CategoryOf(label->second);
  } else {
    result.category = std::string(kOtherCategory);
  }
  return result;
}

// Annotated instances without a centre (the first few named).
struct MissingCentres {
  std::vector<std::string> examples;
  std::size_t count = 0;
};

// Everything the annotated instances are scored against.
struct ObjectTruthInputs {
  const PredictionIndex& predictions;
  const ObjectCenters& centers;
  const ObjectLabels& labels;
  const ObjectCategories& categories;
  const ObjectEvaluationOptions& options;
};

// Scores the rigid changes of one re-scan into `evaluation`, recording the annotated keys.
void EvaluateRescan(const ObjectTruthInputs& in, const SceneAnnotation& scene,
                    const RescanAnnotation& rescan, ObjectEvaluation& evaluation,
                    std::set<Key>& annotated, MissingCentres& missing) {
  const RescanChanges changes = ChangesOf(rescan);
  for (const RigidChange& change : rescan.rigid) {
    const Key key{rescan.id, change.instance_reference};
    annotated.insert(key);
    ObjectInstanceResult result = UnscoredResult(scene, rescan, change, in.labels, in.categories);
    const auto centre = in.centers.find({scene.reference, change.instance_reference});
    if (centre == in.centers.end()) {
      if (missing.examples.size() < 5) {
        missing.examples.push_back(scene.reference + " instance " +
                                   std::to_string(change.instance_reference));
      }
      ++missing.count;
      continue;
    }
    const auto prediction = in.predictions.usable.find(key);
    if (prediction != in.predictions.usable.end()) {
      const CandidateTruths truths = CandidateTruthsOf(scene, changes, change);
      const ObjectPoseError error = SymmetryAwareObjectError(
          prediction->second->rescan_from_reference, truths.rescan_from_reference, centre->second,
          change.symmetry, in.options.error);
      result.predicted = true;
      result.rotation_deg = error.rotation_deg;
      result.translation_m = error.translation_m;
      result.matched_instance = truths.instances[error.truth_index];
      ++evaluation.matched_predictions;
      if (error.truth_index != 0) ++evaluation.look_alike_matches;
    } else if (in.predictions.non_finite.contains(key)) {
      ++evaluation.not_predicted_non_finite;
    }
    evaluation.instances.push_back(std::move(result));
  }
}

Error MissingCentresError(const MissingCentres& missing) {
  std::string examples;
  for (const std::string& m : missing.examples) examples += (examples.empty() ? "" : ", ") + m;
  return Error{std::to_string(missing.count) + " annotated instance(s) have no centre (e.g. " +
               examples +
               "): pass --centers FILE or --data ROOT with the reference scans' labels.ply"};
}

void CountUnknownPredictions(const ObjectPredictionFile& predictions,
                             const std::set<Key>& annotated, std::size_t max_examples,
                             ObjectEvaluation& evaluation) {
  for (const ObjectPrediction& p : predictions.records) {
    if (annotated.contains({p.rescan, p.instance})) continue;
    if (evaluation.unknown_examples.size() < max_examples) {
      evaluation.unknown_examples.push_back(p.rescan + " " + std::to_string(p.instance) + " (" +
                                            p.where + ")");
    }
    ++evaluation.unknown_predictions;
  }
}

// The overall row and one row per category in the categories' order ("other" last).
void AddRecallRows(const ObjectCategories& categories,
                   const std::vector<RecallThreshold>& thresholds, ObjectEvaluation& evaluation) {
  std::vector<const ObjectInstanceResult*> all;
  std::map<std::string, std::vector<const ObjectInstanceResult*>> by_category;
  for (const ObjectInstanceResult& r : evaluation.instances) {
    all.push_back(&r);
    by_category[r.category].push_back(&r);
  }
  evaluation.overall = MakeRow("all", all, thresholds);
  std::vector<std::string> order = categories.order;
  if (std::find(order.begin(), order.end(), kOtherCategory) == order.end()) {
    order.emplace_back(kOtherCategory);
  }
  for (const std::string& category : order) {
    const auto it = by_category.find(category);
    if (it == by_category.end()) continue;
    evaluation.categories.push_back(MakeRow(category, it->second, thresholds));
  }
}

}  // namespace

Expected<ObjectEvaluation> EvaluateObjects(const ObjectAnnotations& annotations,
                                           const ObjectPredictionFile& predictions,
                                           const ObjectCenters& centers, const ObjectLabels& labels,
                                           const ObjectCategories& categories,
                                           const ObjectEvaluationOptions& options) {
  const PredictionIndex index = IndexPredictions(predictions);
  const ObjectTruthInputs inputs{index, centers, labels, categories, options};
  ObjectEvaluation evaluation;
  evaluation.thresholds = options.thresholds;
  std::set<Key> annotated;
  MissingCentres missing;
  for (const SceneAnnotation& scene : annotations.scenes) {
    if (options.scene_type && scene.type != *options.scene_type) continue;
    ++evaluation.scenes;
    for (const RescanAnnotation& rescan : scene.rescans) {
      ++evaluation.rescans;
      EvaluateRescan(inputs, scene, rescan, evaluation, annotated, missing);
    }
  }
  if (missing.count > 0) return MissingCentresError(missing);
  if (evaluation.instances.empty()) {
    return Error{"the annotations hold no rigid change to evaluate" +
                 (options.scene_type ? " in scenes of type \"" + *options.scene_type + "\""
                                     : std::string())};
  }
  CountUnknownPredictions(predictions, annotated, options.max_unknown_examples, evaluation);
  if (evaluation.matched_predictions == 0) {
    return Error{
        predictions.name + ": no prediction matches an annotated (rescan, instance) pair (" +
        std::to_string(predictions.records.size()) + " usable predictions, " +
        std::to_string(evaluation.unknown_predictions) + " unknown" +
        (evaluation.unknown_examples.empty() ? std::string()
                                             : ", e.g. " + evaluation.unknown_examples.front()) +
        ")"};
  }
  AddRecallRows(categories, options.thresholds, evaluation);
  return evaluation;
}

}  // namespace rio10
