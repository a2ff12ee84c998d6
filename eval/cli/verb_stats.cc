// `rio10 stats`: regenerates stats.txt (docs/METRICS.md) for validation/test sequences of a
// dataset; resumable (eval/stats/stats_pipeline.h, eval/formats/stats_writer.h). With
// --shard K/N one slice of the frames, with --merge the slices combined
// (eval/stats/stats_shards.h).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "eval/cli/verbs.h"
#include "eval/cli_grammar/cli_grammar.h"
#include "eval/stats/stats_pipeline.h"
#include "eval/stats/stats_shards.h"

namespace rio10 {

namespace {

int RunMerge(const StatsMergeOptions& merge, bool quiet) {
  const auto summary = MergeStatsShards(merge);
  if (!summary) {
    std::fprintf(stderr, "rio10 stats: %s\n", summary.message().c_str());
    return cli::kExitFailed;
  }
  if (!quiet) {
    std::fprintf(stderr, "rio10 stats: merged %zu of %zu shards, %zu of %zu frames -> %s\n",
                 summary->shards, summary->count, summary->frames, summary->total_frames,
                 merge.out_path.string().c_str());
  }
  return cli::kExitOk;
}

void PrintSummary(const StatsSummary& summary, const std::string& out) {
  std::fprintf(stderr,
               "rio10 stats: %zu frames (%zu computed, %zu already done) in %.1f s -> %s%s\n",
               summary.frames, summary.computed, summary.skipped, summary.seconds, out.c_str(),
               summary.repaired_torn_line ? " (dropped a torn last line of the partial file)" : "");
}

}  // namespace

int RunStats(int argc, char** argv) {
  CLI::App app{
      "Regenerate stats.txt (docs/METRICS.md): per query frame NSSD, NCCOEFF, SemanticChange, "
      "GeometricChange (renders of the scan's own mesh against the scene's reference mesh from "
      "the frame's pose), VoL (real colour image), Context (convex hull volume of the rendered "
      "depth) and PoseNovelity (smallest mean pixel displacement to any training pose, exact). "
      "Resumable: a rerun skips the frames already in OUT (or OUT.partial, the work in progress "
      "of a run that stopped) and OUT is only ever written whole. On a cluster (docs/CLUSTER.md): "
      "--shard K/N computes one slice of the frames, --merge combines the slices into OUT.",
      "rio10 stats"};
  StatsOptions options;
  std::string ground_truth, shard_text;
  StatsMergeOptions merge;
  auto* data = app.add_option("--data", options.data_root,
                              "dataset ROOT (seqXX/seqXX_YY frames, models/seqXX_YY meshes with "
                              "labels.ply); required unless --merge")
                   ->check(CLI::ExistingDirectory);
  auto* split = app.add_option("--split", options.selection,
                               "what to compute: val, test, train, and/or sequence ids seqXX_YY "
                               "(several allowed); required unless --merge")
                    ->expected(1, -1);
  app.add_option("--out", options.out_path,
                 "output stats.txt (existing rows are kept); with --shard the shard file is "
                 "written beside it, with --merge it is the merged file (replaced)")
      ->required();
  auto* truth = app.add_option("--ground-truth", ground_truth,
                               "pose file (docs/FORMATS.md#pose-files, camera-to-world) with the "
                               "query poses, for test sequences whose pose.txt files are hidden; "
                               "frames it lacks use pose.txt")
                    ->check(CLI::ExistingFile);
  auto* shard = app.add_option(
      "--shard", shard_text,
      "compute only shard K of N (K = 0..N-1, as SLURM_ARRAY_TASK_ID of --array=0-N-1 or "
      "JOB_COMPLETION_INDEX): a contiguous slice of the selection's frames in benchmark order, "
      "balanced by frame count, the same on every rerun; written to OUT's sibling "
      "STEM.shard-K-of-N.EXT (stats.shard-0-of-8.txt) with a '#' header naming the slice and a "
      "fingerprint of the inputs (docs/FORMATS.md#stats-shard-files)");
  auto* jobs = cli::AddJobs(app, options.jobs);
  auto* merge_option =
      app.add_option("--merge", merge.shard_paths,
                     "combine these shard files (any order) into OUT, byte for byte what one run "
                     "writes; refuses files of other inputs or another N, overlaps and missing "
                     "shards")
          ->expected(1, -1)
          ->check(CLI::ExistingFile);
  merge_option->excludes(data)->excludes(split)->excludes(truth)->excludes(shard)->excludes(jobs);
  app.add_flag("--allow-gaps", merge.allow_gaps,
               "with --merge: write OUT although shards are missing (their frames get no row)")
      ->needs(merge_option);
  cli::AddQuiet(app, options.quiet);
  if (const std::optional<int> exit_code = cli::Parse(app, argc, argv)) return *exit_code;
  if (!merge.shard_paths.empty()) {
    merge.out_path = options.out_path;
    return RunMerge(merge, options.quiet);
  }
  if (options.data_root.empty() || options.selection.empty()) {
    std::fprintf(stderr, "rio10 stats: %s is required (or --merge SHARD... --out OUT)\n",
                 options.data_root.empty() ? "--data ROOT" : "--split");
    return cli::kExitUsage;
  }
  if (!ground_truth.empty()) options.ground_truth = ground_truth;
  if (!shard_text.empty()) {
    const auto parsed = ParseStatsShard(shard_text);
    if (!parsed) {
      std::fprintf(stderr, "rio10 stats: %s\n", parsed.message().c_str());
      return cli::kExitUsage;
    }
    const auto summary = ComputeStatsShard(options, *parsed);
    if (!summary) {
      std::fprintf(stderr, "rio10 stats: %s\n", summary.message().c_str());
      return cli::kExitFailed;
    }
    if (!options.quiet) {
      std::fprintf(stderr, "rio10 stats: shard %d/%d: frames [%zu, %zu) of %zu\n", parsed->index,
                   parsed->count, summary->range.begin, summary->range.end, summary->total_frames);
      PrintSummary(summary->stats, summary->shard_path.string());
    }
    return cli::kExitOk;
  }
  const auto summary = ComputeStatsFile(options);
  if (!summary) {
    std::fprintf(stderr, "rio10 stats: %s\n", summary.message().c_str());
    return cli::kExitFailed;
  }
  if (!options.quiet) PrintSummary(*summary, options.out_path.string());
  return cli::kExitOk;
}

}  // namespace rio10
