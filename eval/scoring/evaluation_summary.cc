#include "eval/scoring/evaluation_summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include "eval/scoring/public_release.h"
#include "metrics/change_correlation.h"

namespace rio10 {
using nlohmann::json;

namespace {

json Number(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }
json OptionalNumber(const std::optional<double>& value) {
  return value ? Number(*value) : json(nullptr);
}

// The smallest group a summary publishes (0: everything, `rio10 eval`).
std::size_t MinFrames(const EvaluateOptions& options) {
  return options.release ? options.release->min_frames : 0;
}

// Medians and curves are values of the predicted frames themselves: over fewer than
// min_frames of them they would show those frames' errors.
bool ValuesWithheld(std::size_t predicted, std::size_t min_frames) {
  return predicted > 0 && predicted < min_frames;
}

std::string PredictedReason(std::size_t min_frames) {
  return WithheldReason(Withholding::kTooFewFrames, min_frames, "predicted frames");
}

json MetricsJson(const SummaryMetrics& m, std::size_t min_frames) {
  json out{{"e_a_0.05m_5deg", Number(m.e_a_5cm_5deg)},
           {"median_dt_m", OptionalNumber(m.median_dt_m)},
           {"median_dr_deg", OptionalNumber(m.median_dr_deg)},
           {"e_f_0.05", Number(m.e_f_005)},
           {"e_f_0.15", Number(m.e_f_015)},
           {"na", Number(m.not_available)},
           {"outlier_a_0.5m_25deg", Number(m.outlier_a)},
           {"outlier_f_0.5", Number(m.outlier_f)}};
  if (ValuesWithheld(m.predicted, min_frames)) {
    const std::string reason = PredictedReason(min_frames);
    out["median_dt_m"] = nullptr;
    out["median_dr_deg"] = nullptr;
    out["withheld"] = {{"median_dt_m", reason}, {"median_dr_deg", reason}};
  }
  return out;
}

json CurveJson(const Curve& curve) { return json{{"x", curve.x}, {"y", curve.y}}; }

std::string Fixed(const std::optional<double>& value, int decimals) {
  if (!value) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, *value);
  return buffer;
}

// Medians with 4 significant digits (the official plot script's precision): fixed decimals
// would print every millimetre-level method as 0.00.
std::string Significant(const std::optional<double>& value) {
  if (!value) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%#.4g", *value);
  return buffer;
}

std::string Pad(std::string text, std::size_t width) {
  if (text.size() < width) text.append(width - text.size(), ' ');
  return text;
}

// One row of the thesis Tbl. 8.1 layout (appends instead of operator+ chains: GCC 12 raises a
// false -Wrestrict on those at -O3).
std::string TableRow(const std::string& label, const SummaryMetrics& m, std::size_t min_frames) {
  std::string row = Pad(label, 14);
  row += Pad(std::to_string(m.frames), 8);
  row += Pad(Fixed(m.e_a_5cm_5deg, 4), 10);
  std::string median = "withheld";
  if (!ValuesWithheld(m.predicted, min_frames)) {
    median = "(";
    median += Significant(m.median_dt_m);
    median += ", ";
    median += Significant(m.median_dr_deg);
    median += ")";
  }
  row += Pad(median, 22);
  row += Pad(Fixed(m.e_f_005, 3), 10);
  row += Pad(Fixed(m.e_f_015, 3), 10);
  row += Pad(Fixed(m.not_available, 3), 8);
  row += Pad(Fixed(m.outlier_a, 3), 10);
  row += Fixed(m.outlier_f, 3);
  row += "\n";
  return row;
}

// A group row of the table that is not published.
std::string WithheldRow(const std::string& label, std::size_t frames, const std::string& reason) {
  std::string row = Pad(label, 14);
  row += Pad(std::to_string(frames), 8);
  row += "withheld (" + reason + ")\n";
  return row;
}

std::string TableHeader() {
  return Pad("", 14) + Pad("frames", 8) + Pad("e_a", 10) + Pad("median", 22) + Pad("e_f(.05)", 10) +
         Pad("e_f(.15)", 10) + Pad("N/A", 8) + Pad("out_a", 10) + "out_f\n";
}

// The frame counts, the overall metrics and the first lines of summary.txt with the table.
void AddOverall(const std::vector<PoseRecord>& truth, const std::vector<FrameScore>& scores,
                const UnscoredPredictions& unscored, const PoseFile& predictions,
                const EvaluateOptions& options, EvaluationSummary& out) {
  const Split split = options.split;
  const std::size_t min_frames = MinFrames(options);
  const SummaryMetrics overall = Summarize(scores);
  json& summary = out.json;
  summary["schema"] = "rio10.summary/1";
  summary["split"] = std::string(SplitName(split));
  summary["release"] =
      options.release ? json{{"min_frames", options.release->min_frames}} : json(nullptr);
  summary["prediction_file"] = predictions.name;
  summary["frames"] = {{"ground_truth", truth.size()},
                       {"predicted", overall.predicted},
                       {"missing", truth.size() - overall.predicted},
                       {"non_finite", unscored.non_finite},
                       {"ignored_unknown", unscored.ignored},
                       {"ignored_examples", unscored.ignored_examples}};
  // Released: frame ids the ground truth lacks would tell which frames have none.
  if (options.release) summary["frames"]["ignored_examples"] = json::array();
  summary["metrics"] = MetricsJson(overall, min_frames);

  std::string& text = out.text;
  text = "RIO10 camera re-localization, " + std::string(SplitName(split)) +
         " split: " + predictions.name + "\n" + std::to_string(overall.predicted) + " of " +
         std::to_string(truth.size()) + " ground-truth frames predicted";
  text += " (" + std::to_string(unscored.non_finite) + " non-finite, " +
          std::to_string(unscored.ignored) + " outside the split ignored)\n\n";
  text +=
      "e_a = Pose(0.05 m, 5 deg), frames with dt < 0.05 m and dr < 5 deg; median = (dt m, dr "
      "deg)\nover predicted frames; e_f(.05), e_f(.15) = DCRE(0.05), DCRE(0.15), frames with "
      "DCRE below\n0.05 / 0.15; N/A = frames not predicted; out_a = Outlier(0.5 m, 25 deg), dt >= "
      "0.5 m or\ndr >= 25 deg; out_f = Outlier(0.5), DCRE >= 0.5. Fractions over all frames; "
      "definitions:\ndocs/METRICS.md\n\n";
  if (options.release) {
    text += "Public release: no statistic over fewer than " + std::to_string(min_frames) +
            " frames, precision/recall in buckets of at least that many frames\n\n";
  }
  text += TableHeader() + TableRow("all", overall, min_frames);
}

// One published or withheld row of the per-scene or per-sequence table.
json GroupRow(const char* key, const std::string& name, const std::vector<FrameScore>& frames,
              Withholding why, std::size_t min_frames, std::string& text) {
  if (why != Withholding::kPublished) {
    const std::string reason = WithheldReason(why, min_frames);
    text += WithheldRow(name, frames.size(), reason);
    return {{key, name}, {"frames", frames.size()}, {"metrics", nullptr}, {"withheld", reason}};
  }
  const SummaryMetrics m = Summarize(frames);
  text += TableRow(name, m, min_frames);
  return {{key, name}, {"frames", m.frames}, {"metrics", MetricsJson(m, min_frames)}};
}

// Per scene and per sequence, in benchmark order (the sequence table only when a scene has
// more than one sequence). Scenes partition the split, sequences their scene: a withheld
// scene withholds its sequences (their sum would be the scene).
void AddPerSceneAndSequence(const std::vector<PoseRecord>& truth,
                            const std::vector<FrameScore>& scores, std::size_t min_frames,
                            EvaluationSummary& out) {
  std::map<int, std::vector<FrameScore>> by_scene;
  std::map<SequenceId, std::vector<FrameScore>> by_sequence;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    by_scene[truth[i].frame.sequence.scene].push_back(scores[i]);
    by_sequence[truth[i].frame.sequence].push_back(scores[i]);
  }
  std::vector<std::size_t> scene_frames;
  for (const auto& [scene, frames] : by_scene) scene_frames.push_back(frames.size());
  const std::vector<Withholding> scene_withheld =
      WithheldGroups(scene_frames, truth.size(), min_frames);
  std::map<int, Withholding> scene_why;
  json& summary = out.json;
  summary["per_scene"] = json::array();
  std::string scene_rows;
  std::size_t s = 0;
  for (const auto& [scene, frames] : by_scene) {
    char name[16];
    std::snprintf(name, sizeof(name), "seq%02d", scene);
    scene_why[scene] = scene_withheld[s++];
    summary["per_scene"].push_back(
        GroupRow("scene", name, frames, scene_why[scene], min_frames, scene_rows));
  }
  std::map<SequenceId, Withholding> sequence_why;
  for (const auto& [scene, frames] : by_scene) {
    std::vector<SequenceId> ids;
    std::vector<std::size_t> sizes;
    for (const auto& [sequence, sequence_frames] : by_sequence) {
      if (sequence.scene != scene) continue;
      ids.push_back(sequence);
      sizes.push_back(sequence_frames.size());
    }
    const std::vector<Withholding> withheld = WithheldGroups(sizes, frames.size(), min_frames);
    for (std::size_t i = 0; i < ids.size(); ++i) {
      Withholding why = withheld[i];
      if (scene_why[scene] != Withholding::kPublished && why == Withholding::kPublished) {
        why = Withholding::kProtectsASmallGroup;
      }
      sequence_why[ids[i]] = why;
    }
  }
  summary["per_sequence"] = json::array();
  std::string sequence_rows;
  for (const auto& [sequence, frames] : by_sequence) {
    summary["per_sequence"].push_back(GroupRow("sequence", sequence.ToString(), frames,
                                               sequence_why[sequence], min_frames, sequence_rows));
  }
  out.text += "\nPer scene\n" + TableHeader() + scene_rows;
  if (by_sequence.size() != by_scene.size()) {
    out.text += "\nPer sequence\n" + TableHeader() + sequence_rows;
  }
}

