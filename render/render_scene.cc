#include "render/render_scene.h"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <xmmintrin.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>

namespace rio10 {
namespace {

constexpr int kTilePx = 8;  // tiles of 8x8 pixels = four 16-ray packets
constexpr int kPacketCols = 8, kPacketRows = 16 / kPacketCols;  // 8x2 (4x4 measured no faster)

// Flush denormals to zero on the calling render thread (Embree's recommendation) and restore
// the caller's floating-point mode afterwards, so other work on the same TBB worker is unaffected.
class FlushDenormalsScope {
 public:
  FlushDenormalsScope() : saved_(_mm_getcsr()) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  }
  ~FlushDenormalsScope() { _mm_setcsr(saved_); }
  FlushDenormalsScope(const FlushDenormalsScope&) = delete;
  FlushDenormalsScope& operator=(const FlushDenormalsScope&) = delete;

 private:
  unsigned int saved_;
};

// A pixel rectangle [col0, col1) x [row0, row1).
struct PixelRect {
  int col0 = 0, row0 = 0, col1 = 0, row1 = 0;
  bool empty() const { return col1 <= col0 || row1 <= row0; }
};

// What the shading callbacks get for a pixel that hit something.
struct Hit {
  float t = 0;  // camera z in metres (the ray direction has camera z = 1)
  unsigned prim = 0;
  float u = 0, v = 0;
};

// The camera as float constants for ray generation: direction in world of pixel (col, row) is
// col * dir_col + row * dir_row + dir_base.
struct RayCamera {
  float org[3];
  float dir_col[3], dir_row[3], dir_base[3];
  float near_m, far_m;
};

RayCamera MakeRayCamera(const Intrinsics& k, const Pose& world_from_cam, double near_m,
                        double far_m) {
  if (!(k.fx > 0) || !(k.fy > 0) || k.width_px <= 0 || k.height_px <= 0) {
    throw std::invalid_argument("RenderScene: focal lengths and image size must be positive");
  }
  if (!(near_m >= 0) || !(far_m > near_m)) {
    throw std::invalid_argument("RenderScene: need 0 <= near_m < far_m");
  }
  const Eigen::Matrix3d r = world_from_cam.rotation.normalized().toRotationMatrix();
  // Camera direction ((col - cx) / fx, (row - cy) / fy, 1) rotated into the world.
  const Eigen::Vector3d d_col = r.col(0) / k.fx;
  const Eigen::Vector3d d_row = r.col(1) / k.fy;
  const Eigen::Vector3d d_base = r.col(2) - r.col(0) * (k.cx / k.fx) - r.col(1) * (k.cy / k.fy);
  RayCamera cam{};
  for (int i = 0; i < 3; ++i) {
    cam.org[i] = static_cast<float>(world_from_cam.translation[i]);
    cam.dir_col[i] = static_cast<float>(d_col[i]);
    cam.dir_row[i] = static_cast<float>(d_row[i]);
    cam.dir_base[i] = static_cast<float>(d_base[i]);
  }
  cam.near_m = static_cast<float>(near_m);
  cam.far_m = static_cast<float>(far_m);
  return cam;
}

// Traces every pixel of `rect` against `scene`, calling shade(col, row, hit) for pixels that hit
// a surface with near <= z <= far (in parallel over 8x8 tiles; `shade` must be thread-safe for
// distinct pixels).
template <typename Shade>
void Trace(RTCScene scene, const RayCamera& cam, const PixelRect& rect, RayMode mode,
           const Shade& shade) {
  if (rect.empty()) return;
  const int tiles_x = (rect.col1 - rect.col0 + kTilePx - 1) / kTilePx;
  const int tiles_y = (rect.row1 - rect.row0 + kTilePx - 1) / kTilePx;
  const int tile_count = tiles_x * tiles_y;
  tbb::parallel_for(
      tbb::blocked_range<int>(0, tile_count, 4), [&](const tbb::blocked_range<int>& range) {
        FlushDenormalsScope flush;
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        if (mode == RayMode::kPackets16) context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        for (int tile = range.begin(); tile != range.end(); ++tile) {
          const int tc0 = rect.col0 + (tile % tiles_x) * kTilePx;
          const int tr0 = rect.row0 + (tile / tiles_x) * kTilePx;
          const int tc1 = std::min(tc0 + kTilePx, rect.col1);
          const int tr1 = std::min(tr0 + kTilePx, rect.row1);
          if (mode == RayMode::kSingleRays) {
            for (int row = tr0; row < tr1; ++row) {
              for (int col = tc0; col < tc1; ++col) {
                RTCRayHit rh;
                rh.ray.org_x = cam.org[0];
                rh.ray.org_y = cam.org[1];
                rh.ray.org_z = cam.org[2];
                const float fc = static_cast<float>(col), fr = static_cast<float>(row);
                rh.ray.dir_x = fc * cam.dir_col[0] + fr * cam.dir_row[0] + cam.dir_base[0];
                rh.ray.dir_y = fc * cam.dir_col[1] + fr * cam.dir_row[1] + cam.dir_base[1];
                rh.ray.dir_z = fc * cam.dir_col[2] + fr * cam.dir_row[2] + cam.dir_base[2];
                rh.ray.tnear = cam.near_m;
                rh.ray.tfar = cam.far_m;
                rh.ray.time = 0;
                rh.ray.mask = 0xFFFFFFFFu;  // Debian's Embree has ray masks: mask 0 misses all
                rh.ray.id = 0;
                rh.ray.flags = 0;
                rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
                rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
                rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
                rtcIntersect1(scene, &context, &rh);
                if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
                  shade(col, row, Hit{rh.ray.tfar, rh.hit.primID, rh.hit.u, rh.hit.v});
                }
              }
            }
            continue;
          }
          // Packets of kPacketCols x kPacketRows pixels.
          for (int pr0 = tr0; pr0 < tr1; pr0 += kPacketRows) {
            for (int pc0 = tc0; pc0 < tc1; pc0 += kPacketCols) {
              alignas(64) RTCRayHit16 rh;
              alignas(64) int valid[16];
              for (int i = 0; i < 16; ++i) {
                const int col = pc0 + i % kPacketCols;
                const int row = pr0 + i / kPacketCols;
                valid[i] = (col < tc1 && row < tr1) ? -1 : 0;
                const float fc = static_cast<float>(col), fr = static_cast<float>(row);
                rh.ray.org_x[i] = cam.org[0];
                rh.ray.org_y[i] = cam.org[1];
                rh.ray.org_z[i] = cam.org[2];
                rh.ray.dir_x[i] = fc * cam.dir_col[0] + fr * cam.dir_row[0] + cam.dir_base[0];
                rh.ray.dir_y[i] = fc * cam.dir_col[1] + fr * cam.dir_row[1] + cam.dir_base[1];
                rh.ray.dir_z[i] = fc * cam.dir_col[2] + fr * cam.dir_row[2] + cam.dir_base[2];
                rh.ray.tnear[i] = cam.near_m;
                rh.ray.tfar[i] = cam.far_m;
                rh.ray.time[i] = 0;
                rh.ray.mask[i] = 0xFFFFFFFFu;
                rh.ray.id[i] = 0;
                rh.ray.flags[i] = 0;
                rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
                rh.hit.primID[i] = RTC_INVALID_GEOMETRY_ID;
                rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
              }
              rtcIntersect16(valid, scene, &context, &rh);
              for (int i = 0; i < 16; ++i) {
                if (valid[i] == 0 || rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) continue;
                shade(pc0 + i % kPacketCols, pr0 + i / kPacketCols,
                      Hit{rh.ray.tfar[i], rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i]});
              }
            }
          }
        }
      });
}

