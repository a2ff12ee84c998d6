// The baseline re-localizers of `rio10 baseline` (docs/SYNTHETIC.md "Baselines") over one
// split of a dataset: image retrieval (top-1 pose, or the weighted average of the top-k poses)
// and ORB + PnP + RANSAC. Reads training frames (colour, depth, pose.txt) and the query
// frames' colour images; no ground truth of the queries is used.
#pragma once

#include <vector>

#include "eval/baselines/baseline_pnp.h"
#include "eval/dataset/benchmark.h"
#include "eval/dataset/dataset.h"
#include "eval/formats/pose_file.h"
#include "metrics/base/expected.h"

namespace rio10 {

enum class BaselineMethod { kRetrieval, kPnp };

struct BaselineOptions {
  BaselineMethod method = BaselineMethod::kRetrieval;
  Split split = Split::kVal;
  int top_k = 1;  // retrieval: average the poses of the k most similar training frames
  PnpOptions pnp;
  bool quiet = true;
};

struct BaselineResult {
  std::vector<PoseRecord> predictions;  // in frame order; frames without a pose are left out
  std::size_t queries = 0;
};

Expected<BaselineResult> LocalizeSplit(const Dataset& dataset, const BaselineOptions& options);

}  // namespace rio10
