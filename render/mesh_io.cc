// AttachLabels and ReadMesh of render/mesh_io.h; the formats are in render/obj_io.cc,
// render/ply_reader.cc and render/ply_writer.cc.
#include "render/mesh_io.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <nanoflann.hpp>

namespace rio10 {
namespace {
namespace fs = std::filesystem;
}  // namespace

namespace {
struct LabelCloud {
  const std::vector<Eigen::Vector3f>* points;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*points)[i][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
}  // namespace

Expected<std::size_t> AttachLabels(Mesh& mesh, const VertexLabels& labels, double max_distance_m) {
  if (labels.instance_ids.size() != labels.positions.size() ||
      labels.class_ids.size() != labels.positions.size()) {
    return Error{"AttachLabels: label arrays do not match the labelled vertices"};
  }
  if (labels.positions.empty()) return Error{"AttachLabels: the labels have no vertices"};
  mesh.vertex_instance_ids.assign(mesh.vertices.size(), 0);
  mesh.vertex_class_ids.assign(mesh.vertices.size(), 0);
  const LabelCloud cloud{&labels.positions};
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, LabelCloud>,
                                                   LabelCloud, 3, std::uint32_t>;
  const Tree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  const float max_sq = static_cast<float>(max_distance_m * max_distance_m);
  std::atomic<std::size_t> unmatched{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.vertices.size(), 4096),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      std::size_t local = 0;
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        std::uint32_t nearest = 0;
                        float dist_sq = 0;
                        tree.knnSearch(mesh.vertices[i].data(), 1, &nearest, &dist_sq);
                        if (dist_sq > max_sq) {
                          ++local;
                          continue;
                        }
                        mesh.vertex_instance_ids[i] = labels.instance_ids[nearest];
                        mesh.vertex_class_ids[i] = labels.class_ids[nearest];
                      }
                      unmatched += local;
                    });
  return unmatched.load();
}

Expected<Mesh> ReadMesh(const fs::path& path, const PlyLabelNames& labels) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".obj") return ReadObjMesh(path);
  if (ext == ".ply") return ReadPlyMesh(path, labels);
  return Error{path.string() + ": unknown mesh format '" + ext + "' (.obj or .ply)"};
}

}  // namespace rio10
