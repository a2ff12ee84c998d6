#include "eval/scoring/evaluate.h"

#include <atomic>
#include <cstdio>
#include <map>
#include <unordered_map>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "eval/dataset/depth_png.h"
#include "eval/dataset/depth_store.h"
#include "eval/dataset/ground_truth.h"
#include "eval/formats/pose_file_problems.h"
#include "eval/formats/stats_table.h"
#include "eval/scoring/evaluation_report.h"
#include "eval/scoring/evaluation_summary.h"
#include "eval/scoring/object_aligned_summary.h"
#include "eval/scoring/report_html.h"
#include "eval/scoring/sequence_scores.h"
#include "metrics/base/file_io.h"
#include "metrics/base/progress.h"
#include "metrics/dcre.h"
#include "metrics/pose_error.h"
#include "metrics/recall_summary.h"

namespace rio10 {
namespace fs = std::filesystem;

namespace {

using IntrinsicsBySequence = std::map<SequenceId, Intrinsics>;

Status CheckPredictionsUsable(const PoseFile& predictions) {
  if (predictions.error_count() == 0) return OkStatus();
  ProblemListing listing;
  listing.errors_only = true;
  listing.max_shown = 5;
  listing.indent = "  ";
  std::string listed = FormatPoseFileProblems(predictions, listing);
  if (!listed.empty() && listed.back() == '\n') listed.pop_back();
  return Error{predictions.name + ": the prediction file has " +
               std::to_string(predictions.error_count()) + " error(s):\n" + listed};
}

Expected<std::optional<StatsTable>> ReadStatsIfGiven(const EvaluateOptions& options) {
  if (!options.stats_file) return std::optional<StatsTable>();
  auto table = ReadStatsTable(*options.stats_file);
  if (!table) return table.error();
  return std::optional<StatsTable>(std::move(*table));
}

Expected<IntrinsicsBySequence> ReadIntrinsicsFile(const fs::path& path) {
  Expected<std::string> text = ReadFile(path);
  if (!text) return text.error();
  return ParseIntrinsicsTable(*text, path.string());
}

// The intrinsics of every ground-truth sequence, from --intrinsics or the dataset, checked
// before any pixel work.
Expected<IntrinsicsBySequence> IntrinsicsOfTruth(const Dataset& dataset,
                                                 const std::vector<PoseRecord>& truth,
                                                 const EvaluateOptions& options) {
  IntrinsicsBySequence table;
  if (options.intrinsics_file) {
    auto parsed = ReadIntrinsicsFile(*options.intrinsics_file);
    if (!parsed) return parsed.error();
    table = std::move(*parsed);
  }
  IntrinsicsBySequence intrinsics;
  for (const PoseRecord& g : truth) {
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
  return intrinsics;
}

struct MatchedPredictions {
  std::vector<const PoseRecord*> prediction_of;  // parallel to the ground truth; null: none
  std::vector<std::size_t> predicted_indices;    // ground-truth indices with a prediction
  UnscoredPredictions unscored;
};

// Errors when no prediction matches a ground-truth frame.
Expected<MatchedPredictions> MatchPredictions(const std::vector<PoseRecord>& truth,
                                              const PoseFile& predictions, Split split) {
  std::unordered_map<FrameId, std::size_t> truth_index;
  for (std::size_t i = 0; i < truth.size(); ++i) truth_index.emplace(truth[i].frame, i);
  MatchedPredictions matched;
  matched.prediction_of.assign(truth.size(), nullptr);
  UnscoredPredictions& unscored = matched.unscored;
  for (const PoseRecord& r : predictions.records) {
    const auto it = truth_index.find(r.frame);
    if (it == truth_index.end()) {
      ++unscored.ignored;
      if (unscored.ignored_examples.size() < 5) {
        unscored.ignored_examples.push_back(r.frame.ToString());
      }
      continue;
    }
    matched.prediction_of[it->second] = &r;
  }
  for (const PoseRecord& r : predictions.non_finite) {
    if (truth_index.contains(r.frame)) {
      ++unscored.non_finite;
    } else {
      ++unscored.ignored;
    }
  }
  for (std::size_t i = 0; i < matched.prediction_of.size(); ++i) {
    if (matched.prediction_of[i]) matched.predicted_indices.push_back(i);
  }
  if (matched.predicted_indices.empty()) {
    return Error{predictions.name + ": no prediction matches a frame of the " +
                 std::string(SplitName(split)) + " split (" + std::to_string(truth.size()) +
                 " ground-truth frames" +
                 (unscored.ignored_examples.empty()
                      ? ""
                      : "; e.g. " + unscored.ignored_examples.front() + " is not in the split") +
                 ")"};
  }
  return matched;
}

Expected<std::optional<DepthStore>> OpenDepthStoreIfGiven(const EvaluateOptions& options) {
  if (!options.depth_store) return std::optional<DepthStore>();
  auto opened = DepthStore::Open(*options.depth_store);
  if (!opened) return opened.error();
  if (opened->split() != options.split) {
    return Error{options.depth_store->string() + ": the depth store holds the " +
                 std::string(SplitName(opened->split())) + " split, evaluating " +
                 std::string(SplitName(options.split))};
  }
  return std::optional<DepthStore>(std::move(*opened));
}

// Where the depth maps of the ground-truth frames come from.
struct DepthSource {
  const Dataset& dataset;
  const std::optional<DepthStore>& store;

  Status Read(const FrameId& frame, DepthImage* depth) const {
    if (store) return store->Read(frame, depth);
    if (auto s = ReadDepthPngFast(dataset.DepthPath(frame), depth); !s) {
      return Error{s.message() + " (depth map of ground-truth frame " + frame.ToString() + ")"};
    }
    return OkStatus();
  }
  std::string Name(const FrameId& frame) const {
    return store ? store->path().string() + ": frame " + frame.ToString()
                 : dataset.DepthPath(frame).string();
  }
};

// dt, dr and DCRE of one predicted frame on its depth map (read by the caller).
Expected<FrameScore> ScoreFrame(const DepthSource& source, const PoseRecord& g, const PoseRecord& p,
                                const Intrinsics& intrinsics, const DcreOptions& dcre_options,
                                const DepthImage& depth) {
  auto dcre = Dcre(depth, intrinsics, g.world_from_cam, p.world_from_cam, dcre_options);
  if (!dcre) return Error{source.Name(g.frame) + ": " + dcre.message()};
  const PoseError pose_error = ComputePoseError(g.world_from_cam, p.world_from_cam);
  FrameScore score;
  score.predicted = true;
  score.dt_m = pose_error.dt_m;
  score.dr_deg = pose_error.dr_deg;
  score.dcre = *dcre;
  score.confidence = p.confidence;
  return score;
}

// The ground-truth indices that any of the files predicts, in ground-truth order.
std::vector<std::size_t> FramesPredictedByAny(const std::vector<MatchedPredictions>& matched,
                                              std::size_t truth_frames) {
  std::vector<bool> predicted(truth_frames, false);
  for (const MatchedPredictions& m : matched) {
    for (const std::size_t i : m.predicted_indices) predicted[i] = true;
  }
  std::vector<std::size_t> indices;
  for (std::size_t i = 0; i < truth_frames; ++i) {
    if (predicted[i]) indices.push_back(i);
  }
  return indices;
}

// The scores of all ground-truth frames per file (parallel to truth; unpredicted ones stay
// default), or the first error in the order of the predicted frames. Each frame's depth map is
// read once for every file that predicts it.
Expected<std::vector<std::vector<FrameScore>>> ScoreFrames(
    tbb::task_arena& arena, const DepthSource& source, const std::vector<PoseRecord>& truth,
    const std::vector<MatchedPredictions>& matched, const IntrinsicsBySequence& intrinsics,
    const EvaluateOptions& options) {
  const std::vector<std::size_t> predicted = FramesPredictedByAny(matched, truth.size());
  std::vector<std::vector<FrameScore>> scores(matched.size(),
                                              std::vector<FrameScore>(truth.size()));
  std::vector<std::optional<Error>> errors(predicted.size());
  std::atomic<bool> failed{false};
  const DcreOptions dcre_options{options.behind_camera_counts_as_failure};
  Progress progress("eval", predicted.size(), options.quiet);
  // Per-thread depth buffer (and, in the store, per-thread read and codec buffers): no
  // allocation per frame once warm. Each thread decodes and scores its own frames, so decoding
  // overlaps the kernel across threads.
  tbb::enumerable_thread_specific<DepthImage> buffers;
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, predicted.size(), [&](std::size_t k) {
      if (failed.load(std::memory_order_relaxed)) return;
      const std::size_t i = predicted[k];
      const PoseRecord& g = truth[i];
      DepthImage& depth = buffers.local();
      if (auto s = source.Read(g.frame, &depth); !s) {
        errors[k] = s.error();
        failed = true;
        return;
      }
      for (std::size_t m = 0; m < matched.size(); ++m) {
        const PoseRecord* p = matched[m].prediction_of[i];
        if (!p) continue;
        auto score =
            ScoreFrame(source, g, *p, intrinsics.at(g.frame.sequence), dcre_options, depth);
        if (!score) {
          errors[k] = score.error();
          failed = true;
          return;
        }
        scores[m][i] = *score;
      }
      progress.Advance();
    });
  });
  for (const auto& e : errors) {
    if (e) return *e;
  }
  progress.Finish();
  return scores;
}

