#include "eval/scoring/object_aligned_labels_render.h"

#include <utility>

#include "render/mesh_io.h"
#include "render/render_scene.h"

namespace rio10 {
namespace fs = std::filesystem;

namespace object_aligned_internal {

std::map<int, Eigen::AlignedBox3d> InstanceBoxes(const Mesh& rendered) {
  const Mesh& mesh = rendered.labels_mesh ? *rendered.labels_mesh : rendered;
  std::map<int, Eigen::AlignedBox3d> boxes;
  if (mesh.vertex_instance_ids.size() != mesh.vertices.size()) return boxes;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int c = 0; c < 3; ++c) {
      const int id = mesh.vertex_instance_ids[static_cast<std::size_t>(t[c])];
      if (id == 0) continue;
      Eigen::AlignedBox3d& box = boxes[id];
      for (int v = 0; v < 3; ++v) {
        box.extend(mesh.vertices[static_cast<std::size_t>(t[v])].cast<double>());
      }
    }
  }
  return boxes;
}

}  // namespace object_aligned_internal

namespace {

class LabelsRenderer final : public SequenceInstanceRenderer {
 public:
  explicit LabelsRenderer(RenderScene scene)
      : scene_(std::move(scene)), boxes_(object_aligned_internal::InstanceBoxes(scene_.mesh())) {}
  InstanceImage Render(const Intrinsics& k, const Pose& world_from_cam) const override {
    RenderOptions render;
    render.depth = false;
    render.instances = true;
    return scene_.Render(k, world_from_cam, render).instance_ids;
  }
  const std::map<int, Eigen::AlignedBox3d>& InstanceBoxes() const override { return boxes_; }

 private:
  RenderScene scene_;
  std::map<int, Eigen::AlignedBox3d> boxes_;
};

}  // namespace

Expected<std::unique_ptr<SequenceInstanceRenderer>> RenderInstancesFromLabelsPly(
    const Dataset& dataset, SequenceId sequence) {
  const fs::path dir = dataset.ModelDir(sequence);
  const fs::path labels_path = dir / "labels.ply";
  auto labels = ReadPlyLabels(labels_path);
  if (!labels) return labels.error();
  Mesh mesh;
  if (!labels->triangles.empty()) {
    mesh.vertices = std::move(labels->positions);
    mesh.triangles = std::move(labels->triangles);
    mesh.vertex_instance_ids = std::move(labels->instance_ids);
    mesh.vertex_class_ids = std::move(labels->class_ids);
  } else {
    auto obj = ReadObjMesh(dir / "mesh.obj");
    if (!obj) return obj.error();
    auto attached = AttachLabels(*obj, *labels);
    if (!attached) return attached.error();
    mesh = std::move(*obj);
  }
  auto scene = RenderScene::Create(std::move(mesh));
  if (!scene) return Error{labels_path.string() + ": " + scene.message()};
  return std::unique_ptr<SequenceInstanceRenderer>(
      std::make_unique<LabelsRenderer>(std::move(*scene)));
}

}  // namespace rio10
