#include "eval/baselines/baseline_run.h"

#include <tbb/parallel_for.h>

#include <map>
#include <optional>
#include <string>

#include "metrics/base/progress.h"

namespace rio10 {
namespace {

// The first non-empty message of per-item errors (filled in parallel), in item order.
Status FirstError(const std::vector<std::string>& errors) {
  for (const std::string& e : errors) {
    if (!e.empty()) return Error{e};
  }
  return OkStatus();
}

// Structure-based: features of every training frame, lifted to 3D.
Expected<std::vector<PnpFrameFeatures>> TrainingFeatures(const Dataset& dataset,
                                                         const RetrievalIndex& index,
                                                         const BaselineOptions& options) {
  std::vector<PnpFrameFeatures> features(index.entries.size());
  std::vector<std::string> errors(features.size());
  Progress progress("training features", features.size(), options.quiet);
  tbb::parallel_for(std::size_t{0}, features.size(), [&](std::size_t i) {
    const RetrievalIndex::Entry& e = index.entries[i];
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
  if (auto s = FirstError(errors); !s) return s.error();
  return features;
}

// One query's outcome: no pose when the scene has no training frame (or on error).
struct QueryPrediction {
  std::optional<Pose> pose;
  std::optional<double> confidence;  // retrieval only
  std::string error;
};

// The similarity-weighted average of the retrieved training poses.
QueryPrediction RetrievalPrediction(const RetrievalIndex& index,
                                    const std::vector<RetrievalMatch>& nearest) {
  std::vector<Pose> candidates;
  std::vector<double> weights;
  for (const RetrievalMatch& m : nearest) {
    candidates.push_back(index.entries[m.entry].world_from_cam);
    weights.push_back(std::max(m.similarity, 0.0) + 1e-6);
  }
  QueryPrediction out;
  out.pose = nearest.size() == 1 ? candidates.front() : AveragePoses(candidates, weights);
  // The best match's cosine similarity ranks the predictions (precision/recall curve).
  out.confidence = std::max(nearest.front().similarity, 0.0);
  return out;
}

QueryPrediction LocalizeQuery(const Dataset& dataset, const RetrievalIndex& index,
                              const std::vector<PnpFrameFeatures>& features,
                              const BaselineOptions& options, const FrameId& frame) {
  QueryPrediction out;
  auto color = ReadColorImage(dataset.ColorPath(frame));
  if (!color) {
    out.error = color.message();
    return out;
  }
  const int k =
      options.method == BaselineMethod::kPnp ? options.pnp.retrieved_frames : options.top_k;
  const std::vector<RetrievalMatch> nearest =
      NearestTrainingFrames(index, frame.sequence.scene, TinyImageDescriptor(*color), k);
  if (nearest.empty()) return out;  // no training frame for this scene: no prediction
  if (options.method == BaselineMethod::kRetrieval) return RetrievalPrediction(index, nearest);
  auto intrinsics = dataset.IntrinsicsOf(frame.sequence);
  if (!intrinsics) {
    out.error = intrinsics.message();
    return out;
  }
  std::vector<const PnpFrameFeatures*> training;
  for (const RetrievalMatch& m : nearest) training.push_back(&features[m.entry]);
  out.pose = LocalizePnp(*color, *intrinsics, training, options.pnp);
  return out;
}

}  // namespace

Expected<BaselineResult> LocalizeSplit(const Dataset& dataset, const BaselineOptions& options) {
  if (options.top_k < 1) return Error{"baseline: --top-k must be >= 1"};
  if (options.split == Split::kTrain) return Error{"baseline: the split must be val or test"};
  auto queries = dataset.ListFrames(options.split);
  if (!queries) return queries.error();
  auto index = BuildRetrievalIndex(dataset, options.quiet);
  if (!index) return index.error();
  std::vector<PnpFrameFeatures> features;
  if (options.method == BaselineMethod::kPnp) {
    auto extracted = TrainingFeatures(dataset, *index, options);
    if (!extracted) return extracted.error();
    features = std::move(*extracted);
  }

  std::vector<QueryPrediction> predictions(queries->size());
  Progress progress(
      std::string(options.method == BaselineMethod::kPnp ? "pnp" : "retrieval") + " queries",
      queries->size(), options.quiet);
  tbb::parallel_for(std::size_t{0}, queries->size(), [&](std::size_t q) {
    predictions[q] = LocalizeQuery(dataset, *index, features, options, (*queries)[q]);
    progress.Advance();
  });
  progress.Finish();
  std::vector<std::string> errors;
  for (QueryPrediction& p : predictions) errors.push_back(std::move(p.error));
  if (auto s = FirstError(errors); !s) return s.error();
  BaselineResult result;
  result.queries = queries->size();
  for (std::size_t q = 0; q < predictions.size(); ++q) {
    if (!predictions[q].pose) continue;
    PoseRecord r;
    r.frame = (*queries)[q];
    r.world_from_cam = *predictions[q].pose;
    r.confidence = predictions[q].confidence;
    result.predictions.push_back(r);
  }
  return result;
}

}  // namespace rio10
