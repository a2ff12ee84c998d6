#include "eval/scoring/evaluate.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <unordered_map>
#include <unordered_set>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "eval/dataset/depth_png.h"
#include "eval/dataset/depth_store.h"
#include "eval/dataset/ground_truth.h"
#include "eval/formats/pose_file_problems.h"
#include "eval/formats/stats_table.h"
#include "eval/scoring/evaluation_report.h"
#include "eval/scoring/report_html.h"
#include "metrics/base/file_io.h"
#include "metrics/base/progress.h"
#include "metrics/change_correlation.h"
#include "metrics/dcre.h"
#include "metrics/pose_error.h"
#include "metrics/recall_summary.h"

namespace rio10 {
namespace fs = std::filesystem;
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

struct Scored {
  std::vector<PoseRecord> truth;
  std::vector<FrameScore> scores;  // parallel to truth
};

}  // namespace

Expected<EvaluationResult> Evaluate(const Dataset& dataset, const PoseFile& predictions,
                                    const EvaluateOptions& options) {
  if (predictions.error_count() > 0) {
    ProblemListing listing;
    listing.errors_only = true;
    listing.max_shown = 5;
    listing.indent = "  ";
    std::string listed = FormatPoseFileProblems(predictions, listing);
    if (!listed.empty() && listed.back() == '\n') listed.pop_back();
    return Error{predictions.name + ": the prediction file has " +
                 std::to_string(predictions.error_count()) + " error(s):\n" + listed};
  }
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  Expected<std::vector<PoseRecord>> truth = Error{""};
  arena.execute(
      [&] { truth = LoadGroundTruth(dataset, options.split, options.ground_truth_file); });
  if (!truth) return truth.error();
  // stats.txt is parsed before any pixel work too, so a bad file fails fast.
  std::optional<StatsTable> stats;
  if (options.stats_file) {
    auto table = ReadStatsTable(*options.stats_file);
    if (!table) return table.error();
    stats = std::move(*table);
  }

  // Intrinsics per sequence, checked before any pixel work.
  std::map<SequenceId, Intrinsics> table;
  if (options.intrinsics_file) {
    std::FILE* f = std::fopen(options.intrinsics_file->c_str(), "rb");
    if (!f) return Error{options.intrinsics_file->string() + ": cannot open the intrinsics file"};
    std::string text;
    char chunk[4096];
    for (std::size_t n; (n = std::fread(chunk, 1, sizeof(chunk), f)) > 0;) text.append(chunk, n);
    std::fclose(f);
    auto parsed = ParseIntrinsicsTable(text, options.intrinsics_file->string());
    if (!parsed) return parsed.error();
    table = std::move(*parsed);
  }
  std::map<SequenceId, Intrinsics> intrinsics;
  for (const PoseRecord& g : *truth) {
    if (intrinsics.contains(g.frame.sequence)) continue;
    if (options.intrinsics_file) {
      const auto it = table.find(g.frame.sequence);
      if (it == table.end()) {
        return Error{options.intrinsics_file->string() + ": no intrinsics for " +
                     g.frame.sequence.ToString()};
      }
      intrinsics[g.frame.sequence] = it->second;
    } else {
      auto k = dataset.IntrinsicsOf(g.frame.sequence);
      if (!k) return k.error();
      intrinsics[g.frame.sequence] = *k;
    }
  }

  // Match predictions to ground truth.
  std::unordered_map<FrameId, std::size_t> truth_index;
  for (std::size_t i = 0; i < truth->size(); ++i) truth_index.emplace((*truth)[i].frame, i);
  std::vector<const PoseRecord*> prediction_of(truth->size(), nullptr);
  std::size_t ignored = 0, non_finite = 0;
  std::vector<std::string> ignored_examples;
  for (const PoseRecord& r : predictions.records) {
    const auto it = truth_index.find(r.frame);
    if (it == truth_index.end()) {
      ++ignored;
      if (ignored_examples.size() < 5) ignored_examples.push_back(r.frame.ToString());
      continue;
    }
    prediction_of[it->second] = &r;
  }
  for (const PoseRecord& r : predictions.non_finite) {
    if (truth_index.contains(r.frame)) {
      ++non_finite;
    } else {
      ++ignored;
    }
  }
  std::vector<std::size_t> predicted_indices;
  for (std::size_t i = 0; i < prediction_of.size(); ++i) {
    if (prediction_of[i]) predicted_indices.push_back(i);
  }
  if (predicted_indices.empty()) {
    return Error{predictions.name + ": no prediction matches a frame of the " +
                 std::string(SplitName(options.split)) + " split (" +
                 std::to_string(truth->size()) + " ground-truth frames" +
                 (ignored_examples.empty()
                      ? ""
                      : "; e.g. " + ignored_examples.front() + " is not in the split") +
                 ")"};
  }

  std::optional<DepthStore> store;
  if (options.depth_store) {
    auto opened = DepthStore::Open(*options.depth_store);
    if (!opened) return opened.error();
    if (opened->split() != options.split) {
      return Error{options.depth_store->string() + ": the depth store holds the " +
                   std::string(SplitName(opened->split())) + " split, evaluating " +
                   std::string(SplitName(options.split))};
    }
    store = std::move(*opened);
  }

  // Score every predicted frame.
  std::vector<FrameScore> scores(truth->size());
  std::vector<std::optional<Error>> errors(predicted_indices.size());
  std::atomic<bool> failed{false};
  const DcreOptions dcre_options{options.behind_camera_counts_as_failure};
  Progress progress("eval", predicted_indices.size(), options.quiet);
  tbb::enumerable_thread_specific<DepthImage> buffers;
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, predicted_indices.size(), [&](std::size_t k) {
      if (failed.load(std::memory_order_relaxed)) return;
      const std::size_t i = predicted_indices[k];
      const PoseRecord& g = (*truth)[i];
      const PoseRecord& p = *prediction_of[i];
      // Per-thread depth buffer (and, in the store, per-thread read and codec buffers): no
      // allocation per frame once warm; messages are built only on failure. Each thread decodes
      // and scores its own frames, so decoding overlaps the kernel across threads.
      DepthImage& depth = buffers.local();
      if (store) {
        if (auto s = store->Read(g.frame, &depth); !s) {
          errors[k] = s.error();
          failed = true;
          return;
        }
      } else {
        if (auto s = ReadDepthPngFast(dataset.DepthPath(g.frame), &depth); !s) {
          errors[k] =
              Error{s.message() + " (depth map of ground-truth frame " + g.frame.ToString() + ")"};
          failed = true;
          return;
        }
      }
      auto dcre = Dcre(depth, intrinsics.at(g.frame.sequence), g.world_from_cam, p.world_from_cam,
                       dcre_options);
      if (!dcre) {
        const std::string depth_name =
            store ? store->path().string() + ": frame " + g.frame.ToString()
                  : dataset.DepthPath(g.frame).string();
        errors[k] = Error{depth_name + ": " + dcre.message()};
        failed = true;
        return;
      }
      const PoseError pose_error = ComputePoseError(g.world_from_cam, p.world_from_cam);
      FrameScore& score = scores[i];
      score.predicted = true;
      score.dt_m = pose_error.dt_m;
      score.dr_deg = pose_error.dr_deg;
      score.dcre = *dcre;
      score.confidence = p.confidence;
      progress.Advance();
    });
  });
  for (const auto& e : errors) {
    if (e) return *e;
  }
  progress.Finish();

  EvaluationResult result;
  for (const std::size_t i : predicted_indices) {
    const FrameScore& s = scores[i];
    result.errors.push_back({(*truth)[i].frame, s.dt_m, s.dr_deg, s.dcre, s.confidence});
  }

  // Summary.
  const SummaryMetrics overall = Summarize(scores);
  json& summary = result.summary;
  summary["schema"] = "rio10.summary/1";
  summary["split"] = std::string(SplitName(options.split));
  summary["prediction_file"] = predictions.name;
  summary["frames"] = {{"ground_truth", truth->size()},
                       {"predicted", overall.predicted},
                       {"missing", truth->size() - overall.predicted},
                       {"non_finite", non_finite},
                       {"ignored_unknown", ignored},
                       {"ignored_examples", ignored_examples}};
  summary["metrics"] = MetricsJson(overall);

  std::string text = "RIO10 camera re-localization, " + std::string(SplitName(options.split)) +
                     " split: " + predictions.name + "\n" + std::to_string(overall.predicted) +
                     " of " + std::to_string(truth->size()) + " ground-truth frames predicted";
  text += " (" + std::to_string(non_finite) + " non-finite, " + std::to_string(ignored) +
          " outside the split ignored)\n\n";
  text +=
      "e_a = e_a(0.05m,5deg); median = (dt m, dr deg) over predicted frames;\n"
      "out_a = outlier_a(0.5m,25deg); out_f = outlier_f(0.5); fractions over all frames\n\n";
  text += TableHeader() + TableRow("all", overall);

  // Per scene and per sequence, in benchmark order.
  std::map<int, std::vector<FrameScore>> by_scene;
  std::map<SequenceId, std::vector<FrameScore>> by_sequence;
  for (std::size_t i = 0; i < truth->size(); ++i) {
    by_scene[(*truth)[i].frame.sequence.scene].push_back(scores[i]);
    by_sequence[(*truth)[i].frame.sequence].push_back(scores[i]);
  }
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
  text += "\nPer scene\n" + TableHeader() + scene_rows;
  if (by_sequence.size() != by_scene.size()) {
    text += "\nPer sequence\n" + TableHeader() + sequence_rows;
  }

  const int samples = std::max(options.curve_samples, 2);
  summary["curves"] = {
      {"dt_m", CurveJson(CumulativeCurve(scores, CurveQuantity::kDtM, kCurveMaxDtM, samples))},
      {"dr_deg",
       CurveJson(CumulativeCurve(scores, CurveQuantity::kDrDeg, kCurveMaxDrDeg, samples))},
      {"dcre", CurveJson(CumulativeCurve(scores, CurveQuantity::kDcre, kCurveMaxDcre, samples))}};

  const auto pr = predictions.has_confidence ? PrecisionRecallByConfidence(scores) : std::nullopt;
  if (pr) {
    summary["confidence"] = {{"precision", pr->precision},
                             {"recall", pr->recall},
                             {"auc", pr->auc},
                             {"correct", "dt < 0.05 m and dr < 5 deg"}};
    text += "\nPrecision/recall by confidence (correct: dt < 0.05 m and dr < 5 deg): AUC " +
            Fixed(pr->auc, 4) + "\n";
  } else {
    summary["confidence"] = nullptr;
  }

  summary["filters"] = nullptr;
  summary["change_correlation"] = nullptr;
  if (stats) {
    std::vector<ChangeStats> frame_stats;
    std::vector<std::optional<double>> frame_dcre;
    for (std::size_t i = 0; i < truth->size(); ++i) {
      const ChangeStats* s = stats->Find((*truth)[i].frame);
      if (!s) continue;
      frame_stats.push_back(*s);
      frame_dcre.push_back(scores[i].predicted ? std::optional<double>(scores[i].dcre)
                                               : std::nullopt);
    }
    summary["stats"] = {{"file", options.stats_file->string()},
                        {"frames_with_stats", frame_stats.size()},
                        {"frames_without_stats", truth->size() - frame_stats.size()}};
    summary["filters"] = json::array();
    text += "\nChallenge filters (SPEC 5, thesis Tbl. 8.3/8.4): e_f(0.15) over each subset, " +
            std::to_string(frame_stats.size()) + " frames with stats\n" + Pad("filter", 18) +
            Pad("frames", 8) + "e_f(.15)\n";
    for (const FilterScore& f : ScoreChallengeFilters(frame_stats, frame_dcre)) {
      const std::string name(ChallengeFilterName(f.filter));
      summary["filters"].push_back(
          {{"name", name}, {"frames", f.frames}, {"e_f_0.15", OptionalNumber(f.e_f_015)}});
      text += Pad(name, 18) + Pad(std::to_string(f.frames), 8) + Fixed(f.e_f_015, 3) + "\n";
    }
    summary["change_correlation"] = json::array();
    for (const CorrelationRange& range : DefaultCorrelationRanges()) {
      const ChangeCorrelation c = CorrelateWithChange(range, frame_stats, frame_dcre);
      json bins = json::array();
      for (const CorrelationBin& b : c.bins) {
        bins.push_back({{"lo", b.lo},
                        {"hi", b.hi},
                        {"frames", b.frames},
                        {"e_f_0.15", OptionalNumber(b.e_f_015)}});
      }
      summary["change_correlation"].push_back(
          {{"statistic", std::string(ChangeStatisticName(c.statistic))},
           {"step", c.step},
           {"bins", bins},
           {"running_average", c.running_average}});
    }
  }
  result.summary_text = std::move(text);
  return result;
}

Status WriteEvaluationOutputs(const EvaluationResult& result, const fs::path& out_dir) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return Error{out_dir.string() + ": cannot create the output folder: " + ec.message()};
  if (auto s = WriteFileAtomically(out_dir / "errors.txt", FormatErrorsFile(result.errors)); !s) {
    return s;
  }
  if (auto s = WriteFileAtomically(out_dir / "summary.json", result.summary.dump(1) + "\n"); !s) {
    return s;
  }
  if (auto s = WriteFileAtomically(out_dir / "summary.txt", result.summary_text); !s) return s;
  return WriteReportHtml(out_dir / "report.html", EvaluationReportDocument(result.summary));
}

}  // namespace rio10
