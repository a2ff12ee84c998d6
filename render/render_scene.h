// Ray-cast views of one mesh (SPEC section 6): one Embree device and scene per mesh, committed
// once at construction; Render() is const and safe to call from many threads at once.
// Camera: metrics/camera.h (x right, y down, looks along +z; integer pixel convention shared
// with DCRE). Embree types stay in the .cc (pimpl).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "metrics/camera.h"
#include "metrics/expected.h"
#include "metrics/image.h"
#include "render/mesh.h"

namespace rio10 {

struct RenderOptions {
  double near_m = 0.1;   // closer hits are ignored (the ray starts there)
  double far_m = 10.0;   // hits beyond are a miss (depth 0)
  bool depth = true;
  bool color = false;
  bool instances = false;  // instance and class ids from the mesh's per-vertex ids
};

struct InstanceVisibility {
  std::uint16_t instance_id = 0;
  std::uint16_t class_id = 0;
  int visible_px = 0;
  int min_col = 0, min_row = 0, max_col = 0, max_row = 0;  // inclusive 2D box
  double truncation_ratio = 0;  // pixels inside the image / pixels with a 2x field of view
  double occlusion_ratio = 0;   // visible pixels / pixels when rendered alone
};

struct RenderedFrame {
  DepthImage depth_mm;           // camera z in millimetres (uint16), 0 = no surface
  ColorImage color;              // texture (bilinear) or vertex colour; empty if not asked
  InstanceImage instance_ids;    // 0 = none; empty if not asked
  Image<std::uint16_t> class_ids;
};

class RenderScene {
 public:
  // Validates the mesh (indices in range, attribute lengths) and builds the Embree scene.
  static Expected<RenderScene> Create(const Mesh& mesh);
  RenderScene(RenderScene&&) noexcept;
  RenderScene& operator=(RenderScene&&) noexcept;
  ~RenderScene();

  // `intrinsics` gives the image size; `world_from_cam` the camera-to-world pose.
  RenderedFrame Render(const Intrinsics& intrinsics, const Pose& world_from_cam,
                       const RenderOptions& options = {}) const;
  // Per-instance visibility table (visible pixels, box, truncation, occlusion).
  std::vector<InstanceVisibility> Visibility(const Intrinsics& intrinsics,
                                             const Pose& world_from_cam,
                                             const RenderOptions& options = {}) const;

 private:
  struct Impl;
  explicit RenderScene(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rio10
