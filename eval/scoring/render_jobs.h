// `rio10 render` as one library call (docs/FORMATS.md#meshes-and-rendered-views): the frames to
// render (names, intrinsics, camera-to-world poses) from a pose file or a sequence folder, the mesh
// with its labels, then render/render_frames.h writes OUT/<frame id>.rendered.*. Here, not in
// eval/dataset/, because the frames are render/'s FrameToRender and eval/dataset/ does not link
// render/.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <vector>

#include "eval/formats/frame_id.h"
#include "metrics/base/expected.h"
#include "metrics/camera.h"
#include "render/mesh_io.h"
#include "render/render_frames.h"
#include "render/render_scene.h"

namespace rio10 {

struct RenderJob {
  std::filesystem::path mesh_path;  // mesh.obj (with MTL and texture) or .ply
  std::filesystem::path
      labels_path;  // optional labels.ply: ids from its triangles (render/mesh_io.h)
  PlyLabelNames label_names;
  double max_label_distance_m = 0.02;  // farther mesh vertices get id 0
  // Exactly one of the two: a pose file (frame_id qw qx qy qz tx ty tz, camera-to-world) or a
  // folder of frame-NNNNNN.pose.txt 4x4 matrices.
  std::filesystem::path poses_path;
  std::filesystem::path sequence_dir;
  std::optional<Intrinsics> intrinsics;  // for every frame, in pixels of width_px x height_px
  // Official intrinsics of this sequence (scaled to width_px) and the frame names of
  // sequence_dir. Without either, each pose-file frame uses its own sequence's intrinsics.
  std::optional<SequenceId> sequence;
  int width_px = kRio10ImageWidthPx;
  int height_px = kRio10ImageHeightPx;
  RenderOutputs outputs;
  RenderOptions options;
  std::filesystem::path out_dir;
  bool quiet = false;  // no progress line
};

struct RenderJobReport {
  RenderJobSummary summary;
  std::size_t triangles = 0;
  double seconds = 0;  // mesh loading and rendering
};

// The sequence a folder is named after: the folder itself (seqXX_YY) or its parent.
std::optional<SequenceId> SequenceOfFolder(const std::filesystem::path& dir);

// Prints the pose file's problems and the count of skipped NaN/Inf poses to stderr.
Expected<std::vector<FrameToRender>> FramesFromPoseFile(const RenderJob& job);
// Frames in index order; named seqXX_YY/frame-NNNNNN when the sequence is known (job.sequence
// or the folder name), else frame-NNNNNN.
Expected<std::vector<FrameToRender>> FramesFromSequenceFolder(const RenderJob& job);

// The mesh with the labels of job.labels_path attached; warns on stderr about unmatched
// vertices and about instance outputs of a mesh without instance ids.
Expected<RenderScene> LoadLabelledScene(const RenderJob& job);

// Frames, scene, then every frame rendered to job.out_dir (progress line unless quiet).
Expected<RenderJobReport> RunRenderJob(const RenderJob& job);

}  // namespace rio10
