// The Scorer of the leaderboard: parses a stored upload and runs eval/scoring/evaluate.h against
// the dataset and the hidden ground truth (docs/FORMATS.md). The stored errors text is errors.txt
// byte for byte (eval/formats/errors_file.h); test per-frame errors are dropped here and never
// stored; test summaries are public releases (eval/scoring/public_release.h: no statistic over
// fewer than 100 frames, bucketed precision/recall); failure messages of test jobs never quote
// the hidden files.
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

#include "eval/scoring/evaluate.h"
#include "metrics/base/expected.h"
#include "server/worker_pool.h"

namespace rio10 {

struct ScoringConfig {
  std::filesystem::path data_root;
  std::filesystem::path hidden_gt_dir;  // test_gt.txt, optional val_gt.txt and stats.txt
  // Depth stores (`rio10 pack-depth`) a split is scored from instead of its PNGs.
  std::optional<std::filesystem::path> val_depth_store;
  std::optional<std::filesystem::path> test_depth_store;
  PublicRelease test_release;  // what a test summary may publish (tests use small worlds)
  bool quiet = false;          // no log of the full failure messages on stderr
};

// Sorts the `--depth-store` files into `val` and `test` by the split each holds. Errors name
// the file: not a depth store, a store of the train split, two stores of one split.
Status SortDepthStoresBySplit(const std::vector<std::filesystem::path>& files,
                              std::optional<std::filesystem::path>& val,
                              std::optional<std::filesystem::path>& test);

// Opens the dataset once; the returned Scorer is thread-safe. It scores in the calling thread's
// task arena (the worker pool's, of WorkerPoolOptions::score_threads threads).
Expected<Scorer> MakeEvaluationScorer(const ScoringConfig& config);

}  // namespace rio10
