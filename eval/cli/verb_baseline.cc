// `rio10 baseline`: baseline re-localizers writing a prediction pose file
// (eval/baselines/baseline_run.h).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <map>

#include "eval/baselines/baseline_run.h"
#include "eval/cli/dataset_exit_code.h"
#include "eval/cli/verbs.h"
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
  std::string method = "retrieval", data, split = "val", out;
  BaselineOptions options;
  const std::map<std::string, BaselineMethod> methods{{"retrieval", BaselineMethod::kRetrieval},
                                                      {"pnp", BaselineMethod::kPnp}};
  app.add_option("--method", method, "retrieval or pnp")
      ->check(CLI::IsMember({"retrieval", "pnp"}))
      ->capture_default_str();
  app.add_option("--data", data, "dataset root (RIO10 layout)")->required();
  app.add_option("--split", split, "val or test")
      ->check(CLI::IsMember({"val", "test"}))
      ->capture_default_str();
  app.add_option("--out", out, "prediction pose file to write")->required();
  app.add_option("--top-k", options.top_k,
                 "retrieval: average the poses of the K most similar training frames")
      ->capture_default_str();
  app.add_option("--pnp-frames", options.pnp.retrieved_frames,
                 "pnp: training frames matched per query")
      ->capture_default_str();
  app.add_option("--min-inliers", options.pnp.min_inliers,
                 "pnp: fewer RANSAC inliers = no prediction")
      ->capture_default_str();
  app.add_flag("--quiet", options.quiet, "no progress line");
  options.quiet = false;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  options.method = methods.at(method);
  options.split = *ParseSplit(split);
  if (options.top_k < 1 || options.pnp.retrieved_frames < 1 || options.pnp.min_inliers < 4) {
    std::fprintf(stderr,
                 "rio10 baseline: --top-k and --pnp-frames must be >= 1, --min-inliers >= 4\n");
    return 2;
  }
  auto dataset = Dataset::Open(data);
  if (!dataset) {
    std::fprintf(stderr, "rio10 baseline: %s\n", dataset.message().c_str());
    return DatasetOpenExitCode(data);
  }
  auto result = LocalizeSplit(*dataset, options);
  if (!result) {
    std::fprintf(stderr, "rio10 baseline: %s\n", result.message().c_str());
    return 1;
  }
  if (Status s = WritePoseFile(out, result->predictions); !s) {
    std::fprintf(stderr, "rio10 baseline: %s\n", s.message().c_str());
    return 1;
  }
  std::printf("%s: %zu of %zu %s frames predicted -> %s\n", method.c_str(),
              result->predictions.size(), result->queries, split.c_str(), out.c_str());
  return 0;
}

}  // namespace rio10
