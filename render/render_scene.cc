#include "render/render_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "render/lane_shading.h"
#include "render/ray_trace.h"
#include "render/render_scene_state.h"
#include "render/texture_sampling.h"

namespace rio10 {
namespace {

using ray_trace::DepthMm;
using ray_trace::Hit;
using ray_trace::NearestCorner;
using texture_sampling::BilinearTexel;
using texture_sampling::RoundToByte;

std::string ValidateMesh(const Mesh& mesh) {
  const std::size_t n = mesh.vertices.size();
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max())) return "too many vertices";
  for (std::size_t i = 0; i < n; ++i) {
    if (!mesh.vertices[i].allFinite()) {
      return "vertex " + std::to_string(i) + " has a non-finite coordinate";
    }
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int index = mesh.triangles[t][k];
      if (index < 0 || static_cast<std::size_t>(index) >= n) {
        return "triangle " + std::to_string(t) + " has vertex index " + std::to_string(index) +
               " out of range (" + std::to_string(n) + " vertices)";
      }
    }
  }
  if (!mesh.corner_uvs.empty()) {
    if (mesh.corner_uvs.size() != 3 * mesh.triangles.size()) {
      return std::to_string(mesh.corner_uvs.size()) + " corner UVs for " +
             std::to_string(mesh.triangles.size()) + " triangles (need 3 per triangle)";
    }
    if (mesh.texture.empty()) return "the mesh has texture coordinates but no texture";
    if (mesh.texture.pixels.size() !=
        static_cast<std::size_t>(mesh.texture.width) * mesh.texture.height) {
      return "texture size does not match its pixel count";
    }
  }
  auto check_len = [&](std::size_t len, const char* what) -> std::string {
    if (len != 0 && len != n) {
      return std::to_string(len) + " " + what + " for " + std::to_string(n) + " vertices";
    }
    return {};
  };
  if (auto e = check_len(mesh.vertex_colors.size(), "vertex colours"); !e.empty()) return e;
  if (auto e = check_len(mesh.vertex_instance_ids.size(), "vertex instance ids"); !e.empty()) {
    return e;
  }
  if (auto e = check_len(mesh.vertex_class_ids.size(), "vertex class ids"); !e.empty()) return e;
  return {};
}

// How many SIMD lanes shade `state`'s packets (render/lane_shading.h); 0: the scalar shading.
int Lanes(const RenderSceneState& state, const RenderOptions& options) {
  const int available = lane_shading::AvailableLanes();
  if (options.ray_mode != RayMode::kPackets16 || options.shade_mode == ShadeMode::kScalar ||
      available == 0 || state.mesh.triangles.empty() ||
      !lane_shading::Addressable(state.mesh.triangles.size(), state.texture)) {
    return 0;
  }
  return options.shade_mode == ShadeMode::kAvx2Lanes ? 8 : available;
}

bool LanesApply(const RenderSceneState& state, const RenderOptions& options) {
  return Lanes(state, options) != 0;
}

// Sizes an asked image to w x h, reusing its buffer when it has the right size (zeroed when
// `zero`); empties an image not asked.
template <typename T>
void Prepare(Image<T>& image, bool asked, int w, int h, bool zero) {
  if (!asked) {
    image = Image<T>();
    return;
  }
  if (image.pixels.size() != static_cast<std::size_t>(w) * static_cast<std::size_t>(h)) {
    image = Image<T>(w, h, T{});
    return;
  }
  image.width = w;
  image.height = h;
  if (zero) std::fill(image.pixels.begin(), image.pixels.end(), T{});
}

}  // namespace

Expected<RenderScene> RenderScene::Create(const Mesh& mesh) { return Create(Mesh(mesh)); }

Expected<RenderScene> RenderScene::Create(Mesh&& mesh) {
  if (std::string why = ValidateMesh(mesh); !why.empty()) {
    return Error{"RenderScene: invalid mesh: " + why};
  }
  auto impl = std::make_unique<RenderSceneState>();
  if (mesh.labels_mesh != nullptr) {
    const Mesh& labels = *mesh.labels_mesh;
    if (labels.labels_mesh != nullptr) {
      return Error{"RenderScene: invalid mesh: its labels mesh has a labels mesh of its own"};
    }
    if (labels.vertex_instance_ids.empty() && labels.vertex_class_ids.empty()) {
      return Error{"RenderScene: invalid mesh: its labels mesh has no instance or class ids"};
    }
    Expected<RenderScene> labels_scene = Create(labels);
    if (!labels_scene.ok()) {
      return Error{"RenderScene: labels mesh: " + labels_scene.message()};
    }
    impl->labels_scene = std::make_unique<RenderScene>(std::move(*labels_scene));
  }
  impl->mesh = std::move(mesh);
  if (Status built = impl->Build(); !built.ok()) return built.error();
  return RenderScene(std::move(impl));
}

RenderScene::RenderScene(std::unique_ptr<RenderSceneState> impl)
    : impl_(std::move(impl)),
      corners_(std::make_unique<const lane_shading::CornerTables>(
          lane_shading::MakeCornerTables(impl_->mesh, impl_->index_buffer))) {}
RenderScene::RenderScene(RenderScene&&) noexcept = default;
RenderScene& RenderScene::operator=(RenderScene&&) noexcept = default;
RenderScene::~RenderScene() = default;

const Mesh& RenderScene::mesh() const { return impl_->mesh; }

RenderedFrame RenderScene::Render(const Intrinsics& intrinsics, const Pose& world_from_cam,
                                  const RenderOptions& options) const {
  RenderedFrame frame;
  Render(intrinsics, world_from_cam, options, frame);
  return frame;
}

