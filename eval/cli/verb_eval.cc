// `rio10 eval`: scores a prediction file against a split (eval/scoring/evaluate.h; the metrics
// are in docs/METRICS.md).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "eval/cli/eval_input_options.h"
#include "eval/cli/verbs.h"
#include "eval/cli_grammar/cli_grammar.h"
#include "eval/scoring/evaluate_pose_file.h"

namespace rio10 {
namespace {

struct EvalArguments {
  EvalInputArguments inputs;
  std::string prediction, out;
  bool json = false;
};

void AddEvalOptions(CLI::App& app, EvalArguments& args, EvaluateOptions& options) {
  AddEvalInputOptions(app, args.inputs, options);
  cli::AddJson(app, args.json, "DIR/summary.json (schemas/summary.schema.json)");
  app.add_option("--out", args.out, "output folder DIR (created)")->required();
  cli::AddPoseFile(app, args.prediction, "the prediction pose file (.gz accepted)")
      ->check(CLI::ExistingFile);
}

}  // namespace

int RunEval(int argc, char** argv) {
  CLI::App app{
      "Score camera re-localization predictions against a RIO10 split (docs/METRICS.md): "
      "per-frame dt, dr and DCRE (DIR/errors.txt), the summary table of thesis Tbl. 8.1 "
      "(DIR/summary.txt, DIR/summary.json), and DIR/report.html with the cumulative curves, "
      "per-filter bars and change-correlation curves. Exit code 0: written, 1: an input is "
      "unusable (a data error names the file), 2: bad arguments (also a file that does not "
      "exist).",
      "rio10 eval"};
  EvalArguments args;
  EvaluateOptions options;
  AddEvalOptions(app, args, options);
  if (const std::optional<int> exit_code = cli::Parse(app, argc, argv)) return *exit_code;
  PoseFileOptions parse_options;
  ApplyEvalInputArguments(args.inputs, parse_options, options);
  auto dataset = Dataset::Open(args.inputs.root);
  auto result = dataset ? EvaluatePoseFileToFolder(*dataset, args.prediction, parse_options,
                                                   options, args.out)
                        : Expected<EvaluationResult>(dataset.error());
  if (!result) {
    std::fprintf(stderr, "rio10 eval: %s\n", result.message().c_str());
    return cli::kExitFailed;
  }
  if (args.json) return cli::PrintResultFile("eval", args.out + "/summary.json");
  if (!options.quiet) {
    std::fputs(result->summary_text.c_str(), stdout);
    std::printf("\nwrote %s/{errors.txt,summary.json,summary.txt,report.html}\n", args.out.c_str());
  }
  return cli::kExitOk;
}

}  // namespace rio10
