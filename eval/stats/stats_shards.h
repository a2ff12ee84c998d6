// `rio10 stats --shard K/N` and `--merge` (docs/CLUSTER.md): stats.txt computed by N
// independent processes (a Slurm job array, a Kubernetes Indexed Job) and combined into the
// bytes one run writes.
//
// Shard K of N (K = 0..N-1, as SLURM_ARRAY_TASK_ID of --array=0-N-1 and JOB_COMPLETION_INDEX)
// is the contiguous index range [floor(K T / N), floor((K + 1) T / N)) of the T frames of the
// selection in benchmark order (the sequences as ResolveStatsSelection lists them, each
// sequence's frames sorted): balanced by frame count (sizes differ by at most one), the same on
// every rerun and for every thread count. Its output, OUT's sibling `STEM.shard-K-of-N.EXT`, is
// a stats.txt of those rows under a '#' header (eval/formats/stats_shard_file.h) with the slice
// and a fingerprint of the inputs: the selection, the frame list, the names and sizes of every
// file in the sequence and model folders used (the query sequences and their training scans)
// with their intrinsics and training scan, and the --ground-truth file's contents. Sizes, not
// modification times: copies of the dataset on each node (rsync, cp) agree.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string_view>
#include <vector>

#include "eval/stats/stats_pipeline.h"
#include "metrics/base/expected.h"

namespace rio10 {

struct StatsShard {
  int index = 0;  // K, 0-based
  int count = 1;  // N
};

// "K/N" with N >= 1 and 0 <= K < N; the error says which part is wrong.
Expected<StatsShard> ParseStatsShard(std::string_view text);

struct FrameRange {
  std::size_t begin = 0, end = 0;  // [begin, end)
  std::size_t size() const { return end - begin; }
};
// The frames of shard K of N among `total_frames`.
FrameRange ShardFrameRange(StatsShard shard, std::size_t total_frames);

// OUT's sibling for the shard: stats.txt -> stats.shard-2-of-8.txt (no extension: appended).
std::filesystem::path StatsShardPath(const std::filesystem::path& out_path, StatsShard shard);

struct StatsShardSummary {
  StatsSummary stats;  // frames: the shard's
  std::filesystem::path shard_path;
  FrameRange range;
  std::size_t total_frames = 0;
};

// Computes one shard of `options` (out_path names the merged stats.txt; the shard writes
// StatsShardPath). Resumable like ComputeStatsFile; an existing shard file or partial file of
// other inputs is refused, naming what differs.
Expected<StatsShardSummary> ComputeStatsShard(const StatsOptions& options, StatsShard shard);

struct StatsMergeOptions {
  std::vector<std::filesystem::path> shard_paths;  // any order
  std::filesystem::path out_path;
  bool allow_gaps = false;  // write OUT although shards are missing
};

struct StatsMergeSummary {
  std::size_t shards = 0, count = 0;  // shard files read; N
  std::size_t frames = 0;             // rows written
  std::size_t total_frames = 0;       // frames of the selection
  std::vector<int> missing;           // shard indices not given (only with allow_gaps)
};

// Combines shard files into out_path (written whole, the bytes of one run over the same
// frames). Refused, naming the files: a file that is no shard file; shards of other inputs
// (fingerprints differ: the differing input is named) or of another N; a shard given twice or
// two files of one shard (overlap); rows that do not match the header's slice; missing shards
// unless allow_gaps.
Expected<StatsMergeSummary> MergeStatsShards(const StatsMergeOptions& options);

}  // namespace rio10
