#include "eval/baselines/baseline_run.h"

#include <tbb/parallel_for.h>

#include <map>
#include <optional>
#include <string>

#include "metrics/base/progress.h"

namespace rio10 {

Expected<BaselineResult> LocalizeSplit(const Dataset& dataset, const BaselineOptions& options) {
  if (options.top_k < 1) return Error{"baseline: --top-k must be >= 1"};
  if (options.split == Split::kTrain) return Error{"baseline: the split must be val or test"};
  auto queries = dataset.ListFrames(options.split);
  if (!queries) return queries.error();
  auto index = BuildRetrievalIndex(dataset, options.quiet);
  if (!index) return index.error();

  // Structure-based: features of every training frame, lifted to 3D.
  std::vector<PnpFrameFeatures> features;
  if (options.method == BaselineMethod::kPnp) {
    features.resize(index->entries.size());
    std::vector<std::string> errors(features.size());
    Progress progress("training features", features.size(), options.quiet);
    tbb::parallel_for(std::size_t{0}, features.size(), [&](std::size_t i) {
      const RetrievalIndex::Entry& e = index->entries[i];
      auto color = ReadColorImage(dataset.ColorPath(e.frame));
      auto depth = ReadDepthPng(dataset.DepthPath(e.frame));
      auto intrinsics = dataset.IntrinsicsOf(e.frame.sequence);
      if (!color)
        errors[i] = color.message();
      else if (!depth)
        errors[i] = depth.message();
      else if (!intrinsics)
        errors[i] = intrinsics.message();
      else
        features[i] =
            ExtractTrainingFeatures(*color, *depth, *intrinsics, e.world_from_cam, options.pnp);
      progress.Advance();
    });
    progress.Finish();
    for (const std::string& e : errors) {
      if (!e.empty()) return Error{e};
    }
  }

  std::vector<std::optional<Pose>> poses(queries->size());
  std::vector<std::optional<double>> confidences(queries->size());  // retrieval only
  std::vector<std::string> errors(queries->size());
  Progress progress(
      std::string(options.method == BaselineMethod::kPnp ? "pnp" : "retrieval") + " queries",
      queries->size(), options.quiet);
  tbb::parallel_for(std::size_t{0}, queries->size(), [&](std::size_t q) {
    const FrameId& frame = (*queries)[q];
    auto color = ReadColorImage(dataset.ColorPath(frame));
    if (!color) {
      errors[q] = color.message();
      progress.Advance();
      return;
    }
    const int k =
        options.method == BaselineMethod::kPnp ? options.pnp.retrieved_frames : options.top_k;
    const std::vector<RetrievalMatch> nearest =
        NearestTrainingFrames(*index, frame.sequence.scene, TinyImageDescriptor(*color), k);
    if (nearest.empty()) {
      progress.Advance();
      return;  // no training frame for this scene: no prediction
    }
    if (options.method == BaselineMethod::kRetrieval) {
      std::vector<Pose> candidates;
      std::vector<double> weights;
      for (const RetrievalMatch& m : nearest) {
        candidates.push_back(index->entries[m.entry].world_from_cam);
        weights.push_back(std::max(m.similarity, 0.0) + 1e-6);
      }
      poses[q] = nearest.size() == 1 ? candidates.front() : AveragePoses(candidates, weights);
      // The best match's cosine similarity ranks the predictions (precision/recall curve).
      confidences[q] = std::max(nearest.front().similarity, 0.0);
    } else {
      auto intrinsics = dataset.IntrinsicsOf(frame.sequence);
      if (!intrinsics) {
        errors[q] = intrinsics.message();
      } else {
        std::vector<const PnpFrameFeatures*> training;
        for (const RetrievalMatch& m : nearest) training.push_back(&features[m.entry]);
        poses[q] = LocalizePnp(*color, *intrinsics, training, options.pnp);
      }
    }
    progress.Advance();
  });
  progress.Finish();
  for (const std::string& e : errors) {
    if (!e.empty()) return Error{e};
  }
  BaselineResult result;
  result.queries = queries->size();
  for (std::size_t q = 0; q < poses.size(); ++q) {
    if (!poses[q]) continue;
    PoseRecord r;
    r.frame = (*queries)[q];
    r.world_from_cam = *poses[q];
    r.confidence = confidences[q];
    result.predictions.push_back(r);
  }
  return result;
}

}  // namespace rio10
