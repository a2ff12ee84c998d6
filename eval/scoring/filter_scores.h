// `rio10 filters` as one library call (docs/METRICS.md, thesis Tbl. 8.3 / 8.4): the challenge
// filters over the rows of a stats.txt, with e_f(0.15) of each when an errors file is given
// (frames without an errors line count as failures), as a table or JSON.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eval/dataset/benchmark.h"
#include "metrics/base/expected.h"
#include "metrics/challenge_filters.h"

namespace rio10 {

struct FilterScoring {
  std::vector<FilterScore> scores;  // the nine filters
  std::size_t frames = 0;           // stats.txt rows counted
  bool with_errors = false;         // e_f(0.15) computed
  // Without a split asked for: the split of the errors file's frames when they are of one
  // (the official stats.txt holds val and test rows; val errors must not fail every test row).
  std::optional<Split> inferred_split;
  // Errors lines with DCRE -1 (not measured by the official evaluator) in the rows scored:
  // failures, never DCRE < 0.15.
  std::size_t unmeasured_frames = 0;
};

// `split`: only rows of that split of the official benchmark; `errors` may be empty.
Expected<FilterScoring> ScoreFiltersOfFiles(const std::filesystem::path& stats,
                                            const std::filesystem::path& errors,
                                            std::optional<Split> split);

// `filter frames [e_f(0.15)]` lines and the row count.
std::string FormatFilterTable(const FilterScoring& scoring);
// [{"name", "frames"[, "e_f_0.15"]}, ...]
nlohmann::json FilterScoresJson(const FilterScoring& scoring);

}  // namespace rio10
