// `rio10 filters`: the challenge filters of SPEC section 5 over a stats.txt, with their scores
// when an errors file is given (thesis Tbl. 8.3 / 8.4).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <unordered_map>

#include "eval/dataset/benchmark.h"
#include "eval/scoring/evaluate.h"
#include "eval/formats/stats_table.h"
#include "eval/cli/verbs.h"
#include "metrics/challenge_filters.h"

namespace rio10 {

int RunFilters(int argc, char** argv) {
  CLI::App app{
      "List the nine challenge filters of SPEC section 5 (thesis Tbl. 8.3) with the number of "
      "frames of stats.txt in each; with --errors also each filter's e_f(0.15), the fraction "
      "of its frames with DCRE < 0.15 (frames without an errors line count as failures). Exit "
      "code 0: printed, 1: a file is unusable (the message names file and line), 2: bad "
      "arguments (also a file that does not exist).",
      "rio10 filters"};
  std::string stats_path, errors_path, split_name;
  bool as_json = false;
  app.add_option("--stats", stats_path, "stats.txt (SPEC 5)")->required()->check(CLI::ExistingFile);
  app.add_option("--errors", errors_path, "errors.txt of `rio10 eval` or the official evaluator")
      ->check(CLI::ExistingFile);
  app.add_option("--split", split_name,
                 "only frames of this split of the official benchmark (val or test); default: "
                 "with --errors the split of its frames (when they are of one split), else "
                 "every row of stats.txt");
  app.add_flag("--json", as_json, "print a JSON array instead of a table");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  std::optional<Split> split;
  if (!split_name.empty()) {
    split = ParseSplit(split_name);
    if (!split) {
      std::fprintf(stderr, "rio10 filters: unknown --split '%s'\n", split_name.c_str());
      return 2;
    }
  }
  auto table = ReadStatsTable(stats_path);
  if (!table) {
    std::fprintf(stderr, "rio10 filters: %s\n", table.message().c_str());
    return 1;
  }
  std::unordered_map<FrameId, double> dcre_of;
  if (!errors_path.empty()) {
    auto errors = ReadErrorsFile(errors_path);
    if (!errors) {
      std::fprintf(stderr, "rio10 filters: %s\n", errors.message().c_str());
      return 1;
    }
    std::set<Split> splits;
    for (const FrameErrors& e : *errors) {
      dcre_of[e.frame] = e.dcre;
      if (const auto s = Benchmark::Official().SplitOf(e.frame.sequence)) splits.insert(*s);
    }
    // The official stats.txt holds val and test rows: scoring val errors against all of them
    // would count every test frame as a failure. Without --split, score the errors' split.
    if (!split && splits.size() == 1) {
      split = *splits.begin();
      std::fprintf(stderr,
                   "rio10 filters: scoring the rows of the %s split (the split of %s's frames; "
                   "--split to choose)\n",
                   std::string(SplitName(*split)).c_str(), errors_path.c_str());
    }
  }
  std::vector<ChangeStats> stats;
  std::vector<std::optional<double>> dcre;
  for (const StatsRow& row : table->rows) {
    if (split && Benchmark::Official().SplitOf(row.frame.sequence) != *split) continue;
    stats.push_back(row.stats);
    if (!errors_path.empty()) {
      const auto it = dcre_of.find(row.frame);
      dcre.push_back(it == dcre_of.end() ? std::nullopt : std::optional<double>(it->second));
    }
  }
  const auto scores = ScoreChallengeFilters(stats, dcre);
  if (as_json) {
    nlohmann::json out = nlohmann::json::array();
    for (const FilterScore& f : scores) {
      nlohmann::json entry = {{"name", std::string(ChallengeFilterName(f.filter))},
                              {"frames", f.frames}};
      if (!errors_path.empty()) {
        entry["e_f_0.15"] = f.e_f_015 ? nlohmann::json(*f.e_f_015) : nlohmann::json(nullptr);
      }
      out.push_back(entry);
    }
    std::printf("%s\n", out.dump(1).c_str());
    return 0;
  }
  std::printf("%-18s %8s%s\n", "filter", "frames", errors_path.empty() ? "" : "  e_f(0.15)");
  for (const FilterScore& f : scores) {
    const std::string name(ChallengeFilterName(f.filter));
    if (errors_path.empty()) {
      std::printf("%-18s %8zu\n", name.c_str(), f.frames);
    } else if (f.e_f_015) {
      std::printf("%-18s %8zu  %.3f\n", name.c_str(), f.frames, *f.e_f_015);
    } else {
      std::printf("%-18s %8zu  -\n", name.c_str(), f.frames);
    }
  }
  std::printf("(%zu frames with statistics)\n", stats.size());
  return 0;
}

}  // namespace rio10
