// The state behind RenderScene (render/render_scene.h): the mesh, the Embree device, the scene
// of the whole mesh, one scene per instance id, and the scene of the labels mesh when the ids
// live on other triangles. Shared by render_scene.cc (Create, Render) and visibility.cc
// (Visibility); built in render_scene_state.cc.
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "render/mesh.h"
#include "render/ray_trace.h"
#include "render/render_scene.h"
#include "render/texture_sampling.h"

namespace rio10 {

struct RenderSceneState {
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
  texture_sampling::PackedTexture
      texture;  // mesh.texture, one word per texel (mesh.texture emptied)
  std::vector<std::vector<unsigned>> instance_index_buffers;
  // The ids' own scene when mesh.labels_mesh is set (render and visibility of ids use it).
  std::unique_ptr<RenderScene> labels_scene;
  std::mutex error_mutex;
  std::string error;  // first error Embree reported (the callback must not throw)

  ~RenderSceneState();

  static void OnError(void* user, RTCError code, const char* message);

  std::string TakeError() {
    std::lock_guard<std::mutex> lock(error_mutex);
    return error;
  }

  // A committed scene of one triangle geometry over the shared vertex buffer.
  RTCScene BuildScene(const std::vector<unsigned>& indices);

  // The device, the buffers, the whole-mesh scene and (with instance ids) the instance scenes.
  Status Build();

  std::uint16_t InstanceOf(unsigned triangle, float u, float v) const {
    return mesh.vertex_instance_ids[index_buffer[3 * triangle + ray_trace::NearestCorner(u, v)]];
  }

 private:
  void BuildInstanceScenes();
};

}  // namespace rio10
