// `rio10 baseline`: baseline re-localizers writing a prediction pose file
// (eval/baselines/baseline_run.h).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>

#include "eval/baselines/baseline_run.h"
#include "eval/cli/verbs.h"
#include "eval/cli_grammar/cli_grammar.h"
#include "eval/dataset/dataset.h"
#include "eval/formats/pose_file.h"

namespace rio10 {

int RunBaseline(int argc, char** argv) {
  CLI::App app{
      "Baseline camera re-localizers on a RIO10-layout dataset (e.g. from `rio10 synth`): "
      "'retrieval' takes the pose of the most similar training image (tiny-image descriptor), "
      "or the weighted average of the --top-k most similar, with the best cosine similarity as "
      "the confidence column; 'pnp' matches ORB features to 3D "
      "points of the top retrieved training frames (their depth and pose) and solves PnP with "
      "RANSAC, leaving out frames where it fails. Writes a pose file (docs/FORMATS.md#pose-files).",
      "rio10 baseline"};
  std::string method = "retrieval", data, split, out;
  BaselineOptions options;
  const std::map<std::string, BaselineMethod> methods{{"retrieval", BaselineMethod::kRetrieval},
                                                      {"pnp", BaselineMethod::kPnp}};
  app.add_option("--method", method, "retrieval or pnp")
      ->check(CLI::IsMember({"retrieval", "pnp"}))
      ->capture_default_str();
  app.add_option("--data", data, "dataset root (RIO10 layout)")->required();
  cli::AddSplit(app, split, {"val", "test"}, "the split whose query frames are localized");
  app.add_option("--out", out, "prediction pose file to write")->required();
  app.add_option("--top-k", options.top_k,
                 "retrieval: average the poses of the K most similar training frames")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--pnp-frames", options.pnp.retrieved_frames,
                 "pnp: training frames matched per query")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--min-inliers", options.pnp.min_inliers,
                 "pnp: fewer RANSAC inliers = no prediction")
      ->check(CLI::Range(4, 100000))
      ->capture_default_str();
  cli::AddQuiet(app, options.quiet);
  if (const std::optional<int> exit_code = cli::Parse(app, argc, argv)) return *exit_code;
  options.method = methods.at(method);
  options.split = *ParseSplit(split);
  auto dataset = Dataset::Open(data);
  if (!dataset) {
    std::fprintf(stderr, "rio10 baseline: %s\n", dataset.message().c_str());
    return cli::DatasetOpenExitCode(data);
  }
  auto result = LocalizeSplit(*dataset, options);
  if (!result) {
    std::fprintf(stderr, "rio10 baseline: %s\n", result.message().c_str());
    return cli::kExitFailed;
  }
  if (Status s = WritePoseFile(out, result->predictions); !s) {
    std::fprintf(stderr, "rio10 baseline: %s\n", s.message().c_str());
    return cli::kExitFailed;
  }
  if (options.quiet) return cli::kExitOk;
  std::printf("%s: %zu of %zu %s frames predicted -> %s\n", method.c_str(),
              result->predictions.size(), result->queries, split.c_str(), out.c_str());
  return 0;
}

}  // namespace rio10
