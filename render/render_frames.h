// Renders many frames of one mesh to files (names: docs/FORMATS.md#meshes-and-rendered-views):
//   DIR/<name>.rendered.depth.png        16-bit, camera z in mm, 0 = no surface
//   DIR/<name>.rendered.color.jpg|png    8-bit RGB (texture or vertex colour)
//   DIR/<name>.rendered.instances.png    16-bit instance ids, 0 = none (or
//   DIR/<name>.instances.png) DIR/<name>.rendered.classes.png      16-bit class ids, 0 = none (with
//   instances) DIR/<name>.rendered.visibility.txt   per-instance visibility table
//   (FormatVisibilityTable)
// where <name> is a frame id such as "seq01_02/frame-000007" (a sub-folder per sequence).
// Frames run in parallel (TBB), each frame's tiles too.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "metrics/base/expected.h"
#include "metrics/camera.h"
#include "render/render_scene.h"

namespace rio10 {

struct RenderOutputs {
  bool depth = true;
  bool color = false;
  bool instances = false;
  bool visibility = false;
  // Instance images as DIR/<name>.instances.png (the semantics/ name the evaluation reads,
  // docs/METRICS.md "Object-aligned failures"), without the classes image.
  bool semantics_names = false;
  std::string color_extension = ".jpg";  // ".jpg" or ".png"
  int jpeg_quality = 95;
};
// "depth,color,instances,visibility" (any non-empty subset, any order).
Expected<RenderOutputs> ParseRenderOutputs(std::string_view list);

struct FrameToRender {
  std::string name;  // output name relative to the folder, e.g. "seq01_02/frame-000007"
  Intrinsics intrinsics;
  Pose world_from_cam;
};

// DIR/<name>.rendered.<kind_and_extension>, e.g. kind_and_extension = "depth.png".
std::filesystem::path RenderedPath(const std::filesystem::path& dir, std::string_view name,
                                   std::string_view kind_and_extension);

// One line per instance after a '#' header line naming the columns:
// instance_id class_id visible_px min_col min_row max_col max_row wide_fov_px truncation
// alone_px occlusion   (ratios with 6 decimals; see InstanceVisibility for the definitions).
std::string FormatVisibilityTable(const std::vector<InstanceVisibility>& rows);

struct RenderJobSummary {
  std::size_t frames = 0;
  std::size_t files = 0;
};

// Renders and writes every frame; `frame_done` (optional, thread-safe) is called after each
// frame. Stops at the first failure (a file that cannot be written) and returns it.
Expected<RenderJobSummary> RenderFramesToFolder(const RenderScene& scene,
                                                const std::vector<FrameToRender>& frames,
                                                const RenderOutputs& outputs,
                                                const RenderOptions& options,
                                                const std::filesystem::path& out_dir,
                                                const std::function<void()>& frame_done = {});

}  // namespace rio10
