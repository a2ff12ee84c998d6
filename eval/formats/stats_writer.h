// Writer of stats.txt (docs/METRICS.md), resumable: the reader is eval/formats/stats_table.h.
//   frame	NSSD	NCCOEFF	SemanticChange	GeometricChange	VoL	Context	PoseNovelity
//   seq02_02/frame-000000	0.123	0.81	0.05	11.319	40.5	3.2	120.0
// Values as Python's str(round(x, 3)) (eval/formats/python_round.h), tab separated, '\n' line ends.
//
// Crash safety: OUT itself is only ever written whole (temporary file + rename), with the rows
// sorted by frame. Work in progress goes to OUT.partial: whole lines appended with one write()
// and an fsync per batch. A run that dies leaves OUT untouched and OUT.partial with complete
// rows plus at most one torn last line (no '\n'); the next Open() drops that line, keeps the
// rest, and the finished frames are skipped. Finish() writes OUT and removes OUT.partial.
// One process per OUT at a time (not locked).
//
// A preamble ('#' lines above the header, the header of a shard file of `rio10 stats --shard`,
// eval/formats/stats_shard_file.h) is written first in OUT.partial and OUT; an existing file
// must start with the same preamble, so a resumed run never mixes rows of other inputs.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "eval/formats/frame_id.h"
#include "metrics/base/expected.h"
#include "metrics/challenge_filters.h"

namespace rio10 {

// "frame\tNSSD\t...\tPoseNovelity\n".
std::string StatsHeaderLine();
// One row with its '\n'.
std::string FormatStatsRow(const FrameId& frame, const ChangeStats& stats);

// The leading '#' lines of a stats file, each with its '\n' (empty for a plain stats.txt).
std::string_view StatsPreamble(std::string_view contents);
// The rows of a stats file after its preamble, validated as stats.txt (messages name the file
// and its own line numbers): frame -> the row as written, separators made single tabs, '\n'.
Expected<std::map<FrameId, std::string>> ReadStatsRowLines(std::string_view contents,
                                                           const std::string& name);
// A whole stats file: the preamble, the header, the rows sorted by frame.
std::string StatsFileText(std::string_view preamble,
                          const std::map<FrameId, std::string>& row_lines);

class StatsWriter {
 public:
  // Resumes from OUT.partial if it exists (dropping a torn last line, reported in
  // repaired_torn_line()), else starts from the rows of OUT if it exists, else from nothing.
  // Fails when an existing file does not parse as stats.txt (message names file and line) or
  // cannot be read or written, or starts with another preamble than `preamble`.
  static Expected<StatsWriter> Open(const std::filesystem::path& out_path,
                                    std::string preamble = {});

  bool HasFrame(const FrameId& frame) const { return rows_.count(frame) != 0; }
  std::size_t size() const { return rows_.size(); }
  bool repaired_torn_line() const { return repaired_torn_line_; }
  const std::filesystem::path& partial_path() const { return partial_path_; }

  // Appends whole rows to OUT.partial (one write, then fsync). A frame already present is an
  // error (the caller skips finished frames).
  Status Append(const std::vector<std::pair<FrameId, ChangeStats>>& rows);
  // Writes OUT atomically (header + every row sorted by frame) and removes OUT.partial.
  Status Finish();

 private:
  std::filesystem::path out_path_;
  std::filesystem::path partial_path_;
  std::string preamble_;
  std::map<FrameId, std::string> rows_;  // frame -> its line with '\n'
  bool repaired_torn_line_ = false;
};

}  // namespace rio10
