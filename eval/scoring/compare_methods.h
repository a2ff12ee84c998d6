// `rio10 compare` as library calls (docs/METRICS.md, "Comparing methods"): several methods
// against one split, each from a prediction file (scored here, all files together so each
// frame's depth map is read once: eval/scoring/evaluate.h EvaluateEach) or from an earlier
// `rio10 eval` output folder (its summary.json, reused as it is, nothing re-scored), into one
// folder: report.html with every method overlaid, table.{tex,csv,md} (thesis Tbl. 8.1),
// filters.{tex,csv,md} (Tbl. 8.4, when a method has challenge filters: scored with --stats),
// compare.json (what was compared) and methods/NAME/ (the
// method's own eval outputs: summary.json byte for byte what `rio10 eval` writes).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "eval/dataset/dataset.h"
#include "eval/formats/pose_file.h"
#include "eval/scoring/compare_tables.h"
#include "eval/scoring/evaluate.h"
#include "metrics/base/expected.h"

namespace rio10 {

struct MethodInput {
  std::string name;                 // display name, unique, a valid folder name
  std::filesystem::path path;       // a pose file, or an eval output folder
  bool reuses_eval_output = false;  // path is a folder holding summary.json
};

// The methods of the PRED arguments, in order: a file is one method (named after its stem:
// a.txt and a.txt.gz are "a"); a folder holding summary.json (or that summary.json itself) is
// an earlier eval output (named after the folder); any other folder gives, by file name, one method
// per *.txt / *.txt.gz file and per sub-folder holding summary.json in it. `names` (--name, in that
// order) replace the default names and must be as many as the methods. Errors (a bad command line):
// a PRED that does not exist, a folder without methods, a count mismatch, a name that is empty,
// holds '/' or a control character or is "." / "..", and two methods with one name (naming both).
Expected<std::vector<MethodInput>> ResolveMethodInputs(
    const std::vector<std::filesystem::path>& preds, const std::vector<std::string>& names);

struct ComparedMethod {
  MethodInput input;
  nlohmann::json summary;
  std::optional<EvaluationResult> scored;  // the outputs of a prediction file scored here
  std::string reused_summary_bytes;        // summary.json as read, for an eval output
};

// Reads every prediction file (its problems printed to stderr by file and line, as `rio10
// eval`; an unusable one fails), scores them together (EvaluateEach) and reads the reused
// summaries (refusing one of another split or schema; a warning when --stats is given but a
// summary has no filters). Prints each scored file's warnings prefixed by `verb`. No depth map is
// read when every input is an eval output.
Expected<std::vector<ComparedMethod>> CompareMethods(const Dataset& dataset,
                                                     const std::vector<MethodInput>& inputs,
                                                     const PoseFileOptions& parse_options,
                                                     const EvaluateOptions& options,
                                                     const std::string& verb);

// Refuses an out_dir that exists and is neither empty nor an earlier compare output (it holds
// compare.json), before any work: that folder is replaced whole.
Status CheckComparisonFolder(const std::filesystem::path& out_dir);

// Writes the whole folder into a temporary sibling and renames it into place (an earlier
// compare output at out_dir is replaced; nothing half-written is left on failure).
Status WriteComparison(const std::vector<ComparedMethod>& methods,
                       const std::filesystem::path& out_dir);

std::vector<MethodSummary> SummariesOf(const std::vector<ComparedMethod>& methods);

}  // namespace rio10
