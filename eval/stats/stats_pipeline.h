// `rio10 stats`: regenerates stats.txt (docs/METRICS.md) for the frames of validation/test
// sequences of a dataset on disk (eval/dataset/dataset.h). Per query frame with pose P:
//   renders of the scan's own mesh M_s (ROOT/models/seqXX_YY) and of the reference mesh M_0
//   (the scene's training sequence), same P and K, at the size of the frame's rendered depth
//   map (K scaled as DCRE does): NSSD, NCCOEFF, SemanticChange, GeometricChange
//   (metrics/change_measures.h);
//   VoL of the real colour image (frame-NNNNNN.color.jpg, metrics/variance_of_laplacian.h);
//   Context from the dataset's rendered depth (frame-NNNNNN.rendered.depth.png,
//   eval/stats/view_context.h);
//   PoseNovelity of that depth against every training pose (metrics/pose_novelty.h).
// Frames run in parallel (TBB); each sequence's two render scenes are built once and shared.
// Output through StatsWriter (eval/formats/stats_writer.h): resumable, never half-written.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "eval/dataset/dataset.h"
#include "metrics/base/expected.h"
#include "metrics/base/image.h"
#include "metrics/camera.h"
#include "metrics/challenge_filters.h"
#include "metrics/pose_novelty.h"
#include "render/render_scene.h"

namespace rio10 {

// What one frame's statistics need, already loaded.
struct StatsSceneInputs {
  const RenderScene* scan = nullptr;       // M_s
  const RenderScene* reference = nullptr;  // M_0
  Intrinsics intrinsics;                   // the sequence's, any image size
  std::vector<Pose> training_world_from_cam;
};
struct StatsFrameInputs {
  Pose world_from_cam;
  DepthImage depth_mm;  // the dataset's rendered depth of the frame (sets the render size)
  ColorImage color;     // the real colour image (VoL)
};

// All seven statistics of one frame. Errors: empty depth map (no valid pixel: a data error),
// Qhull failure.
Expected<ChangeStats> ComputeFrameStats(const StatsSceneInputs& scene,
                                        const StatsFrameInputs& frame,
                                        PoseNoveltyStats* novelty_stats = nullptr);

// A sequence's mesh for the change renders: models/seqXX_YY/mesh.obj (texture) with the ids of
// models/seqXX_YY/labels.ply by the label rule of render/mesh_io.h AttachLabels (rendered from
// labels.ply's own triangles; one ray cast when both are the same surface).
Expected<Mesh> LoadSequenceMesh(const Dataset& dataset, SequenceId sequence);

struct StatsOptions {
  std::filesystem::path data_root;
  // "val", "test" (every sequence of that split), "train", or sequence ids "seqXX_YY".
  std::vector<std::string> selection;
  std::filesystem::path out_path;
  // Pose file (docs/FORMATS.md#pose-files, camera-to-world) with the query poses, for sequences
  // whose pose.txt files are hidden (the test split); else the frames' pose.txt files are used.
  std::optional<std::filesystem::path> ground_truth;
  int jobs = 0;  // threads; 0 = all cores
  bool quiet = false;
  std::size_t batch_frames = 32;  // rows per fsync'd append
  // When set, only the frames it accepts (a shard's slice, eval/stats/stats_shards.h).
  std::function<bool(const FrameId&)> include_frame;
  // '#' lines above OUT's header (a shard's header); an existing OUT must start with the same.
  std::string file_preamble;
};

struct StatsSummary {
  std::size_t frames = 0;    // frames selected
  std::size_t skipped = 0;   // already in the output (resumed)
  std::size_t computed = 0;  // computed by this run
  bool repaired_torn_line = false;
  double seconds = 0;
};

// The selection in benchmark order, without duplicates. Errors name the bad entry.
Expected<std::vector<SequenceId>> ResolveStatsSelection(const Dataset& dataset,
                                                        const std::vector<std::string>& selection);

// Computes stats.txt for the selection (the pipeline of `rio10 stats`); on failure the rows
// computed so far stay in OUT.partial for a rerun.
Expected<StatsSummary> ComputeStatsFile(const StatsOptions& options);

}  // namespace rio10
