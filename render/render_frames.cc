#include "render/render_frames.h"

#include <tbb/parallel_for.h>

#include <atomic>
#include <cstdio>
#include <mutex>
#include <optional>

#include "metrics/base/file_io.h"
#include "render/image_writers.h"

namespace rio10 {

Expected<RenderOutputs> ParseRenderOutputs(std::string_view list) {
  RenderOutputs outputs;
  outputs.depth = false;
  std::size_t start = 0;
  bool any = false;
  while (start <= list.size()) {
    std::size_t end = list.find(',', start);
    if (end == std::string_view::npos) end = list.size();
    const std::string_view item = list.substr(start, end - start);
    if (item == "depth") {
      outputs.depth = true;
    } else if (item == "color" || item == "colour") {
      outputs.color = true;
    } else if (item == "instances") {
      outputs.instances = true;
    } else if (item == "visibility") {
      outputs.visibility = true;
    } else {
      return Error{"unknown output '" + std::string(item) +
                   "' (choose from depth,color,instances,visibility)"};
    }
    any = true;
    start = end + 1;
  }
  if (!any) return Error{"no output chosen (depth,color,instances,visibility)"};
  return outputs;
}

std::filesystem::path RenderedPath(const std::filesystem::path& dir, std::string_view name,
                                   std::string_view kind_and_extension) {
  return dir / (std::string(name) + ".rendered." + std::string(kind_and_extension));
}

std::string FormatVisibilityTable(const std::vector<InstanceVisibility>& rows) {
  std::string out =
      "# instance_id class_id visible_px min_col min_row max_col max_row wide_fov_px truncation "
      "alone_px occlusion\n";
  char line[256];
  for (const InstanceVisibility& v : rows) {
    std::snprintf(line, sizeof(line), "%u %u %d %d %d %d %d %d %.6f %d %.6f\n",
                  static_cast<unsigned>(v.instance_id), static_cast<unsigned>(v.class_id),
                  v.visible_px, v.min_col, v.min_row, v.max_col, v.max_row, v.wide_fov_px,
                  v.truncation_ratio, v.alone_px, v.occlusion_ratio);
    out += line;
  }
  return out;
}

Expected<RenderJobSummary> RenderFramesToFolder(const RenderScene& scene,
                                                const std::vector<FrameToRender>& frames,
                                                const RenderOutputs& outputs,
                                                const RenderOptions& options,
                                                const std::filesystem::path& out_dir,
                                                const std::function<void()>& frame_done) {
  RenderOptions render_options = options;
  render_options.depth = outputs.depth;
  render_options.color = outputs.color;
  render_options.instances = outputs.instances || outputs.visibility;
  std::atomic<bool> failed{false};
  std::atomic<std::size_t> files{0}, done{0};
  std::mutex error_mutex;
  std::optional<Error> first_error;
  auto fail = [&](const Error& e) {
    std::lock_guard<std::mutex> lock(error_mutex);
    if (!first_error) first_error = e;
    failed = true;
  };
  tbb::parallel_for(std::size_t{0}, frames.size(), [&](std::size_t i) {
    if (failed) return;
    const FrameToRender& job = frames[i];
    const RenderedFrame frame = scene.Render(job.intrinsics, job.world_from_cam, render_options);
    auto write = [&](Status s) {
      if (!s.ok()) {
        fail(s.error());
        return false;
      }
      ++files;
      return true;
    };
    if (outputs.depth &&
        !write(WritePng16(RenderedPath(out_dir, job.name, "depth.png"), frame.depth_mm))) {
      return;
    }
    if (outputs.color &&
        !write(WriteColorImage(RenderedPath(out_dir, job.name, "color" + outputs.color_extension),
                               frame.color, outputs.jpeg_quality))) {
      return;
    }
    if (outputs.instances && outputs.semantics_names) {
      if (!write(WritePng16(out_dir / (job.name + ".instances.png"), frame.instance_ids))) return;
    } else if (outputs.instances) {
      if (!write(
              WritePng16(RenderedPath(out_dir, job.name, "instances.png"), frame.instance_ids)) ||
          !write(WritePng16(RenderedPath(out_dir, job.name, "classes.png"), frame.class_ids))) {
        return;
      }
    }
    if (outputs.visibility) {
      const std::vector<InstanceVisibility> table =
          scene.Visibility(job.intrinsics, job.world_from_cam, render_options, &frame);
      if (!write(WriteFileAtomically(RenderedPath(out_dir, job.name, "visibility.txt"),
                                     FormatVisibilityTable(table)))) {
        return;
      }
    }
    ++done;
    if (frame_done) frame_done();
  });
  if (first_error) return *first_error;
  return RenderJobSummary{done.load(), files.load()};
}

}  // namespace rio10
