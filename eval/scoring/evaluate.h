// Camera re-localization scoring of one prediction file against a split (docs/METRICS.md):
// per-frame dt, dr, DCRE; the summary table; curves; per-scene/sequence tables; confidence
// curves; challenge filters and change correlation when stats are given.
// The same function serves `rio10 eval` and the leaderboard workers.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "eval/dataset/benchmark.h"
#include "eval/dataset/dataset.h"
#include "eval/formats/convention_checks.h"
#include "eval/formats/errors_file.h"
#include "eval/formats/pose_file.h"
#include "eval/scoring/object_aligned_failures.h"
#include "eval/scoring/public_release.h"
#include "metrics/base/expected.h"

namespace rio10 {

struct EvaluateOptions {
  Split split = Split::kVal;
  // Ground truth from a pose file (e.g. the official GT_RIO10.txt, or the hidden test poses);
  // without it from the per-frame pose.txt files of the dataset.
  std::optional<std::filesystem::path> ground_truth_file;
  std::optional<std::filesystem::path> intrinsics_file;  // default: the dataset's / official
  std::optional<std::filesystem::path> stats_file;       // stats.txt: enables filters
  std::optional<std::filesystem::path> depth_store;      // from `rio10 pack-depth`
  bool behind_camera_counts_as_failure = false;          // off = the official arithmetic
  int threads = 0;                                       // 0 = all cores
  bool quiet = true;                                     // no progress line
  // Score in the calling thread's task arena (its concurrency and observers: the leaderboard
  // workers' arena, whose every thread runs at the scoring priority) instead of a new one of
  // `threads`.
  bool in_callers_arena = false;
  int curve_samples = 251;  // points of each cumulative curve (x = 0 .. max, inclusive)
  // Set by the leaderboard for test jobs: the summary withholds what could reveal a frame's
  // outcome (public_release.h). nullopt: full resolution, every point (`rio10 eval`).
  std::optional<PublicRelease> release;
  // Also score the predictions refined over sequences of these lengths (summary.json
  // `sequences`, eval/scoring/sequence_scores.h); empty: not.
  std::vector<int> sequence_lengths;
  // 3RScan.json with the moved objects, for the object-aligned failures (docs/METRICS.md);
  // default ROOT/3RScan.json.
  std::optional<std::filesystem::path> annotations_file;
  // Renders the instance images semantics/ lacks (e.g. RenderInstancesFromLabelsPly of
  // object_aligned_labels_render.h, set by the leaderboard and the Python module); empty: such
  // frames make the object-aligned figure not available (`rio10 eval` links no renderer).
  InstanceImageRenderer instance_renderer;
};

struct EvaluationResult {
  std::vector<FrameErrors> errors;  // one per predicted ground-truth frame, ground-truth order
  nlohmann::json summary;           // the content of summary.json (schemas/summary.schema.json)
  std::string summary_text;         // the content of summary.txt
  // The convention hints (inverted poses, quaternion order) on the scored frames, also in
  // summary["warnings"]; without numbers when options.release is set. Scoring goes on.
  std::vector<ConventionWarning> warnings;
};

// Ground truth: the split's frames (per-frame pose.txt, or the records of
// options.ground_truth_file whose sequence belongs to the split), in benchmark order.
// Predictions must be usable (PoseFile::usable()); records of frames outside the split are
// ignored and counted, non-finite ones count as not predicted. Errors (each naming the file):
// ground truth unreadable, no prediction matching the split, a predicted frame whose depth map
// is missing, unreadable or has no valid pixel (never scored), a depth store of another split or
// lacking the frame. Depth maps are read only for predicted frames.
Expected<EvaluationResult> Evaluate(const Dataset& dataset, const PoseFile& predictions,
                                    const EvaluateOptions& options);

// Several prediction files against the split at once (`rio10 compare`): result k equals
// Evaluate(dataset, *files[k], options) exactly, but the ground truth, stats and intrinsics are
// loaded once and each frame's depth map is read once for every file that predicts it. Fails
// with the first error of any file (the files are checked before any pixel work).
Expected<std::vector<EvaluationResult>> EvaluateEach(const Dataset& dataset,
                                                     const std::vector<const PoseFile*>& files,
                                                     const EvaluateOptions& options);

// Writes DIR/errors.txt, DIR/summary.json, DIR/summary.txt and DIR/report.html atomically
// (creating DIR).
Status WriteEvaluationOutputs(const EvaluationResult& result, const std::filesystem::path& out_dir);

}  // namespace rio10