// Depth in millimetres, rounded to nearest; 0 when it does not fit in 16 bits.
std::uint16_t DepthMm(float z_m) {
  const float mm = std::round(z_m * 1000.0f);
  if (!(mm >= 1.0f) || mm > 65535.0f) return 0;
  return static_cast<std::uint16_t>(mm);
}

// The corner (0, 1, 2) with the largest barycentric weight; ties go to the first.
int NearestCorner(float u, float v) {
  const float w0 = 1.0f - u - v;
  int best = 0;
  float best_w = w0;
  if (u > best_w) {
    best = 1;
    best_w = u;
  }
  if (v > best_w) best = 2;
  return best;
}

Rgb8 BilinearTexel(const ColorImage& texture, float u, float v) {
  // OBJ convention: u right, v up; texel centres at (i + 0.5) / size; clamp to the edge.
  const float x = u * static_cast<float>(texture.width) - 0.5f;
  const float y = (1.0f - v) * static_cast<float>(texture.height) - 0.5f;
  const float fx = std::floor(x), fy = std::floor(y);
  const float ax = x - fx, ay = y - fy;
  auto clamp_x = [&](float c) { return std::clamp(static_cast<int>(c), 0, texture.width - 1); };
  auto clamp_y = [&](float c) { return std::clamp(static_cast<int>(c), 0, texture.height - 1); };
  const int x0 = clamp_x(fx), x1 = clamp_x(fx + 1), y0 = clamp_y(fy), y1 = clamp_y(fy + 1);
  const Rgb8 c00 = texture.at(x0, y0), c10 = texture.at(x1, y0);
  const Rgb8 c01 = texture.at(x0, y1), c11 = texture.at(x1, y1);
  auto mix = [&](std::uint8_t a, std::uint8_t b, std::uint8_t c, std::uint8_t d) {
    const float top = a + (b - a) * ax;
    const float bottom = c + (d - c) * ax;
    return static_cast<std::uint8_t>(std::clamp(std::lround(top + (bottom - top) * ay), 0L, 255L));
  };
  return {mix(c00.r, c10.r, c01.r, c11.r), mix(c00.g, c10.g, c01.g, c11.g),
          mix(c00.b, c10.b, c01.b, c11.b)};
}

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

}  // namespace

