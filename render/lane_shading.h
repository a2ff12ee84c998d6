// RenderScene::Render's packet loop with the hits shaded in SIMD lanes (render/render_scene.h):
// 16-ray packets as in ray_trace::TraceTilePackets, generated and shaded 16 lanes at a time with
// AVX-512 (render/lane_shading_avx512.cc) or 8 with AVX2 (a packet row of 8 pixels), texels
// fetched by gathers, corner attributes too unless every shaded lane lies on one triangle (then
// loaded once and broadcast). Every lane does exactly the float operations of the scalar shading in
// render_scene.cc, in the same order and without fused multiply-adds, so the images are
// byte-identical (eval/synth/lane_shading_test.cc compares them). Chosen at run time: CPUs without
// AVX2 take the scalar path.
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <vector>

#include "metrics/base/image.h"
#include "render/mesh.h"
#include "render/ray_trace.h"
#include "render/texture_sampling.h"

namespace rio10::lane_shading {

// Per corner of every triangle (3 per triangle, the order of Mesh::corner_uvs), the vertex
// attributes a hit reads, one 32-bit word each so that one gather fetches them.
struct CornerTables {
  std::vector<std::uint32_t> colors;  // r | g << 8 | b << 16; empty without vertex colours
  std::vector<std::uint32_t> ids;     // instance | class << 16; empty without ids of either kind
};
CornerTables MakeCornerTables(const Mesh& mesh, const std::vector<unsigned>& index_buffer);

// What the shading reads; null where the mesh does not have it.
struct ShadeSource {
  const float* corner_uvs = nullptr;                         // s, t per corner (textured meshes)
  const texture_sampling::PackedTexture* texture = nullptr;  // with corner_uvs
  const std::uint32_t* corner_colors = nullptr;              // CornerTables::colors
  const std::uint32_t* corner_ids = nullptr;                 // CornerTables::ids
};

// Where it writes: row-major images `width` pixels wide; null = not asked.
struct ShadeTarget {
  int width = 0;
  std::uint16_t* depth_mm = nullptr;
  Rgb8* color = nullptr;  // texture, else vertex colour, else grey 128 for a hit
  std::uint16_t* instance_ids = nullptr;
  std::uint16_t* class_ids = nullptr;
};

// The widest SIMD shading this CPU runs: 16 lanes (AVX-512 F, BW, DQ, VL), 8 (AVX2) or 0.
int AvailableLanes();

// True when the gathers' 32-bit offsets can address the mesh's corners and the texture.
bool Addressable(std::size_t triangle_count, const texture_sampling::PackedTexture& texture);

// Traces every pixel of `rect` and writes every pixel of it in each target: the hit's values,
// or 0 (black) for a miss and for a depth beyond 65.535 m. `lanes`: 16 or 8, at most
// AvailableLanes().
void TracePackets(RTCScene scene, const ray_trace::RayCamera& cam, const ray_trace::PixelRect& rect,
                  const ShadeSource& source, const ShadeTarget& target, int lanes);

}  // namespace rio10::lane_shading
