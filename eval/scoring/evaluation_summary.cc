#include "eval/scoring/evaluation_summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include "metrics/change_correlation.h"

namespace rio10 {
using nlohmann::json;

namespace {

json Number(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }
json OptionalNumber(const std::optional<double>& value) {
  return value ? Number(*value) : json(nullptr);
}

json MetricsJson(const SummaryMetrics& m) {
  return json{{"e_a_0.05m_5deg", Number(m.e_a_5cm_5deg)},
              {"median_dt_m", OptionalNumber(m.median_dt_m)},
              {"median_dr_deg", OptionalNumber(m.median_dr_deg)},
              {"e_f_0.05", Number(m.e_f_005)},
              {"e_f_0.15", Number(m.e_f_015)},
              {"na", Number(m.not_available)},
              {"outlier_a_0.5m_25deg", Number(m.outlier_a)},
              {"outlier_f_0.5", Number(m.outlier_f)}};
}

json CurveJson(const Curve& curve) { return json{{"x", curve.x}, {"y", curve.y}}; }

std::string Fixed(const std::optional<double>& value, int decimals) {
  if (!value) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, *value);
  return buffer;
}

std::string Pad(std::string text, std::size_t width) {
  if (text.size() < width) text.append(width - text.size(), ' ');
  return text;
}

// One row of the thesis Tbl. 8.1 layout (appends instead of operator+ chains: GCC 12 raises a
// false -Wrestrict on those at -O3).
std::string TableRow(const std::string& label, const SummaryMetrics& m) {
  std::string row = Pad(label, 14);
  row += Pad(std::to_string(m.frames), 8);
  row += Pad(Fixed(m.e_a_5cm_5deg, 4), 10);
  std::string median = "(";
  median += Fixed(m.median_dt_m, 2);
  median += ", ";
  median += Fixed(m.median_dr_deg, 2);
  median += ")";
  row += Pad(median, 16);
  row += Pad(Fixed(m.e_f_005, 3), 10);
  row += Pad(Fixed(m.e_f_015, 3), 10);
  row += Pad(Fixed(m.not_available, 3), 8);
  row += Pad(Fixed(m.outlier_a, 3), 10);
  row += Fixed(m.outlier_f, 3);
  row += "\n";
  return row;
}

std::string TableHeader() {
  return Pad("", 14) + Pad("frames", 8) + Pad("e_a", 10) + Pad("median", 16) + Pad("e_f(.05)", 10) +
         Pad("e_f(.15)", 10) + Pad("N/A", 8) + Pad("out_a", 10) + "out_f\n";
}

// The frame counts, the overall metrics and the first lines of summary.txt with the table.
void AddOverall(const std::vector<PoseRecord>& truth, const std::vector<FrameScore>& scores,
                const UnscoredPredictions& unscored, const PoseFile& predictions, Split split,
                EvaluationSummary& out) {
  const SummaryMetrics overall = Summarize(scores);
  json& summary = out.json;
  summary["schema"] = "rio10.summary/1";
  summary["split"] = std::string(SplitName(split));
  summary["prediction_file"] = predictions.name;
  summary["frames"] = {{"ground_truth", truth.size()},
                       {"predicted", overall.predicted},
                       {"missing", truth.size() - overall.predicted},
                       {"non_finite", unscored.non_finite},
                       {"ignored_unknown", unscored.ignored},
                       {"ignored_examples", unscored.ignored_examples}};
  summary["metrics"] = MetricsJson(overall);

  std::string& text = out.text;
  text = "RIO10 camera re-localization, " + std::string(SplitName(split)) +
         " split: " + predictions.name + "\n" + std::to_string(overall.predicted) + " of " +
         std::to_string(truth.size()) + " ground-truth frames predicted";
  text += " (" + std::to_string(unscored.non_finite) + " non-finite, " +
          std::to_string(unscored.ignored) + " outside the split ignored)\n\n";
  text +=
      "e_a = e_a(0.05m,5deg); median = (dt m, dr deg) over predicted frames;\n"
      "out_a = outlier_a(0.5m,25deg); out_f = outlier_f(0.5); fractions over all frames\n\n";
  text += TableHeader() + TableRow("all", overall);
}

// Per scene and per sequence, in benchmark order (the sequence table only when a scene has
// more than one sequence).
void AddPerSceneAndSequence(const std::vector<PoseRecord>& truth,
                            const std::vector<FrameScore>& scores, EvaluationSummary& out) {
  std::map<int, std::vector<FrameScore>> by_scene;
  std::map<SequenceId, std::vector<FrameScore>> by_sequence;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    by_scene[truth[i].frame.sequence.scene].push_back(scores[i]);
    by_sequence[truth[i].frame.sequence].push_back(scores[i]);
  }
  json& summary = out.json;
  summary["per_scene"] = json::array();
  std::string scene_rows;
  for (const auto& [scene, frames] : by_scene) {
    char name[16];
    std::snprintf(name, sizeof(name), "seq%02d", scene);
    const SummaryMetrics m = Summarize(frames);
    summary["per_scene"].push_back(
        {{"scene", name}, {"frames", m.frames}, {"metrics", MetricsJson(m)}});
    scene_rows += TableRow(name, m);
  }
  summary["per_sequence"] = json::array();
  std::string sequence_rows;
  for (const auto& [sequence, frames] : by_sequence) {
    const SummaryMetrics m = Summarize(frames);
    summary["per_sequence"].push_back(
        {{"sequence", sequence.ToString()}, {"frames", m.frames}, {"metrics", MetricsJson(m)}});
    sequence_rows += TableRow(sequence.ToString(), m);
  }
  out.text += "\nPer scene\n" + TableHeader() + scene_rows;
  if (by_sequence.size() != by_scene.size()) {
    out.text += "\nPer sequence\n" + TableHeader() + sequence_rows;
  }
}

