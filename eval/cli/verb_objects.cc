// `rio10 objects`: object instance re-localization scores (docs/METRICS.md#object-re-localization)
// of a prediction file against 3RScan.json-style annotations: DIR/summary.json, summary.txt,
// report.html, instances.txt.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "eval/cli/verbs.h"
#include "eval/cli_grammar/cli_grammar.h"
#include "eval/scoring/object_outputs.h"

namespace rio10 {
namespace {

void AddObjectsOptions(CLI::App& app, ObjectScoringRequest& request, std::string& scene_type,
                       bool& json) {
  app.add_option("--annotations", request.annotations, "3RScan.json with the true rigid changes")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--predictions", request.predictions,
                 "predictions, text or JSON (docs/FORMATS.md, \"Object predictions\")")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--objects", request.objects,
                 "3DSSG objects.json giving the labels of the reference scans' instances "
                 "(default: ROOT/semantics/<reference>/instances.txt when --data is given)")
      ->check(CLI::ExistingFile);
  app.add_option("--centers", request.centers,
                 "instance centres, `scan_id instance_id cx cy cz` per line (reference-scan "
                 "coordinates, metres); take precedence over --data")
      ->check(CLI::ExistingFile);
  app.add_option("--data", request.data_root,
                 "dataset ROOT: centres from ROOT/models/<reference>/labels.ply (bounding-box "
                 "centre of each objectId), labels from ROOT/semantics/<reference>/instances.txt")
      ->check(CLI::ExistingDirectory);
  app.add_option("--categories", request.categories,
                 "label-to-category mapping, `label<TAB>category` per line (default: the built-in "
                 "eval/scoring/object_categories.txt)")
      ->check(CLI::ExistingFile);
  app.add_option("--type", scene_type,
                 "evaluate only scenes whose \"type\" is this (e.g. validation, test)");
  app.add_option("--max-problems", request.max_problems, "prediction-file problems to list")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}))
      ->capture_default_str();
  app.add_option("--out", request.out_dir, "output folder DIR (created)")->required();
  cli::AddQuiet(app, request.quiet);
  cli::AddJson(app, json, "DIR/summary.json");
}

}  // namespace

int RunObjects(int argc, char** argv) {
  CLI::App app{
      "Score object instance re-localization (docs/METRICS.md#object-re-localization): for every "
      "rigid change of every "
      "re-scan in 3RScan.json, the predicted transform of that reference instance is compared "
      "with the truth, symmetry-aware (k-fold or rotational about the object's vertical axis) "
      "and look-alike-aware (the ambiguity groups). Reports recall at (0.1 m, 10 deg) and "
      "(0.2 m, 20 deg), the mean errors of the recalled, per category. Missing predictions "
      "count as failures. Writes DIR/summary.json, summary.txt, report.html, instances.txt.",
      "rio10 objects"};
  ObjectScoringRequest request;
  std::string scene_type;
  bool json = false;
  AddObjectsOptions(app, request, scene_type, json);
  if (const std::optional<int> exit_code = cli::Parse(app, argc, argv)) return *exit_code;
  if (request.centers.empty() && request.data_root.empty()) {
    std::fprintf(stderr,
                 "rio10 objects: the instance centres are needed: pass --centers FILE or "
                 "--data ROOT (with models/<reference>/labels.ply)\n");
    return cli::kExitUsage;
  }
  if (!scene_type.empty()) request.options.scene_type = scene_type;
  const Expected<std::string> summary = ScoreObjectsToFolder(request);
  if (!summary) {
    std::fprintf(stderr, "rio10 objects: %s\n", summary.message().c_str());
    return cli::kExitFailed;
  }
  if (json) return cli::PrintResultFile("objects", request.out_dir / "summary.json");
  if (!request.quiet) std::printf("%s\nwrote %s\n", summary->c_str(), request.out_dir.c_str());
  return cli::kExitOk;
}

}  // namespace rio10
