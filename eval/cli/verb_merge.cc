// `rio10 merge`: per-sequence pose files into one (eval/formats/pose_file_merge.h,
// docs/FORMATS.md#merging-pose-files).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "eval/cli/verbs.h"
#include "eval/cli_grammar/cli_grammar.h"
#include "eval/formats/pose_file_merge.h"
#include "eval/formats/pose_file_problems.h"

namespace rio10 {
namespace {

struct MergeArguments {
  std::vector<std::string> inputs;
  std::string out, convention_name;
  bool drop_confidence = false, quiet = false;
};

void AddMergeOptions(CLI::App& app, MergeArguments& args) {
  app.add_option("--out", args.out, "the merged pose file OUT (written atomically)")->required();
  app.add_flag("--drop-confidence", args.drop_confidence,
               "merge files with and without a 9th confidence column by dropping every "
               "confidence (default: such a mix is refused)");
  cli::AddConvention(app, args.convention_name);
  cli::AddQuiet(app, args.quiet);
  app.add_option("PRED", args.inputs, "the pose files to merge (.gz accepted), in this order")
      ->required()
      ->check(CLI::ExistingFile);
}

void PrintNotes(const PoseFileMerge& merge, const MergeArguments& args) {
  if (merge.exact_duplicates > 0) {
    std::fprintf(stderr, "rio10 merge: %zu exact duplicate line(s) kept once, e.g.\n",
                 merge.exact_duplicates);
    for (const PoseFileDuplicate& d : merge.exact_examples) {
      std::fprintf(stderr, "  %s\n", DescribeDuplicate(d).c_str());
    }
  }
  if (merge.non_finite_dropped > 0) {
    std::fprintf(stderr,
                 "rio10 merge: %zu NaN/Inf line(s) left out (they count as not predicted)\n",
                 merge.non_finite_dropped);
  }
  std::printf("merged %zu files: %zu poses%s -> %s\n", args.inputs.size(), merge.records.size(),
              merge.has_confidence ? " with confidence" : "", args.out.c_str());
}

}  // namespace

int RunMerge(int argc, char** argv) {
  CLI::App app{
      "Merge pose files (e.g. one per sequence) into one, in frame order. A frame in two files "
      "with the same pose and confidence is kept once (counted, with examples); with different "
      "values it is refused, naming both files and lines, and nothing is written. NaN/Inf "
      "lines are left out. The confidence column is kept when every file has one. Exit code 0: "
      "written, 1: a file is unusable or two files conflict, 2: bad arguments.",
      "rio10 merge"};
  MergeArguments args;
  AddMergeOptions(app, args);
  if (const std::optional<int> exit_code = cli::Parse(app, argc, argv)) return *exit_code;
  PoseFileOptions parse_options;
  parse_options.convention = *ParsePoseConvention(args.convention_name);
  std::vector<PoseFile> files;
  for (const std::string& input : args.inputs) {
    Expected<PoseFile> file = ReadPoseFile(input, parse_options);
    if (!file) {
      std::fprintf(stderr, "rio10 merge: %s\n", file.message().c_str());
      return cli::kExitFailed;
    }
    file->name = input;  // the path as given: per-sequence files often share a name
    std::fputs(FormatPoseFileProblems(*file).c_str(), stderr);
    files.push_back(std::move(*file));
  }
  PoseFileMergeOptions options;
  options.drop_confidence = args.drop_confidence;
  const Expected<PoseFileMerge> merge = MergePoseFiles(files, options);
  if (!merge) {
    std::fprintf(stderr, "rio10 merge: %s\n", merge.message().c_str());
    return cli::kExitFailed;
  }
  if (Status s = WritePoseFile(args.out, merge->records, parse_options.convention); !s) {
    std::fprintf(stderr, "rio10 merge: %s\n", s.message().c_str());
    return cli::kExitFailed;
  }
  if (!args.quiet) PrintNotes(*merge, args);
  return cli::kExitOk;
}

}  // namespace rio10
