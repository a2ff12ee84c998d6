// `rio10 stats`: regenerates stats.txt (docs/METRICS.md) for validation/test sequences of a
// dataset; resumable (eval/stats/stats_pipeline.h, eval/formats/stats_writer.h).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "eval/cli/verbs.h"
#include "eval/cli_grammar/cli_grammar.h"
#include "eval/stats/stats_pipeline.h"

namespace rio10 {

int RunStats(int argc, char** argv) {
  CLI::App app{
      "Regenerate stats.txt (docs/METRICS.md): per query frame NSSD, NCCOEFF, SemanticChange, "
      "GeometricChange (renders of the scan's own mesh against the scene's reference mesh from "
      "the frame's pose), VoL (real colour image), Context (convex hull volume of the rendered "
      "depth) and PoseNovelity (smallest mean pixel displacement to any training pose, exact). "
      "Resumable: a rerun skips the frames already in OUT (or OUT.partial, the work in progress "
      "of a run that stopped) and OUT is only ever written whole.",
      "rio10 stats"};
  StatsOptions options;
  std::string ground_truth;
  app.add_option("--data", options.data_root,
                 "dataset ROOT (seqXX/seqXX_YY frames, models/seqXX_YY meshes with labels.ply)")
      ->required()
      ->check(CLI::ExistingDirectory);
  app.add_option("--split", options.selection,
                 "what to compute: val, test, train, and/or sequence ids seqXX_YY (several "
                 "allowed)")
      ->required()
      ->expected(1, -1);
  app.add_option("--out", options.out_path, "output stats.txt (existing rows are kept)")
      ->required();
  app.add_option(
         "--ground-truth", ground_truth,
         "pose file (docs/FORMATS.md#pose-files, camera-to-world) with the query poses, for test "
         "sequences whose pose.txt files are hidden; frames it lacks use pose.txt")
      ->check(CLI::ExistingFile);
  cli::AddJobs(app, options.jobs);
  cli::AddQuiet(app, options.quiet);
  if (const std::optional<int> exit_code = cli::Parse(app, argc, argv)) return *exit_code;
  if (!ground_truth.empty()) options.ground_truth = ground_truth;
  const auto summary = ComputeStatsFile(options);
  if (!summary) {
    std::fprintf(stderr, "rio10 stats: %s\n", summary.message().c_str());
    return 1;
  }
  if (!options.quiet) {
    std::fprintf(
        stderr, "rio10 stats: %zu frames (%zu computed, %zu already done) in %.1f s -> %s%s\n",
        summary->frames, summary->computed, summary->skipped, summary->seconds,
        options.out_path.string().c_str(),
        summary->repaired_torn_line ? " (dropped a torn last line of the partial file)" : "");
  }
  return 0;
}

}  // namespace rio10