// The outputs of one file from its scores.
EvaluationResult ResultOf(const std::vector<PoseRecord>& truth,
                          const std::vector<FrameScore>& scores, const MatchedPredictions& matched,
                          const PoseFile& predictions, const EvaluateOptions& options,
                          const StatsTable* stats) {
  EvaluationResult result;
  for (const std::size_t i : matched.predicted_indices) {
    const FrameScore& s = scores[i];
    result.errors.push_back({truth[i].frame, s.dt_m, s.dr_deg, s.dcre, s.confidence});
  }
  EvaluationSummary summary =
      SummarizeEvaluation(truth, scores, matched.unscored, predictions, options, stats);
  result.summary = std::move(summary.json);
  result.summary_text = std::move(summary.text);
  const ConventionChecks checks =
      RunConventionChecks(predictions.records, truth, predictions.convention);
  result.warnings = ConventionWarnings(checks, predictions.convention, options.release.has_value());
  nlohmann::json warnings = nlohmann::json::array();
  for (const ConventionWarning& w : result.warnings) {
    warnings.push_back({{"code", w.code}, {"message", w.message}, {"hint", w.hint}});
  }
  result.summary["warnings"] = std::move(warnings);
  return result;
}

}  // namespace

Expected<std::vector<EvaluationResult>> EvaluateEach(const Dataset& dataset,
                                                     const std::vector<const PoseFile*>& files,
                                                     const EvaluateOptions& options) {
  for (const PoseFile* predictions : files) {
    if (auto s = CheckPredictionsUsable(*predictions); !s) return s.error();
  }
  tbb::task_arena arena =
      options.in_callers_arena
          ? tbb::task_arena(tbb::task_arena::attach{})
          : tbb::task_arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  Expected<std::vector<PoseRecord>> truth = Error{""};
  arena.execute(
      [&] { truth = LoadGroundTruth(dataset, options.split, options.ground_truth_file); });
  if (!truth) return truth.error();
  // stats.txt is parsed before any pixel work too, so a bad file fails fast.
  auto stats = ReadStatsIfGiven(options);
  if (!stats) return stats.error();
  auto intrinsics = IntrinsicsOfTruth(dataset, *truth, options);
  if (!intrinsics) return intrinsics.error();
  // The predictions refined over sequences (sequence_scores.h) are scored in the same pass.
  std::vector<std::vector<RefinedSequenceFile>> refined(files.size());
  std::vector<const PoseFile*> scored = files;
  for (std::size_t k = 0; k < files.size() && !options.sequence_lengths.empty(); ++k) {
    auto r = RefineSequenceLengths(*files[k], *truth, options.sequence_lengths);
    if (!r) return r.error();
    refined[k] = std::move(*r);
  }
  for (const auto& of_file : refined) {
    for (const RefinedSequenceFile& r : of_file) scored.push_back(&r.file);
  }
  std::vector<MatchedPredictions> matched;
  for (const PoseFile* predictions : scored) {
    auto m = MatchPredictions(*truth, *predictions, options.split);
    if (!m) return m.error();
    matched.push_back(std::move(*m));
  }
  auto store = OpenDepthStoreIfGiven(options);
  if (!store) return store.error();
  const DepthSource depth_source{dataset, *store};

  auto scores = ScoreFrames(arena, depth_source, *truth, matched, *intrinsics, options);
  if (!scores) return scores.error();

  const StatsTable* stats_table = *stats ? &**stats : nullptr;
  const ObjectAlignedOptions aligned_options{
      options.annotations_file.value_or(dataset.root() / "3RScan.json"),
      kObjectAlignedMinObjectShare, kObjectAlignedDcre, options.behind_camera_counts_as_failure,
      options.quiet, options.instance_renderer, options.ground_truth_file};
  std::vector<EvaluationResult> results;
  std::size_t next_refined = files.size();
  for (std::size_t k = 0; k < files.size(); ++k) {
    EvaluationResult result =
        ResultOf(*truth, (*scores)[k], matched[k], *files[k], options, stats_table);
    Expected<ObjectAlignedResult> aligned = Error{""};
    arena.execute([&] {
      aligned = FindObjectAlignedFailures(
          dataset, *truth, matched[k].prediction_of, (*scores)[k], *intrinsics,
          [&](const FrameId& f, DepthImage* d) { return depth_source.Read(f, d); },
          aligned_options);
    });
    if (!aligned) return aligned.error();
    AddObjectAlignedSummary(*aligned, aligned_options, options.release, result.summary,
                            result.summary_text);
    if (!options.sequence_lengths.empty()) {
      std::vector<EvaluationResult> refined_results;
      for (std::size_t r = 0; r < refined[k].size(); ++r, ++next_refined) {
        refined_results.push_back(ResultOf(*truth, (*scores)[next_refined], matched[next_refined],
                                           *scored[next_refined], options, stats_table));
      }
      SequenceScores sequences = SummarizeSequenceLengths(result, refined[k], refined_results);
      result.summary["sequences"] = std::move(sequences.json);
      result.summary_text += sequences.text;
    }
    results.push_back(std::move(result));
  }
  return results;
}

Expected<EvaluationResult> Evaluate(const Dataset& dataset, const PoseFile& predictions,
                                    const EvaluateOptions& options) {
  auto results = EvaluateEach(dataset, {&predictions}, options);
  if (!results) return results.error();
  return std::move(results->front());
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
