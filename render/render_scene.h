// Ray-cast views of one mesh (docs/FORMATS.md#meshes-and-rendered-views): one Embree device and
// scene per mesh, committed once at construction; Render() is const and safe to call from many
// threads at once. Camera: metrics/camera.h (x right, y down, looks along +z; integer pixel
// convention shared with DCRE). Embree types stay in the .cc (pimpl).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "metrics/base/expected.h"
#include "metrics/base/image.h"
#include "metrics/camera.h"
#include "render/mesh.h"

namespace rio10 {

// How rays are traced: 16-wide packets over 8x8 pixel tiles (the default, fastest) or one
// rtcIntersect1 call per pixel (the plain reference loop the benchmark compares against).
// Both give the same images.
enum class RayMode { kPackets16, kSingleRays };

// How hits of packets are shaded: in SIMD lanes, 16 at a time with AVX-512 or 8 with AVX2,
// whichever the CPU has (the default); 8 lanes even on an AVX-512 CPU (kAvx2Lanes, so that tests
// cover that path too); or one hit at a time (the reference the lanes are tested against, and
// the path of CPUs without AVX2 and of kSingleRays). All give the same images.
enum class ShadeMode { kSimdLanes, kAvx2Lanes, kScalar };

struct RenderOptions {
  double near_m = 0.1;  // hits with camera z < near are ignored (the ray starts there)
  double far_m = 10.0;  // hits with camera z > far are a miss (depth 0)
  bool depth = true;
  // Texture (bilinear, clamped at the edges) when the mesh has UVs, else interpolated vertex
  // colour, else mid-grey (128) for a hit; black for a miss.
  bool color = false;
  // Instance and class ids, one rule for render, stats and synth
  // (docs/FORMATS.md#meshes-and-rendered-views): rendered from the labels mesh's own triangles and
  // per-vertex ids, a hit taking the id of the hit triangle's corner with the largest barycentric
  // weight (ties go to the first corner, ray_trace::NearestCorner). The labels mesh is
  // mesh.labels_mesh when set (a second ray cast, ids only), else this mesh with its per-vertex ids
  // (render/mesh_io.h AttachLabels).
  bool instances = false;
  // With instances: the class ids too (RenderedFrame::class_ids; left empty when false, e.g. by
  // `rio10 stats`, whose measures read the instance ids only).
  bool class_ids = true;
  RayMode ray_mode = RayMode::kPackets16;
  ShadeMode shade_mode = ShadeMode::kSimdLanes;
};

// One row of the visibility table (like the 3RScan renderer's visibility.txt and bb.txt).
// Pixel counts are instance-id pixels as in RenderedFrame::instance_ids.
struct InstanceVisibility {
  std::uint16_t instance_id = 0;
  std::uint16_t class_id = 0;  // the most frequent class id among the instance's vertices
  int visible_px = 0;          // pixels of the instance in the normal render
  int min_col = 0, min_row = 0, max_col = 0, max_row = 0;  // inclusive 2D box of those pixels
  // Truncation: pixels inside the image / pixels in a render with a field of view twice as
  // wide and high at the same angular resolution (same fx, fy on a 2W x 2H image with the
  // principal point moved by (W/2, H/2), so its central W x H block is exactly the image).
  int wide_fov_px = 0;
  double truncation_ratio = 0;
  // Occlusion: visible pixels / pixels when only the triangles touching the instance are
  // rendered (clamped to 1 against ties between coplanar triangles).
  int alone_px = 0;
  double occlusion_ratio = 0;
};

struct RenderedFrame {
  // Camera z (not the ray length) in millimetres rounded to nearest, 0 = no surface (also for
  // a surface beyond 65.535 m, which uint16 cannot hold).
  DepthImage depth_mm;
  ColorImage color;            // texture (bilinear) or vertex colour; empty if not asked
  InstanceImage instance_ids;  // 0 = none; empty if not asked
  Image<std::uint16_t> class_ids;
};

struct RenderSceneState;  // render/render_scene_state.h
namespace lane_shading {
struct CornerTables;  // render/lane_shading.h
}

class RenderScene {
 public:
  // Validates the mesh (indices in range, attribute lengths) and builds the Embree scene.
  // Fails with a message when the mesh is invalid or Embree reports an error.
  static Expected<RenderScene> Create(const Mesh& mesh);
  static Expected<RenderScene> Create(Mesh&& mesh);  // same, without copying the mesh
  RenderScene(RenderScene&&) noexcept;
  RenderScene& operator=(RenderScene&&) noexcept;
  ~RenderScene();

  // `intrinsics` gives the image size; `world_from_cam` the camera-to-world pose. Throws
  // std::invalid_argument for non-positive focal lengths or image size, or near >= far.
  RenderedFrame Render(const Intrinsics& intrinsics, const Pose& world_from_cam,
                       const RenderOptions& options = {}) const;
  // The same images, rendered into `frame`: buffers of the right size are reused (a caller that
  // renders frame after frame allocates once), the others resized; images not asked are emptied.
  void Render(const Intrinsics& intrinsics, const Pose& world_from_cam,
              const RenderOptions& options, RenderedFrame& frame) const;
  // Per-instance visibility table (visible pixels, box, truncation, occlusion), sorted by
  // instance id; lists the instances with at least one visible pixel. Empty when the mesh has
  // no instance ids. With mesh.labels_mesh, all of it is measured on the labels mesh. Uses
  // options.near_m/far_m/ray_mode only. `frame`, when given, must be a Render() of the same camera
  // with instances on (saves rendering it again).
  std::vector<InstanceVisibility> Visibility(const Intrinsics& intrinsics,
                                             const Pose& world_from_cam,
                                             const RenderOptions& options = {},
                                             const RenderedFrame* frame = nullptr) const;
  // The mesh as given, without its texture pixels (the scene keeps them packed, once).
  const Mesh& mesh() const;

 private:
  explicit RenderScene(std::unique_ptr<RenderSceneState> impl);
  // Traces this scene's mesh into the frame's images (sized already; ids only when asked).
  void Shade(const Intrinsics& intrinsics, const Pose& world_from_cam, const RenderOptions& options,
             RenderedFrame& frame) const;
  std::unique_ptr<RenderSceneState> impl_;
  std::unique_ptr<const lane_shading::CornerTables> corners_;  // what the SIMD lanes gather
};

}  // namespace rio10