struct RenderScene::Impl {
  Mesh mesh;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;  // the whole mesh
  // Per instance id: the scene of the triangles with at least one vertex of that instance,
  // the global triangle index of each of its primitives, and the pixel box it can cover.
  struct InstanceScene {
    RTCScene scene = nullptr;
    std::vector<unsigned> triangles;
    std::uint16_t class_id = 0;
  };
  std::map<std::uint16_t, InstanceScene> instances;
  std::vector<float> vertex_buffer;    // x y z per vertex plus padding for Embree's loads
  std::vector<unsigned> index_buffer;  // 3 per triangle
  std::vector<std::vector<unsigned>> instance_index_buffers;
  std::mutex error_mutex;
  std::string error;  // first error Embree reported (the callback must not throw)

  ~Impl() {
    for (auto& [id, inst] : instances) {
      if (inst.scene != nullptr) rtcReleaseScene(inst.scene);
    }
    if (scene != nullptr) rtcReleaseScene(scene);
    if (device != nullptr) rtcReleaseDevice(device);
  }

  static void OnError(void* user, RTCError code, const char* message) {
    auto* self = static_cast<Impl*>(user);
    std::lock_guard<std::mutex> lock(self->error_mutex);
    if (self->error.empty()) {
      self->error = "Embree error " + std::to_string(static_cast<int>(code)) + ": " +
                    (message != nullptr ? message : "");
    }
  }

  std::string TakeError() {
    std::lock_guard<std::mutex> lock(error_mutex);
    return error;
  }