json CurvesJson(const std::vector<FrameScore>& scores, int curve_samples) {
  const int samples = std::max(curve_samples, 2);
  return {
      {"dt_m", CurveJson(CumulativeCurve(scores, CurveQuantity::kDtM, kCurveMaxDtM, samples))},
      {"dr_deg",
       CurveJson(CumulativeCurve(scores, CurveQuantity::kDrDeg, kCurveMaxDrDeg, samples))},
      {"dcre", CurveJson(CumulativeCurve(scores, CurveQuantity::kDcre, kCurveMaxDcre, samples))}};
}

void AddConfidence(const std::vector<FrameScore>& scores, bool has_confidence,
                   EvaluationSummary& out) {
  const auto pr = has_confidence ? PrecisionRecallByConfidence(scores) : std::nullopt;
  if (!pr) {
    out.json["confidence"] = nullptr;
    return;
  }
  out.json["confidence"] = {{"precision", pr->precision},
                            {"recall", pr->recall},
                            {"auc", pr->auc},
                            {"correct", "dt < 0.05 m and dr < 5 deg"}};
  out.text += "\nPrecision/recall by confidence (correct: dt < 0.05 m and dr < 5 deg): AUC " +
              Fixed(pr->auc, 4) + "\n";
}

// The frames with a row in stats.txt and their DCRE (none when not predicted).
struct FramesWithStats {
  std::vector<ChangeStats> stats;
  std::vector<std::optional<double>> dcre;
};

FramesWithStats FindFramesWithStats(const std::vector<PoseRecord>& truth,
                                    const std::vector<FrameScore>& scores,
                                    const StatsTable& stats) {
  FramesWithStats frames;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const ChangeStats* s = stats.Find(truth[i].frame);
    if (!s) continue;
    frames.stats.push_back(*s);
    frames.dcre.push_back(scores[i].predicted ? std::optional<double>(scores[i].dcre)
                                              : std::nullopt);
  }
  return frames;
}

void AddChallengeFilters(const FramesWithStats& frames, EvaluationSummary& out) {
  out.json["filters"] = json::array();
  std::string& text = out.text;
  text += "\nChallenge filters (SPEC 5, thesis Tbl. 8.3/8.4): e_f(0.15) over each subset, " +
          std::to_string(frames.stats.size()) + " frames with stats\n" + Pad("filter", 18) +
          Pad("frames", 8) + "e_f(.15)\n";
  for (const FilterScore& f : ScoreChallengeFilters(frames.stats, frames.dcre)) {
    const std::string name(ChallengeFilterName(f.filter));
    out.json["filters"].push_back(
        {{"name", name}, {"frames", f.frames}, {"e_f_0.15", OptionalNumber(f.e_f_015)}});
    text += Pad(name, 18) + Pad(std::to_string(f.frames), 8) + Fixed(f.e_f_015, 3) + "\n";
  }
}

json ChangeCorrelationJson(const FramesWithStats& frames) {
  json correlations = json::array();
  for (const CorrelationRange& range : DefaultCorrelationRanges()) {
    const ChangeCorrelation c = CorrelateWithChange(range, frames.stats, frames.dcre);
    json bins = json::array();
    for (const CorrelationBin& b : c.bins) {
      bins.push_back({{"lo", b.lo},
                      {"hi", b.hi},
                      {"frames", b.frames},
                      {"e_f_0.15", OptionalNumber(b.e_f_015)}});
    }
    correlations.push_back({{"statistic", std::string(ChangeStatisticName(c.statistic))},
                            {"step", c.step},
                            {"bins", bins},
                            {"running_average", c.running_average}});
  }
  return correlations;
}

}  // namespace

EvaluationSummary SummarizeEvaluation(const std::vector<PoseRecord>& truth,
                                      const std::vector<FrameScore>& scores,
                                      const UnscoredPredictions& unscored,
                                      const PoseFile& predictions, const EvaluateOptions& options,
                                      const StatsTable* stats) {
  EvaluationSummary out;
  AddOverall(truth, scores, unscored, predictions, options.split, out);
  AddPerSceneAndSequence(truth, scores, out);
  out.json["curves"] = CurvesJson(scores, options.curve_samples);
  AddConfidence(scores, predictions.has_confidence, out);
  out.json["filters"] = nullptr;
  out.json["change_correlation"] = nullptr;
  if (stats) {
    const FramesWithStats frames = FindFramesWithStats(truth, scores, *stats);
    out.json["stats"] = {{"file", options.stats_file->string()},
                         {"frames_with_stats", frames.stats.size()},
                         {"frames_without_stats", truth.size() - frames.stats.size()}};
    AddChallengeFilters(frames, out);
    out.json["change_correlation"] = ChangeCorrelationJson(frames);
  }
  return out;
}

}  // namespace rio10