json CurvesJson(const std::vector<FrameScore>& scores, int curve_samples, std::size_t min_frames) {
  const std::size_t predicted = static_cast<std::size_t>(
      std::count_if(scores.begin(), scores.end(), [](const FrameScore& f) { return f.predicted; }));
  if (ValuesWithheld(predicted, min_frames)) {
    return {{"dt_m", nullptr},
            {"dr_deg", nullptr},
            {"dcre", nullptr},
            {"withheld", PredictedReason(min_frames)}};
  }
  const int samples = std::max(curve_samples, 2);
  return {
      {"dt_m", CurveJson(CumulativeCurve(scores, CurveQuantity::kDtM, kCurveMaxDtM, samples))},
      {"dr_deg",
       CurveJson(CumulativeCurve(scores, CurveQuantity::kDrDeg, kCurveMaxDrDeg, samples))},
      {"dcre", CurveJson(CumulativeCurve(scores, CurveQuantity::kDcre, kCurveMaxDcre, samples))}};
}

void AddConfidence(const std::vector<FrameScore>& scores, bool has_confidence,
                   std::size_t min_frames, EvaluationSummary& out) {
  const auto pr = has_confidence ? PrecisionRecallByConfidence(scores, min_frames) : std::nullopt;
  if (!pr) {
    out.json["confidence"] = nullptr;
    return;
  }
  const std::string correct = "dt < 0.05 m and dr < 5 deg";
  std::string& text = out.text;
  text += "\nPrecision/recall by confidence (correct: " + correct + "): ";
  if (ValuesWithheld(pr->accepted.back(), min_frames)) {
    const std::string reason =
        WithheldReason(Withholding::kTooFewFrames, min_frames, "frames with a confidence");
    out.json["confidence"] = {{"precision", nullptr},
                              {"recall", nullptr},
                              {"auc", nullptr},
                              {"correct", correct},
                              {"withheld", reason}};
    text += "withheld (" + reason + ")\n";
    return;
  }
  out.json["confidence"] = {
      {"precision", pr->precision}, {"recall", pr->recall}, {"auc", pr->auc}, {"correct", correct}};
  text += "AUC " + Fixed(pr->auc, 4);
  if (min_frames > 0) {
    out.json["confidence"]["min_frames_per_step"] = min_frames;
    text += " (points in buckets of at least " + std::to_string(min_frames) + " frames)";
  }
  text += "\n";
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

// The challenge filters in families of disjoint subsets of the frames with stats (docs/METRICS.md,
// conditions): a withheld member must not be the family's frames minus the others.
std::vector<Withholding> WithheldFilters(const std::vector<FilterScore>& scores,
                                         std::size_t frames_with_stats, std::size_t min_frames) {
  using F = ChallengeFilter;
  static const std::vector<std::vector<F>> kFamilies = {
      {F::kWellTextured, F::kTextureLess},
      {F::kHighContext, F::kMediumContext, F::kLowContext},
      {F::kNovelPoses, F::kNotNovelPoses},
      {F::kEasyChanges, F::kHardChanges}};
  std::vector<Withholding> out(scores.size(), Withholding::kPublished);
  for (const std::vector<F>& family : kFamilies) {
    std::vector<std::size_t> members, sizes;
    for (std::size_t i = 0; i < scores.size(); ++i) {
      if (std::find(family.begin(), family.end(), scores[i].filter) == family.end()) continue;
      members.push_back(i);
      sizes.push_back(scores[i].frames);
    }
    const std::vector<Withholding> withheld = WithheldGroups(sizes, frames_with_stats, min_frames);
    for (std::size_t k = 0; k < members.size(); ++k) out[members[k]] = withheld[k];
  }
  return out;
}

void AddChallengeFilters(const FramesWithStats& frames, std::size_t min_frames,
                         EvaluationSummary& out) {
  out.json["filters"] = json::array();
  std::string& text = out.text;
  text +=
      "\nChallenge filters (docs/METRICS.md, thesis Tbl. 8.3/8.4): e_f(0.15) over each subset, " +
      std::to_string(frames.stats.size()) + " frames with stats\n" + Pad("filter", 18) +
      Pad("frames", 8) + "e_f(.15)\n";
  const std::vector<FilterScore> scores = ScoreChallengeFilters(frames.stats, frames.dcre);
  const std::vector<Withholding> withheld =
      WithheldFilters(scores, frames.stats.size(), min_frames);
  for (std::size_t i = 0; i < scores.size(); ++i) {
    const FilterScore& f = scores[i];
    const std::string name(ChallengeFilterName(f.filter));
    json row = {{"name", name}, {"frames", f.frames}, {"e_f_0.15", OptionalNumber(f.e_f_015)}};
    std::string value = Fixed(f.e_f_015, 3);
    if (withheld[i] != Withholding::kPublished) {
      row["e_f_0.15"] = nullptr;
      row["withheld"] = WithheldReason(withheld[i], min_frames);
      value = "withheld (" + row["withheld"].get<std::string>() + ")";
    }
    out.json["filters"].push_back(row);
    text += Pad(name, 18) + Pad(std::to_string(f.frames), 8) + value + "\n";
  }
}

// The window of the running average (the official plot's).
constexpr int kCorrelationWindow = 10;

// Bins partition the frames with stats by one statistic; a running-average point that
// averages a withheld bin is withheld too.
json ChangeCorrelationJson(const FramesWithStats& frames, std::size_t min_frames) {
  json correlations = json::array();
  for (const CorrelationRange& range : DefaultCorrelationRanges()) {
    const ChangeCorrelation c =
        CorrelateWithChange(range, frames.stats, frames.dcre, kCorrelationWindow);
    std::vector<std::size_t> sizes;
    for (const CorrelationBin& b : c.bins) sizes.push_back(b.frames);
    const std::vector<Withholding> withheld =
        WithheldGroups(sizes, frames.stats.size(), min_frames);
    std::vector<double> hidden(c.bins.size(), 0.0);
    json bins = json::array();
    for (std::size_t k = 0; k < c.bins.size(); ++k) {
      const CorrelationBin& b = c.bins[k];
      json bin = {{"lo", b.lo},
                  {"hi", b.hi},
                  {"frames", b.frames},
                  {"e_f_0.15", OptionalNumber(b.e_f_015)}};
      if (withheld[k] != Withholding::kPublished) {
        bin["e_f_0.15"] = nullptr;
        bin["withheld"] = WithheldReason(withheld[k], min_frames);
        hidden[k] = 1.0;
      }
      bins.push_back(bin);
    }
    const std::vector<double> touches_hidden = RunningAverage(hidden, kCorrelationWindow);
    json running = json::array();
    for (std::size_t k = 0; k < c.running_average.size(); ++k) {
      running.push_back(touches_hidden[k] > 0 ? json(nullptr) : json(c.running_average[k]));
    }
    correlations.push_back({{"statistic", std::string(ChangeStatisticName(c.statistic))},
                            {"step", c.step},
                            {"bins", bins},
                            {"running_average", running}});
  }
  return correlations;
}

}  // namespace

EvaluationSummary SummarizeEvaluation(const std::vector<PoseRecord>& truth,
                                      const std::vector<FrameScore>& scores,
                                      const UnscoredPredictions& unscored,
                                      const PoseFile& predictions, const EvaluateOptions& options,
                                      const StatsTable* stats) {
  const std::size_t min_frames = MinFrames(options);
  EvaluationSummary out;
  AddOverall(truth, scores, unscored, predictions, options, out);
  AddPerSceneAndSequence(truth, scores, min_frames, out);
  out.json["curves"] = CurvesJson(scores, options.curve_samples, min_frames);
  AddConfidence(scores, predictions.has_confidence, min_frames, out);
  out.json["filters"] = nullptr;
  out.json["change_correlation"] = nullptr;
  if (stats) {
    const FramesWithStats frames = FindFramesWithStats(truth, scores, *stats);
    out.json["stats"] = {{"file", options.stats_file->string()},
                         {"frames_with_stats", frames.stats.size()},
                         {"frames_without_stats", truth.size() - frames.stats.size()}};
    AddChallengeFilters(frames, min_frames, out);
    out.json["change_correlation"] = ChangeCorrelationJson(frames, min_frames);
  }
  return out;
}

}  // namespace rio10