  // A committed scene of one triangle geometry over the shared vertex buffer.
  RTCScene BuildScene(const std::vector<unsigned>& indices) {
    RTCScene s = rtcNewScene(device);
    if (s == nullptr) return nullptr;
    rtcSetSceneFlags(s, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_HIGH);
    if (!indices.empty()) {
      RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                 vertex_buffer.data(), 0, 3 * sizeof(float), mesh.vertices.size());
      rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                 indices.data(), 0, 3 * sizeof(unsigned), indices.size() / 3);
      rtcSetGeometryMask(geometry, 0xFFFFFFFFu);
      rtcCommitGeometry(geometry);
      rtcAttachGeometry(s, geometry);
      rtcReleaseGeometry(geometry);
    }
    rtcCommitScene(s);
    return s;
  }

  Status Build() {
    device = rtcNewDevice(nullptr);
    if (device == nullptr) {
      return Error{"RenderScene: cannot create the Embree device (error " +
                   std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")"};
    }
    rtcSetDeviceErrorFunction(device, &Impl::OnError, this);
    vertex_buffer.resize(3 * mesh.vertices.size() + 4, 0.0f);
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      for (int k = 0; k < 3; ++k) vertex_buffer[3 * i + k] = mesh.vertices[i][k];
    }
    index_buffer.resize(3 * mesh.triangles.size());
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      for (int k = 0; k < 3; ++k) {
        index_buffer[3 * t + k] = static_cast<unsigned>(mesh.triangles[t][k]);
      }
    }
    scene = BuildScene(index_buffer);
    if (!mesh.vertex_instance_ids.empty()) {
      std::map<std::uint16_t, std::unordered_map<std::uint16_t, int>> class_votes;
      for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
        const std::uint16_t id = mesh.vertex_instance_ids[i];
        if (id == 0) continue;
        const std::uint16_t cls = mesh.vertex_class_ids.empty() ? 0 : mesh.vertex_class_ids[i];
        ++class_votes[id][cls];
      }
      for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        std::uint16_t ids[3];
        for (int k = 0; k < 3; ++k) ids[k] = mesh.vertex_instance_ids[mesh.triangles[t][k]];
        for (int k = 0; k < 3; ++k) {
          if (ids[k] == 0 || (k > 0 && ids[k] == ids[0]) || (k > 1 && ids[k] == ids[1])) continue;
          instances[ids[k]].triangles.push_back(static_cast<unsigned>(t));
        }
      }
      instance_index_buffers.reserve(instances.size());
      for (auto& [id, inst] : instances) {
        std::vector<unsigned>& indices = instance_index_buffers.emplace_back();
        indices.reserve(3 * inst.triangles.size());
        for (unsigned t : inst.triangles) {
          for (int k = 0; k < 3; ++k) indices.push_back(index_buffer[3 * t + k]);
        }
        inst.scene = BuildScene(indices);
        int best = -1;
        for (const auto& [cls, votes] : class_votes[id]) {
          if (votes > best || (votes == best && cls < inst.class_id)) {
            best = votes;
            inst.class_id = cls;
          }
        }
      }
    }
    if (std::string e = TakeError(); !e.empty()) return Error{"RenderScene: " + e};
    if (scene == nullptr) return Error{"RenderScene: cannot create the Embree scene"};
    return OkStatus();
  }

  std::uint16_t InstanceOf(unsigned triangle, float u, float v) const {
    return mesh.vertex_instance_ids[index_buffer[3 * triangle + NearestCorner(u, v)]];
  }
};

Expected<RenderScene> RenderScene::Create(const Mesh& mesh) { return Create(Mesh(mesh)); }

Expected<RenderScene> RenderScene::Create(Mesh&& mesh) {
  if (std::string why = ValidateMesh(mesh); !why.empty()) {
    return Error{"RenderScene: invalid mesh: " + why};
  }
  auto impl = std::make_unique<Impl>();
  impl->mesh = std::move(mesh);
  if (Status built = impl->Build(); !built.ok()) return built.error();
  return RenderScene(std::move(impl));
}

RenderScene::RenderScene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RenderScene::RenderScene(RenderScene&&) noexcept = default;
RenderScene& RenderScene::operator=(RenderScene&&) noexcept = default;
RenderScene::~RenderScene() = default;

const Mesh& RenderScene::mesh() const { return impl_->mesh; }

RenderedFrame RenderScene::Render(const Intrinsics& intrinsics, const Pose& world_from_cam,
                                  const RenderOptions& options) const {
  const RayCamera cam = MakeRayCamera(intrinsics, world_from_cam, options.near_m, options.far_m);
  const int w = intrinsics.width_px, h = intrinsics.height_px;
  RenderedFrame frame;
  if (options.depth) frame.depth_mm = DepthImage(w, h, 0);
  if (options.color) frame.color = ColorImage(w, h, Rgb8{0, 0, 0});
  if (options.instances) {
    frame.instance_ids = InstanceImage(w, h, 0);
    frame.class_ids = Image<std::uint16_t>(w, h, 0);
  }
  const Mesh& mesh = impl_->mesh;
  const std::vector<unsigned>& idx = impl_->index_buffer;
  const bool textured = !mesh.corner_uvs.empty();
  const bool vertex_coloured = !mesh.vertex_colors.empty();
  const bool has_instances = !mesh.vertex_instance_ids.empty();
  const bool has_classes = !mesh.vertex_class_ids.empty();
  const bool want_depth = options.depth, want_color = options.color;
  const bool want_ids = options.instances && (has_instances || has_classes);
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
        c = BilinearTexel(mesh.texture, st.x(), st.y());
      } else if (vertex_coloured) {
        const Rgb8& a = mesh.vertex_colors[idx[3 * hit.prim]];
        const Rgb8& b = mesh.vertex_colors[idx[3 * hit.prim + 1]];
        const Rgb8& d = mesh.vertex_colors[idx[3 * hit.prim + 2]];
        auto mix = [&](std::uint8_t x, std::uint8_t y, std::uint8_t z) {
          return static_cast<std::uint8_t>(
              std::clamp(std::lround(w0 * x + hit.u * y + hit.v * z), 0L, 255L));
        };
        c = {mix(a.r, b.r, d.r), mix(a.g, b.g, d.g), mix(a.b, b.b, d.b)};
      }
      frame.color.pixels[p] = c;
    }
    if (want_ids) {
      const unsigned vertex = idx[3 * hit.prim + NearestCorner(hit.u, hit.v)];
      if (has_instances) frame.instance_ids.pixels[p] = mesh.vertex_instance_ids[vertex];
      if (has_classes) frame.class_ids.pixels[p] = mesh.vertex_class_ids[vertex];
    }
  };
  Trace(impl_->scene, cam, PixelRect{0, 0, w, h}, options.ray_mode, shade);
  return frame;
}

