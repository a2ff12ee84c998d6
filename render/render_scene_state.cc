#include "render/render_scene_state.h"

#include <unordered_map>
#include <utility>

namespace rio10 {

RenderSceneState::~RenderSceneState() {
  for (auto& [id, inst] : instances) {
    if (inst.scene != nullptr) rtcReleaseScene(inst.scene);
  }
  if (scene != nullptr) rtcReleaseScene(scene);
  if (device != nullptr) rtcReleaseDevice(device);
}

void RenderSceneState::OnError(void* user, RTCError code, const char* message) {
  auto* self = static_cast<RenderSceneState*>(user);
  std::lock_guard<std::mutex> lock(self->error_mutex);
  if (self->error.empty()) {
    self->error = "Embree error " + std::to_string(static_cast<int>(code)) + ": " +
                  (message != nullptr ? message : "");
  }
}

RTCScene RenderSceneState::BuildScene(const std::vector<unsigned>& indices) {
  RTCScene s = rtcNewScene(device);
  if (s == nullptr) return nullptr;
  rtcSetSceneFlags(s, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_HIGH);
  if (!indices.empty()) {
    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                               vertex_buffer.data(), 0, 3 * sizeof(float), mesh.vertices.size());
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, indices.data(),
                               0, 3 * sizeof(unsigned), indices.size() / 3);
    rtcSetGeometryMask(geometry, 0xFFFFFFFFu);
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(s, geometry);
    rtcReleaseGeometry(geometry);
  }
  rtcCommitScene(s);
  return s;
}

Status RenderSceneState::Build() {
  device = rtcNewDevice(nullptr);
  if (device == nullptr) {
    return Error{"RenderScene: cannot create the Embree device (error " +
                 std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")"};
  }
  rtcSetDeviceErrorFunction(device, &RenderSceneState::OnError, this);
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
  if (!mesh.corner_uvs.empty()) {
    texture = texture_sampling::PackTexture(mesh.texture);
    mesh.texture = ColorImage();  // held once, packed (a 4096^2 texture is 64 MB so)
  }
  scene = BuildScene(index_buffer);
  if (!mesh.vertex_instance_ids.empty()) BuildInstanceScenes();
  if (std::string e = TakeError(); !e.empty()) return Error{"RenderScene: " + e};
  if (scene == nullptr) return Error{"RenderScene: cannot create the Embree scene"};
  return OkStatus();
}

// Each instance's triangles, their scene, and the class id most of its vertices carry.
void RenderSceneState::BuildInstanceScenes() {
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

}  // namespace rio10
