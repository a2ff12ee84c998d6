#include "eval/stats/stats_pipeline.h"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <mutex>
#include <unordered_map>

#include "eval/dataset/depth_png.h"
#include "eval/dataset/ground_truth.h"
#include "eval/formats/pose_file.h"
#include "eval/formats/stats_writer.h"
#include "eval/stats/view_context.h"
#include "metrics/base/progress.h"
#include "metrics/change_measures.h"
#include "metrics/dcre.h"
#include "metrics/variance_of_laplacian.h"
#include "render/frame_pool.h"
#include "render/mesh_io.h"

namespace rio10 {
namespace fs = std::filesystem;

Expected<ChangeStats> ComputeFrameStats(const StatsSceneInputs& scene,
                                        const StatsFrameInputs& frame,
                                        PoseNoveltyStats* novelty_stats) {
  if (scene.scan == nullptr || scene.reference == nullptr) {
    throw std::invalid_argument("ComputeFrameStats: render scenes missing");
  }
  const DepthImage& depth = frame.depth_mm;
  if (depth.empty()) return Error{"the rendered depth map is empty"};
  const Intrinsics k = IntrinsicsForDepth(scene.intrinsics, depth.width, depth.height);
  RenderOptions render;
  render.depth = true;
  render.color = true;
  render.instances = true;
  render.class_ids = false;  // SemanticChange reads the instance ids only
  // The two renders reuse buffers of earlier frames (no fresh 4.7 MB per render to fault in).
  static RenderedFramePool frames(16);
  const RenderedFramePool::Lease own_lease = frames.Take(), ref_lease = frames.Take();
  RenderedFrame& own = own_lease.frame();
  RenderedFrame& ref = ref_lease.frame();
  scene.scan->Render(k, frame.world_from_cam, render, own);
  scene.reference->Render(k, frame.world_from_cam, render, ref);

  ChangeStats stats;
  const ColorChange color_change = NssdAndNccoeff(own.color, ref.color);
  stats.nssd = color_change.nssd;
  stats.nccoeff = color_change.nccoeff;
  stats.semantic_change = SemanticChange(own.instance_ids, ref.instance_ids);
  stats.geometric_change = GeometricChangeMm(own.depth_mm, ref.depth_mm);
  stats.vol = VarianceOfLaplacianOfColor(frame.color);
  const auto context = ViewContext(depth, scene.intrinsics);
  if (!context) return context.error();
  stats.context = context->volume_m3;
  const auto novelty = PoseNoveltyPx(depth, scene.intrinsics, frame.world_from_cam,
                                     scene.training_world_from_cam, {}, novelty_stats);
  if (!novelty) return novelty.error();
  stats.pose_novelty = *novelty;
  return stats;
}

Expected<Mesh> LoadSequenceMesh(const Dataset& dataset, SequenceId sequence) {
  const fs::path dir = dataset.ModelDir(sequence);
  auto mesh = ReadObjMesh(dir / "mesh.obj");
  if (!mesh) return mesh.error();
  const auto labels = ReadPlyLabels(dir / "labels.ply");
  if (!labels) return labels.error();
  auto unmatched = AttachLabels(*mesh, *labels);
  if (!unmatched) return unmatched.error();
  return mesh;
}

Expected<std::vector<SequenceId>> ResolveStatsSelection(const Dataset& dataset,
                                                        const std::vector<std::string>& selection) {
  std::vector<SequenceId> sequences;
  auto add = [&](SequenceId s) {
    if (std::find(sequences.begin(), sequences.end(), s) == sequences.end()) {
      sequences.push_back(s);
    }
  };
  if (selection.empty()) return Error{"no split or sequence selected"};
  for (const std::string& entry : selection) {
    if (const auto split = ParseSplit(entry)) {
      for (const SequenceId s : dataset.benchmark().Sequences(*split)) add(s);
      continue;
    }
    std::string why;
    const auto sequence = ParseSequenceId(entry, &why);
    if (!sequence) {
      return Error{"'" + entry + "' is neither a split (val, test, train) nor a sequence id (" +
                   why + ")"};
    }
    if (!dataset.benchmark().TrainOf(*sequence)) {
      return Error{entry + ": the benchmark definition does not list this sequence"};
    }
    add(*sequence);
  }
  return sequences;
}

namespace {

using PosesByFrame = std::unordered_map<FrameId, Pose>;

// The query poses of --ground-truth (empty without it).
Expected<PosesByFrame> ReadGivenPoses(const StatsOptions& options,
                                      const std::vector<SequenceId>& sequences) {
  PosesByFrame given_poses;
  if (!options.ground_truth) return given_poses;
  auto truth = ReadGroundTruthFile(*options.ground_truth, sequences, "the selected sequences");
  if (!truth) return truth.error();
  for (const PoseRecord& record : *truth) given_poses[record.frame] = record.world_from_cam;
  return given_poses;
}

struct PendingSequence {
  SequenceId sequence;
  std::vector<FrameId> frames;  // not yet in the output
};

// The frames of each sequence not yet in the output; counts selected and skipped frames.
Expected<std::vector<PendingSequence>> PendingFrames(const Dataset& dataset,
                                                     const std::vector<SequenceId>& sequences,
                                                     const StatsOptions& options,
                                                     const StatsWriter& writer,
                                                     StatsSummary& summary) {
  std::vector<PendingSequence> pending;
  for (const SequenceId sequence : sequences) {
    auto frames = dataset.ListFrames(sequence);
    if (!frames) return frames.error();
    std::vector<FrameId> remaining;
    for (const FrameId& frame : *frames) {
      if (options.include_frame && !options.include_frame(frame)) continue;
      ++summary.frames;
      if (writer.HasFrame(frame)) {
        ++summary.skipped;
      } else {
        remaining.push_back(frame);
      }
    }
    if (!remaining.empty()) pending.push_back({sequence, std::move(remaining)});
  }
  return pending;
}

Expected<std::vector<Pose>> TrainingPoses(const Dataset& dataset, SequenceId train) {
  auto frames = dataset.ListFrames(train);
  if (!frames) return frames.error();
  std::vector<Pose> poses;
  poses.reserve(frames->size());
  for (const FrameId& frame : *frames) {
    auto pose = ReadPoseMatrixFile(dataset.PosePath(frame));
    if (!pose) return Error{"training pose of " + frame.ToString() + ": " + pose.message()};
    poses.push_back(*pose);
  }
  return poses;
}

Expected<std::unique_ptr<RenderScene>> BuildScene(const Dataset& dataset, SequenceId sequence) {
  auto mesh = LoadSequenceMesh(dataset, sequence);
  if (!mesh) return mesh.error();
  auto scene = RenderScene::Create(*mesh);
  if (!scene) return Error{dataset.ModelDir(sequence).string() + ": " + scene.message()};
  return std::make_unique<RenderScene>(std::move(*scene));
}

// One sequence's loaded context (render scenes shared by the threads).
struct LoadedSequence {
  std::unique_ptr<RenderScene> scan, reference;  // reference: null when the scan is M_0
  StatsSceneInputs inputs;                       // points into scan and reference
};

Expected<LoadedSequence> LoadSequence(const Dataset& dataset, SequenceId sequence) {
  const SequenceId train = *dataset.benchmark().TrainOf(sequence);
  auto intrinsics = dataset.IntrinsicsOf(sequence);
  if (!intrinsics) return intrinsics.error();
  auto training = TrainingPoses(dataset, train);
  if (!training) return training.error();
  if (training->empty()) return Error{train.ToString() + ": no training pose"};
  auto scan = BuildScene(dataset, sequence);
  if (!scan) return scan.error();
  LoadedSequence loaded;
  loaded.scan = std::move(*scan);
  if (train != sequence) {
    auto built = BuildScene(dataset, train);
    if (!built) return built.error();
    loaded.reference = std::move(*built);
  }
  const RenderScene* reference = loaded.reference ? loaded.reference.get() : loaded.scan.get();
  loaded.inputs = StatsSceneInputs{loaded.scan.get(), reference, *intrinsics, std::move(*training)};
  return loaded;
}

// A frame's statistics from its pose (given or pose.txt), rendered depth and colour image;
// errors name the frame.
Expected<ChangeStats> StatsOfFrame(const Dataset& dataset, const PosesByFrame& given_poses,
                                   const StatsOptions& options, const StatsSceneInputs& scene,
                                   const FrameId& frame) {
  auto fail = [&](const std::string& message) { return Error{frame.ToString() + ": " + message}; };
  StatsFrameInputs in;
  if (const auto it = given_poses.find(frame); it != given_poses.end()) {
    in.world_from_cam = it->second;
  } else {
    auto pose = ReadPoseMatrixFile(dataset.PosePath(frame));
    if (!pose) {
      return fail(pose.message() + (options.ground_truth
                                        ? " (and not in " + options.ground_truth->string() + ")"
                                        : " (hidden poses: pass --ground-truth FILE)"));
    }
    in.world_from_cam = *pose;
  }
  // The file's bytes go through a buffer kept per thread (depth_png.h), not a fresh one a frame.
  if (Status depth = ReadDepthPngFast(dataset.DepthPath(frame), &in.depth_mm); !depth) {
    return fail(depth.message());
  }
  auto color = ReadColorImage(dataset.ColorPath(frame));
  if (!color) return fail(color.message());
  in.color = std::move(*color);
  auto stats = ComputeFrameStats(scene, in);
  if (!stats) return fail(stats.message());
  return stats;
}

// Everything one run shares between the batches.
struct StatsRun {
  const Dataset& dataset;
  const StatsOptions& options;
  const PosesByFrame& given_poses;
  tbb::task_arena& arena;
  Progress& progress;
  StatsWriter& writer;
};

// Computes frames[begin, end) in parallel and appends the good rows; the first error (in frame
// order) after the append, naming where the rows are kept.
Status ComputeBatch(const StatsRun& run, const StatsSceneInputs& scene,
                    const std::vector<FrameId>& frames, std::size_t begin, std::size_t end,
                    StatsSummary& summary) {
  std::vector<std::optional<Expected<ChangeStats>>> results(end - begin);
  run.arena.execute([&] {
    tbb::parallel_for(begin, end, [&](std::size_t i) {
      results[i - begin] =
          StatsOfFrame(run.dataset, run.given_poses, run.options, scene, frames[i]);
      if (results[i - begin]->ok()) run.progress.Advance();
    });
  });
  std::vector<std::pair<FrameId, ChangeStats>> rows;
  const Error* first_error = nullptr;
  for (std::size_t i = begin; i < end; ++i) {
    const auto& result = results[i - begin];
    if (result->ok()) {
      rows.emplace_back(frames[i], **result);
    } else if (first_error == nullptr) {
      first_error = &result->error();
    }
  }
  if (auto s = run.writer.Append(rows); !s) return s.error();
  summary.computed += rows.size();
  if (first_error != nullptr) {
    return Error{first_error->message + " (" + std::to_string(run.writer.size()) +
                 " rows kept in " + run.writer.partial_path().string() + "; rerun to resume)"};
  }
  return OkStatus();
}

}  // namespace

Expected<StatsSummary> ComputeStatsFile(const StatsOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  auto dataset = Dataset::Open(options.data_root);
  if (!dataset) return dataset.error();
  auto sequences = ResolveStatsSelection(*dataset, options.selection);
  if (!sequences) return sequences.error();
  auto given_poses = ReadGivenPoses(options, *sequences);
  if (!given_poses) return given_poses.error();
  auto writer = StatsWriter::Open(options.out_path, options.file_preamble);
  if (!writer) return writer.error();
  StatsSummary summary;
  summary.repaired_torn_line = writer->repaired_torn_line();
  auto pending = PendingFrames(*dataset, *sequences, options, *writer, summary);
  if (!pending) return pending.error();

  std::size_t total_pending = 0;
  for (const PendingSequence& sequence : *pending) total_pending += sequence.frames.size();
  const int threads = options.jobs > 0 ? options.jobs : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads);
  Progress progress("stats", total_pending, options.quiet);
  const StatsRun run{*dataset, options, *given_poses, arena, progress, *writer};
  const std::size_t batch = std::max<std::size_t>(options.batch_frames, 1);
  for (const auto& [sequence, frames] : *pending) {
    auto loaded = LoadSequence(*dataset, sequence);
    if (!loaded) return loaded.error();
    for (std::size_t begin = 0; begin < frames.size(); begin += batch) {
      const std::size_t end = std::min(frames.size(), begin + batch);
      if (auto s = ComputeBatch(run, loaded->inputs, frames, begin, end, summary); !s) {
        return s.error();
      }
    }
  }
  progress.Finish();
  if (auto s = writer->Finish(); !s) return s.error();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace rio10
