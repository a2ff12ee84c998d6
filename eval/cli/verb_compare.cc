// `rio10 compare`: several methods against one split side by side (eval/scoring/compare_methods.h;
// docs/METRICS.md, "Comparing methods").
#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "eval/cli/eval_input_options.h"
#include "eval/cli/verbs.h"
#include "eval/cli_grammar/cli_grammar.h"
#include "eval/scoring/compare_methods.h"

namespace rio10 {

int RunCompare(int argc, char** argv) {
  CLI::App app{
      "Compare several camera re-localization methods on one RIO10 split (docs/METRICS.md, "
      "\"Comparing methods\"). Each PRED is a prediction pose file, a folder of them (*.txt, "
      "*.txt.gz), or the output folder of an earlier `rio10 eval` (its summary.json is reused, "
      "nothing re-scored). The files are scored together, reading each frame's depth map once; "
      "every method's figures equal its own `rio10 eval`. Writes DIR/report.html (every method "
      "overlaid), DIR/table.{tex,csv,md} (thesis Tbl. 8.1, best value per column in bold), "
      "DIR/filters.{tex,csv,md} (Tbl. 8.4, with --stats), DIR/object_aligned.{tex,csv,md} "
      "(Tbl. 8.2, the object-aligned failures), DIR/compare.json and "
      "DIR/methods/NAME/ (each method's eval outputs). Exit code 0: written, 1: an input is "
      "unusable (the message names the file and line), 2: bad arguments (also a missing PRED, "
      "a --name count that does not match the methods, two methods with one name).",
      "rio10 compare"};
  EvalInputArguments inputs;
  EvaluateOptions options;
  std::vector<std::string> preds, names;
  std::string out;
  bool json = false;
  AddEvalInputOptions(app, inputs, options);
  cli::AddJson(app, json, "DIR/compare.json (the methods compared and their sources)");
  app.add_option("--name", names,
                 "display name of a method, repeated in PRED order (one per method after "
                 "folders are expanded); default: the file stem, or the eval output's folder name")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false);  // one value per --name: the PRED after it stay positional
  app.add_option("--out", out,
                 "output folder DIR (created; an earlier compare output there is replaced)")
      ->required();
  app.add_option("PRED", preds,
                 "prediction pose files (.gz accepted), folders of them, or `rio10 eval` output "
                 "folders")
      ->required();
  if (const std::optional<int> exit_code = cli::Parse(app, argc, argv)) return *exit_code;
  PoseFileOptions parse_options;
  ApplyEvalInputArguments(inputs, parse_options, options);

  Expected<std::vector<MethodInput>> methods =
      ResolveMethodInputs(std::vector<std::filesystem::path>(preds.begin(), preds.end()), names);
  if (!methods) {
    std::fprintf(stderr, "rio10 compare: %s\n", methods.message().c_str());
    return cli::kExitUsage;
  }
  if (Status s = CheckComparisonFolder(out); !s) {
    std::fprintf(stderr, "rio10 compare: %s\n", s.message().c_str());
    return cli::kExitFailed;
  }
  auto dataset = Dataset::Open(inputs.root);
  if (!dataset) {
    std::fprintf(stderr, "rio10 compare: %s\n", dataset.message().c_str());
    return cli::DatasetOpenExitCode(inputs.root);
  }
  Expected<std::vector<ComparedMethod>> compared =
      CompareMethods(*dataset, *methods, parse_options, options, "rio10 compare");
  Status written = compared ? WriteComparison(*compared, out) : Status(compared.error());
  if (!written) {
    std::fprintf(stderr, "rio10 compare: %s\n", written.message().c_str());
    return cli::kExitFailed;
  }
  if (json) return cli::PrintResultFile("compare", out + "/compare.json");
  if (!options.quiet) {
    for (const ComparedMethod& m : *compared) {
      std::printf("%-20s %s (%s)\n", m.input.name.c_str(), m.input.path.string().c_str(),
                  m.input.reuses_eval_output ? "eval output reused" : "scored");
    }
    std::printf(
        "\nwrote "
        "%s/{report.html,table.{tex,csv,md},filters.{tex,csv,md},object_aligned.{tex,csv,md},"
        "compare.json,"
        "methods/NAME/}\n",
        out.c_str());
  }
  return cli::kExitOk;
}

}  // namespace rio10
