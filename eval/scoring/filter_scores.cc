#include "eval/scoring/filter_scores.h"

#include <cstdio>
#include <set>
#include <unordered_map>

#include "eval/formats/errors_file.h"
#include "eval/formats/stats_table.h"

namespace rio10 {

Expected<FilterScoring> ScoreFiltersOfFiles(const std::filesystem::path& stats_path,
                                            const std::filesystem::path& errors_path,
                                            std::optional<Split> split) {
  auto table = ReadStatsTable(stats_path);
  if (!table) return table.error();
  FilterScoring scoring;
  scoring.with_errors = !errors_path.empty();
  // nullopt: a line with DCRE -1, a failure like a missing line.
  std::unordered_map<FrameId, std::optional<double>> dcre_of;
  if (scoring.with_errors) {
    auto errors = ReadErrorsFile(errors_path);
    if (!errors) return errors.error();
    std::set<Split> splits;
    for (const FrameErrors& e : *errors) {
      dcre_of[e.frame] = DcreMeasured(e) ? std::optional<double>(e.dcre) : std::nullopt;
      if (const auto s = Benchmark::Official().SplitOf(e.frame.sequence)) splits.insert(*s);
    }
    if (!split && splits.size() == 1) split = scoring.inferred_split = *splits.begin();
  }
  std::vector<ChangeStats> stats;
  std::vector<std::optional<double>> dcre;
  for (const StatsRow& row : table->rows) {
    if (split && Benchmark::Official().SplitOf(row.frame.sequence) != *split) continue;
    stats.push_back(row.stats);
    if (scoring.with_errors) {
      const auto it = dcre_of.find(row.frame);
      if (it != dcre_of.end() && !it->second) ++scoring.unmeasured_frames;
      dcre.push_back(it == dcre_of.end() ? std::nullopt : it->second);
    }
  }
  scoring.scores = ScoreChallengeFilters(stats, dcre);
  scoring.frames = stats.size();
  return scoring;
}

std::string FormatFilterTable(const FilterScoring& scoring) {
  char line[128];
  std::snprintf(line, sizeof line, "%-18s %8s%s\n", "filter", "frames",
                scoring.with_errors ? "  e_f(0.15)" : "");
  std::string out = line;
  for (const FilterScore& f : scoring.scores) {
    const std::string name(ChallengeFilterName(f.filter));
    if (!scoring.with_errors) {
      std::snprintf(line, sizeof line, "%-18s %8zu\n", name.c_str(), f.frames);
    } else if (f.e_f_015) {
      std::snprintf(line, sizeof line, "%-18s %8zu  %.3f\n", name.c_str(), f.frames, *f.e_f_015);
    } else {
      std::snprintf(line, sizeof line, "%-18s %8zu  -\n", name.c_str(), f.frames);
    }
    out += line;
  }
  std::snprintf(line, sizeof line, "(%zu frames with statistics)\n", scoring.frames);
  return out + line;
}

nlohmann::json FilterScoresJson(const FilterScoring& scoring) {
  nlohmann::json out = nlohmann::json::array();
  for (const FilterScore& f : scoring.scores) {
    nlohmann::json entry = {{"name", std::string(ChallengeFilterName(f.filter))},
                            {"frames", f.frames}};
    if (scoring.with_errors) {
      entry["e_f_0.15"] = f.e_f_015 ? nlohmann::json(*f.e_f_015) : nlohmann::json(nullptr);
    }
    out.push_back(entry);
  }
  return out;
}

}  // namespace rio10
