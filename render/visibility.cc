// RenderScene::Visibility of render/render_scene.h: per visible instance its pixels and box,
// truncation (a render with twice the field of view) and occlusion (the instance alone).
#include <atomic>
#include <cmath>
#include <limits>
#include <map>

#include "render/ray_trace.h"
#include "render/render_scene_state.h"

namespace rio10 {
namespace {

using ray_trace::DepthMm;
using ray_trace::Hit;
using ray_trace::MakeRayCamera;
using ray_trace::PixelRect;
using ray_trace::RayCamera;
using ray_trace::Trace;

// Visible pixels and inclusive boxes of each instance id in `instance_ids`.
std::map<std::uint16_t, InstanceVisibility> VisibleInstances(const InstanceImage& instance_ids) {
  std::map<std::uint16_t, InstanceVisibility> rows;
  for (int row = 0; row < instance_ids.height; ++row) {
    for (int col = 0; col < instance_ids.width; ++col) {
      const std::uint16_t id = instance_ids.at(col, row);
      if (id == 0) continue;
      auto [it, inserted] = rows.try_emplace(id);
      InstanceVisibility& v = it->second;
      if (inserted) {
        v.instance_id = id;
        v.min_col = v.max_col = col;
        v.min_row = v.max_row = row;
      }
      ++v.visible_px;
      v.min_col = std::min(v.min_col, col);
      v.max_col = std::max(v.max_col, col);
      v.min_row = std::min(v.min_row, row);
      v.max_row = std::max(v.max_row, row);
    }
  }
  return rows;
}

// Truncation: a 2W x 2H render at the same angular resolution, centred on the image.
void MeasureTruncation(const RenderSceneState& impl, const Intrinsics& intrinsics,
                       const Pose& world_from_cam, const RenderOptions& options,
                       std::map<std::uint16_t, InstanceVisibility>& rows) {
  const int w = intrinsics.width_px, h = intrinsics.height_px;
  const Intrinsics wide{intrinsics.fx,         intrinsics.fy, intrinsics.cx + w / 2,
                        intrinsics.cy + h / 2, 2 * w,         2 * h};
  const RayCamera cam = MakeRayCamera(wide, world_from_cam, options.near_m, options.far_m);
  Image<std::uint16_t> wide_ids(wide.width_px, wide.height_px, 0);
  Trace(impl.scene, cam, PixelRect{0, 0, wide.width_px, wide.height_px}, options.ray_mode,
        [&](int col, int row, const Hit& hit) {
          if (DepthMm(hit.t) == 0) return;
          wide_ids.at(col, row) = impl.InstanceOf(hit.prim, hit.u, hit.v);
        });
  std::map<std::uint16_t, int> inner_px;
  for (int row = 0; row < wide.height_px; ++row) {
    for (int col = 0; col < wide.width_px; ++col) {
      const std::uint16_t id = wide_ids.at(col, row);
      if (id == 0) continue;
      auto it = rows.find(id);
      if (it == rows.end()) continue;
      ++it->second.wide_fov_px;
      const int c = col - w / 2, r = row - h / 2;
      if (c >= 0 && c < w && r >= 0 && r < h) ++inner_px[id];
    }
  }
  for (auto& [id, v] : rows) {
    v.truncation_ratio = v.wide_fov_px > 0 ? static_cast<double>(inner_px[id]) / v.wide_fov_px : 0;
  }
}

// The pixel box (clipped to the image, one pixel of margin) that the triangles of `inst`
// project to; the whole image when a vertex is nearer than near_m.
PixelRect InstancePixelRect(const RenderSceneState& impl,
                            const RenderSceneState::InstanceScene& inst,
                            const Intrinsics& intrinsics, const Eigen::Isometry3d& cam_from_world,
                            double near_m) {
  const int w = intrinsics.width_px, h = intrinsics.height_px;
  PixelRect rect{0, 0, w, h};
  bool behind = false;
  double min_c = std::numeric_limits<double>::infinity(), min_r = min_c;
  double max_c = -min_c, max_r = -min_c;
  for (unsigned t : inst.triangles) {
    for (int k = 0; k < 3 && !behind; ++k) {
      const Eigen::Vector3d p =
          cam_from_world * impl.mesh.vertices[impl.index_buffer[3 * t + k]].cast<double>();
      if (p.z() < near_m) {
        behind = true;
        break;
      }
      const Eigen::Vector2d px = intrinsics.Project(p);
      min_c = std::min(min_c, px.x());
      max_c = std::max(max_c, px.x());
      min_r = std::min(min_r, px.y());
      max_r = std::max(max_r, px.y());
    }
    if (behind) break;
  }
  if (!behind) {
    rect.col0 = std::max(0, static_cast<int>(std::floor(min_c)) - 1);
    rect.row0 = std::max(0, static_cast<int>(std::floor(min_r)) - 1);
    rect.col1 = std::min(w, static_cast<int>(std::ceil(max_c)) + 2);
    rect.row1 = std::min(h, static_cast<int>(std::ceil(max_r)) + 2);
  }
  return rect;
}

// Pixels of the instance in a render of the instance alone over `rect`.
int AlonePixels(const RenderSceneState& impl, const RenderSceneState::InstanceScene& inst,
                std::uint16_t id, const RayCamera& cam, const PixelRect& rect, RayMode mode) {
  std::atomic<int> alone{0};
  Trace(inst.scene, cam, rect, mode, [&](int, int, const Hit& hit) {
    if (DepthMm(hit.t) == 0) return;
    if (impl.InstanceOf(inst.triangles[hit.prim], hit.u, hit.v) == id) {
      alone.fetch_add(1, std::memory_order_relaxed);
    }
  });
  return alone.load();
}

}  // namespace

std::vector<InstanceVisibility> RenderScene::Visibility(const Intrinsics& intrinsics,
                                                        const Pose& world_from_cam,
                                                        const RenderOptions& options,
                                                        const RenderedFrame* frame) const {
  if (impl_->labels_scene != nullptr) {
    return impl_->labels_scene->Visibility(intrinsics, world_from_cam, options, frame);
  }
  std::vector<InstanceVisibility> table;
  if (impl_->mesh.vertex_instance_ids.empty()) return table;
  const int w = intrinsics.width_px, h = intrinsics.height_px;
  RenderedFrame own;
  if (frame == nullptr || frame->instance_ids.width != w || frame->instance_ids.height != h) {
    RenderOptions ids_only = options;
    ids_only.depth = false;
    ids_only.color = false;
    ids_only.instances = true;
    own = Render(intrinsics, world_from_cam, ids_only);
    frame = &own;
  }
  std::map<std::uint16_t, InstanceVisibility> rows = VisibleInstances(frame->instance_ids);
  if (rows.empty()) return table;
  MeasureTruncation(*impl_, intrinsics, world_from_cam, options, rows);

  // Occlusion: each visible instance alone, traced only over the box its triangles project to.
  const RayCamera cam = MakeRayCamera(intrinsics, world_from_cam, options.near_m, options.far_m);
  const Eigen::Isometry3d cam_from_world = world_from_cam.Inverse().WorldFromCam();
  for (auto& [id, v] : rows) {
    auto inst_it = impl_->instances.find(id);
    if (inst_it == impl_->instances.end()) continue;
    const RenderSceneState::InstanceScene& inst = inst_it->second;
    v.class_id = inst.class_id;
    const PixelRect rect =
        InstancePixelRect(*impl_, inst, intrinsics, cam_from_world, options.near_m);
    v.alone_px = std::max(AlonePixels(*impl_, inst, id, cam, rect, options.ray_mode), v.visible_px);
  }
  table.reserve(rows.size());
  for (auto& [id, v] : rows) {
    v.occlusion_ratio = v.alone_px > 0 ? static_cast<double>(v.visible_px) / v.alone_px : 0;
    table.push_back(v);
  }
  return table;
}

}  // namespace rio10