std::vector<InstanceVisibility> RenderScene::Visibility(const Intrinsics& intrinsics,
                                                        const Pose& world_from_cam,
                                                        const RenderOptions& options,
                                                        const RenderedFrame* frame) const {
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
  // Visible pixels and boxes.
  std::map<std::uint16_t, InstanceVisibility> rows;
  for (int row = 0; row < h; ++row) {
    for (int col = 0; col < w; ++col) {
      const std::uint16_t id = frame->instance_ids.at(col, row);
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
  if (rows.empty()) return table;

  // Truncation: a 2W x 2H render at the same angular resolution, centred on the image.
  const Intrinsics wide{intrinsics.fx,         intrinsics.fy, intrinsics.cx + w / 2,
                        intrinsics.cy + h / 2, 2 * w,         2 * h};
  {
    const RayCamera cam = MakeRayCamera(wide, world_from_cam, options.near_m, options.far_m);
    Image<std::uint16_t> wide_ids(wide.width_px, wide.height_px, 0);
    Trace(impl_->scene, cam, PixelRect{0, 0, wide.width_px, wide.height_px}, options.ray_mode,
          [&](int col, int row, const Hit& hit) {
            if (DepthMm(hit.t) == 0) return;
            wide_ids.at(col, row) = impl_->InstanceOf(hit.prim, hit.u, hit.v);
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
      v.truncation_ratio =
          v.wide_fov_px > 0 ? static_cast<double>(inner_px[id]) / v.wide_fov_px : 0;
    }
  }

  // Occlusion: each visible instance alone, traced only over the box its triangles project to.
  const RayCamera cam = MakeRayCamera(intrinsics, world_from_cam, options.near_m, options.far_m);
  const Eigen::Isometry3d cam_from_world = world_from_cam.Inverse().WorldFromCam();
  for (auto& [id, v] : rows) {
    auto inst_it = impl_->instances.find(id);
    if (inst_it == impl_->instances.end()) continue;
    const Impl::InstanceScene& inst = inst_it->second;
    v.class_id = inst.class_id;
    PixelRect rect{0, 0, w, h};
    bool behind = false;
    double min_c = std::numeric_limits<double>::infinity(), min_r = min_c;
    double max_c = -min_c, max_r = -min_c;
    for (unsigned t : inst.triangles) {
      for (int k = 0; k < 3 && !behind; ++k) {
        const Eigen::Vector3d p =
            cam_from_world * impl_->mesh.vertices[impl_->index_buffer[3 * t + k]].cast<double>();
        if (p.z() < options.near_m) {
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
    std::atomic<int> alone{0};
    Trace(inst.scene, cam, rect, options.ray_mode, [&](int, int, const Hit& hit) {
      if (DepthMm(hit.t) == 0) return;
      if (impl_->InstanceOf(inst.triangles[hit.prim], hit.u, hit.v) == id) {
        alone.fetch_add(1, std::memory_order_relaxed);
      }
    });
    v.alone_px = std::max(alone.load(), v.visible_px);
  }
  table.reserve(rows.size());
  for (auto& [id, v] : rows) {
    v.occlusion_ratio = v.alone_px > 0 ? static_cast<double>(v.visible_px) / v.alone_px : 0;
    table.push_back(v);
  }
  return table;
}

}  // namespace rio10
