// A shard file of `rio10 stats --shard K/N` (docs/FORMATS.md#stats-shard-files): a stats.txt
// whose rows are one slice of the selection's frames, below '#' header lines that name the
// slice and the inputs it was computed from:
//   # rio10 stats shard: 0/3
//   # frames: 0 7 of 21
//   # first-frame: seq01_02/frame-000000
//   # last-frame: seq01_02/frame-000006
//   # selection: seq01_02 seq01_03
//   # frame-list: xxh3 5d0c... (21 frames)
//   # data: xxh3 91aa... (names and sizes of 64 files)
//   # ground-truth: xxh3 07f3... (1234 bytes)
//   # fingerprint: 3e2b...
//   frame	NSSD	NCCOEFF	...
// `frames: B E of T` is the index range [B, E) in the selection's frame order (T frames in
// all); the input lines (selection ... ground-truth) are what the fingerprint digests. The
// rows are written and read by eval/formats/stats_writer.h (the same bytes as stats.txt).
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "eval/formats/frame_id.h"
#include "metrics/base/expected.h"

namespace rio10 {

struct StatsShardHeader {
  int index = 0;  // K, 0-based
  int count = 1;  // N
  std::size_t begin = 0, end = 0, total = 0;
  std::string first_frame, last_frame;  // "-" for an empty shard
  // The inputs in file order: selection, frame-list, data, ground-truth.
  std::vector<std::pair<std::string, std::string>> inputs;
  std::string fingerprint;
};

// The '#' lines, each with its '\n'.
std::string FormatStatsShardHeader(const StatsShardHeader& header);
// Parses the preamble of a shard file (eval/formats/stats_writer.h StatsPreamble); errors name
// `name`, the line and what is wrong or missing.
Expected<StatsShardHeader> ParseStatsShardHeader(std::string_view preamble, std::string_view name);

struct StatsShardFile {
  std::filesystem::path path;
  StatsShardHeader header;
  std::map<FrameId, std::string> rows;  // frame -> its row as written, with '\n'
};

// A whole shard file: its header and rows (a plain stats.txt is refused: no shard header).
Expected<StatsShardFile> ReadStatsShardFile(const std::filesystem::path& path);

}  // namespace rio10
