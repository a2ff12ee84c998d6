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

}  // namespace

Expected<ObjectEvaluation> EvaluateObjects(const ObjectAnnotations& annotations,
                                           const ObjectPredictionFile& predictions,
                                           const ObjectCenters& centers, const ObjectLabels& labels,
                                           const ObjectCategories& categories,
                                           const ObjectEvaluationOptions& options) {
  std::map<Key, const ObjectPrediction*> predicted;
  for (const ObjectPrediction& p : predictions.records) predicted[{p.rescan, p.instance}] = &p;
  std::set<Key> non_finite;
  for (const ObjectPrediction& p : predictions.non_finite)
    non_finite.insert({p.rescan, p.instance});

  ObjectEvaluation evaluation;
  evaluation.thresholds = options.thresholds;
  std::set<Key> annotated;
  std::vector<std::string> missing_centres;
  std::size_t missing_centre_count = 0;
  for (const SceneAnnotation& scene : annotations.scenes) {
    if (options.scene_type && scene.type != *options.scene_type) continue;
    ++evaluation.scenes;
    for (const RescanAnnotation& rescan : scene.rescans) {
      ++evaluation.rescans;
      std::map<int, const RigidChange*> change_of;
      for (const RigidChange& change : rescan.rigid) change_of[change.instance_reference] = &change;
      const std::set<int> gone(rescan.removed.begin(), rescan.removed.end());
      const std::set<int> deformed(rescan.nonrigid.begin(), rescan.nonrigid.end());
      for (const RigidChange& change : rescan.rigid) {
        const Key key{rescan.id, change.instance_reference};
        annotated.insert(key);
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
        const auto centre = centers.find({scene.reference, change.instance_reference});
        if (centre == centers.end()) {
          if (missing_centres.size() < 5) {
            missing_centres.push_back(scene.reference + " instance " +
                                      std::to_string(change.instance_reference));
          }
          ++missing_centre_count;
          continue;
        }
        const auto prediction = predicted.find(key);
        if (prediction != predicted.end()) {
          std::vector<Eigen::Matrix4d> truths = {change.rescan_from_reference};
          std::vector<int> truth_instances = {change.instance_reference};
          for (const auto& [twin, twin_from_instance] :
               LookAlikesOf(scene, change.instance_reference)) {
            if (const auto twin_change = change_of.find(twin); twin_change != change_of.end()) {
              truths.push_back(twin_change->second->rescan_from_reference * twin_from_instance);
            } else if (!gone.contains(twin) && !deformed.contains(twin)) {
              truths.push_back(twin_from_instance);
            } else {
              continue;
            }
            truth_instances.push_back(twin);
          }
          const ObjectPoseError error =
              SymmetryAwareObjectError(prediction->second->rescan_from_reference, truths,
                                       centre->second, change.symmetry, options.error);
          result.predicted = true;
          result.rotation_deg = error.rotation_deg;
          result.translation_m = error.translation_m;
          result.matched_instance = truth_instances[error.truth_index];
          ++evaluation.matched_predictions;
          if (error.truth_index != 0) ++evaluation.look_alike_matches;
        } else if (non_finite.contains(key)) {
          ++evaluation.not_predicted_non_finite;
        }
        evaluation.instances.push_back(std::move(result));
      }
    }
  }
  if (missing_centre_count > 0) {
    std::string examples;
    for (const std::string& m : missing_centres) examples += (examples.empty() ? "" : ", ") + m;
    return Error{std::to_string(missing_centre_count) +
                 " annotated instance(s) have no centre (e.g. " + examples +
                 "): pass --centers FILE or --data ROOT with the reference scans' labels.ply"};
  }
  if (evaluation.instances.empty()) {
    return Error{"the annotations hold no rigid change to evaluate" +
                 (options.scene_type ? " in scenes of type \"" + *options.scene_type + "\""
                                     : std::string())};
  }
  for (const ObjectPrediction& p : predictions.records) {
    if (annotated.contains({p.rescan, p.instance})) continue;
    if (evaluation.unknown_examples.size() < options.max_unknown_examples) {
      evaluation.unknown_examples.push_back(p.rescan + " " + std::to_string(p.instance) + " (" +
                                            p.where + ")");
    }
    ++evaluation.unknown_predictions;
  }
  if (evaluation.matched_predictions == 0) {
    return Error{
        predictions.name + ": no prediction matches an annotated (rescan, instance) pair (" +
        std::to_string(predictions.records.size()) + " usable predictions, " +
        std::to_string(evaluation.unknown_predictions) + " unknown" +
        (evaluation.unknown_examples.empty() ? std::string()
                                             : ", e.g. " + evaluation.unknown_examples.front()) +
        ")"};
  }

  std::vector<const ObjectInstanceResult*> all;
  std::map<std::string, std::vector<const ObjectInstanceResult*>> by_category;
  for (const ObjectInstanceResult& r : evaluation.instances) {
    all.push_back(&r);
    by_category[r.category].push_back(&r);
  }
  evaluation.overall = MakeRow("all", all, options.thresholds);
  std::vector<std::string> order = categories.order;
  if (std::find(order.begin(), order.end(), kOtherCategory) == order.end()) {
    order.emplace_back(kOtherCategory);
  }
  for (const std::string& category : order) {
    const auto it = by_category.find(category);
    if (it == by_category.end()) continue;
    evaluation.categories.push_back(MakeRow(category, it->second, options.thresholds));
  }
  return evaluation;
}

}  // namespace rio10