void RenderScene::Render(const Intrinsics& intrinsics, const Pose& world_from_cam,
                         const RenderOptions& options, RenderedFrame& frame) const {
  ray_trace::MakeRayCamera(intrinsics, world_from_cam, options.near_m, options.far_m);  // throws
  const int w = intrinsics.width_px, h = intrinsics.height_px;
  // The SIMD lanes write every pixel, the scalar shading only the hits (on zeros).
  const bool lanes = LanesApply(*impl_, options);
  Prepare(frame.depth_mm, options.depth, w, h, !lanes);
  Prepare(frame.color, options.color, w, h, !lanes);
  const RenderScene* labels_scene = impl_->labels_scene.get();
  const Mesh& ids_mesh = labels_scene != nullptr ? labels_scene->mesh() : impl_->mesh;
  const bool ids_traced =
      !ids_mesh.vertex_instance_ids.empty() || !ids_mesh.vertex_class_ids.empty();
  const bool ids_zero =
      !ids_traced || !LanesApply(labels_scene != nullptr ? *labels_scene->impl_ : *impl_, options);
  Prepare(frame.instance_ids, options.instances, w, h, ids_zero);
  Prepare(frame.class_ids, options.instances && options.class_ids, w, h, ids_zero);
  Shade(intrinsics, world_from_cam, options, frame);
  if (options.instances && labels_scene != nullptr) {
    // The ids from the labels mesh's own triangles: a second ray cast, ids only.
    RenderOptions ids_only = options;
    ids_only.depth = false;
    ids_only.color = false;
    labels_scene->Shade(intrinsics, world_from_cam, ids_only, frame);
  }
}

void RenderScene::Shade(const Intrinsics& intrinsics, const Pose& world_from_cam,
                        const RenderOptions& options, RenderedFrame& frame) const {
  const ray_trace::RayCamera cam =
      ray_trace::MakeRayCamera(intrinsics, world_from_cam, options.near_m, options.far_m);
  const int w = intrinsics.width_px, h = intrinsics.height_px;
  const Mesh& mesh = impl_->mesh;
  const std::vector<unsigned>& idx = impl_->index_buffer;
  const texture_sampling::PackedTexture& texture = impl_->texture;
  const bool textured = !mesh.corner_uvs.empty();
  const bool vertex_coloured = !mesh.vertex_colors.empty();
  const bool has_instances = !mesh.vertex_instance_ids.empty();
  const bool has_classes = !mesh.vertex_class_ids.empty();
  const bool want_depth = options.depth, want_color = options.color;
  const bool want_ids =
      options.instances && impl_->labels_scene == nullptr && (has_instances || has_classes);
  const bool want_classes = options.class_ids;
  if (!want_depth && !want_color && !want_ids) return;
  const ray_trace::PixelRect rect{0, 0, w, h};
  if (const int lanes = Lanes(*impl_, options); lanes != 0) {
    lane_shading::ShadeSource source;
    if (textured) {
      source.corner_uvs = mesh.corner_uvs.front().data();
      source.texture = &texture;
    }
    if (vertex_coloured) source.corner_colors = corners_->colors.data();
    if (want_ids) source.corner_ids = corners_->ids.data();
    lane_shading::ShadeTarget target;
    target.width = w;
    if (want_depth) target.depth_mm = frame.depth_mm.pixels.data();
    if (want_color) target.color = frame.color.pixels.data();
    if (want_ids) {
      target.instance_ids = frame.instance_ids.pixels.data();
      if (options.class_ids) target.class_ids = frame.class_ids.pixels.data();
    }
    lane_shading::TracePackets(impl_->scene, cam, rect, source, target, lanes);
    return;
  }
  // The scalar shading: the reference of the SIMD lanes (eval/synth/lane_shading_test.cc).
  auto shade = [&](int col, int row, const Hit& hit) {
    const std::size_t p = static_cast<std::size_t>(row) * w + col;
    const std::uint16_t depth = DepthMm(hit.t);
    if (depth == 0) return;  // too far for 16 bits: treat as no surface everywhere
    if (want_depth) frame.depth_mm.pixels[p] = depth;
    const float w0 = 1.0f - hit.u - hit.v;
    if (want_color) {
      Rgb8 c{128, 128, 128};
      if (textured) {
        const Eigen::Vector2f* uv = &mesh.corner_uvs[3 * static_cast<std::size_t>(hit.prim)];
        const Eigen::Vector2f st = w0 * uv[0] + hit.u * uv[1] + hit.v * uv[2];
        c = BilinearTexel(texture, st.x(), st.y());
      } else if (vertex_coloured) {
        const Rgb8& a = mesh.vertex_colors[idx[3 * hit.prim]];
        const Rgb8& b = mesh.vertex_colors[idx[3 * hit.prim + 1]];
        const Rgb8& d = mesh.vertex_colors[idx[3 * hit.prim + 2]];
        auto mix = [&](std::uint8_t x, std::uint8_t y, std::uint8_t z) {
          return RoundToByte(w0 * x + hit.u * y + hit.v * z);
        };
        c = {mix(a.r, b.r, d.r), mix(a.g, b.g, d.g), mix(a.b, b.b, d.b)};
      }
      frame.color.pixels[p] = c;
    }
    if (want_ids) {
      const unsigned vertex = idx[3 * hit.prim + NearestCorner(hit.u, hit.v)];
      if (has_instances) frame.instance_ids.pixels[p] = mesh.vertex_instance_ids[vertex];
      if (has_classes && want_classes) frame.class_ids.pixels[p] = mesh.vertex_class_ids[vertex];
    }
  };
  ray_trace::Trace(impl_->scene, cam, rect, options.ray_mode, shade);
}

}  // namespace rio10
