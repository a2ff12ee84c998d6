// Reader for stats.txt (docs/METRICS.md): the per-frame scene-change and difficulty statistics
// the challenge filters and change correlation of `rio10 eval` / `rio10 filters` use.
//   frame	NSSD	NCCOEFF	SemanticChange	GeometricChange	VoL	Context	PoseNovelity
//   seq02_02/frame-000000	0.123	0.81	0.05	11.319	40.5	3.2	120.0
// Columns separated by tabs (any run of spaces/tabs accepted); the header must name exactly
// these columns in this order. The writer lives with the statistics (eval/stats_*).
#pragma once

#include <filesystem>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "eval/formats/frame_id.h"
#include "metrics/base/expected.h"
#include "metrics/challenge_filters.h"

namespace rio10 {

struct StatsRow {
  FrameId frame;
  ChangeStats stats;
  int line = 0;  // 1-based
};

struct StatsTable {
  std::string name;                                // file name for messages
  std::vector<StatsRow> rows;                      // file order
  std::unordered_map<FrameId, std::size_t> index;  // frame -> row
  const ChangeStats* Find(const FrameId& frame) const {
    const auto it = index.find(frame);
    return it == index.end() ? nullptr : &rows[it->second].stats;
  }
};

// The exact header line (tab separated).
std::string_view StatsHeader();

// Errors name the file, line and offending text: wrong header, wrong column count, bad frame
// id, unparsable number, a frame twice. Numbers as Python prints them, including "nan"/"inf"
// (a NaN statistic fails every filter condition).
Expected<StatsTable> ParseStatsTable(std::string_view contents, std::string_view name);
Expected<StatsTable> ReadStatsTable(const std::filesystem::path& path);

}  // namespace rio10
