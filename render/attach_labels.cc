// AttachLabels and PlyFaceCount of render/mesh_io.h: which surface the instance and class ids
// are rendered from, and the deterministic nearest-vertex transfer for labels without faces.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <limits>
#include <nanoflann.hpp>

#include "render/mesh_io.h"
#include "render/ply_header.h"

namespace rio10 {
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

// nanoflann result set keeping the nearest point, the smallest index among equidistant ones.
// worstDist() reports a little more than the best distance so that points at exactly that
// distance (and subtrees that may hold them) are still visited; addPoint decides exactly.
class NearestSmallestIndex {
 public:
  bool addPoint(float dist_sq, std::uint32_t index) {
    if (dist_sq < best_sq_ || (dist_sq == best_sq_ && index < index_)) {
      best_sq_ = dist_sq;
      index_ = index;
    }
    return true;
  }
  float worstDist() const {
    if (!(best_sq_ < std::numeric_limits<float>::infinity())) return best_sq_;
    return best_sq_ + std::max(best_sq_ * 1e-4f, 1e-12f);
  }
  bool full() const { return index_ != kNone; }
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  std::uint32_t index() const { return index_; }
  float best_sq() const { return best_sq_; }

 private:
  float best_sq_ = std::numeric_limits<float>::infinity();
  std::uint32_t index_ = kNone;
};

bool SameSurface(const Mesh& mesh, const VertexLabels& labels) {
  if (mesh.vertices.size() != labels.positions.size() ||
      mesh.triangles.size() != labels.triangles.size()) {
    return false;
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (mesh.triangles[t] != labels.triangles[t]) return false;
  }
  const float tolerance = static_cast<float>(kSameSurfaceToleranceM);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    // Written so that a NaN coordinate is "not the same".
    if (!((mesh.vertices[i] - labels.positions[i]).cwiseAbs().maxCoeff() <= tolerance)) {
      return false;
    }
  }
  return true;
}

std::size_t NearestVertexTransfer(Mesh& mesh, const VertexLabels& labels, double max_distance_m) {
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
                        NearestSmallestIndex nearest;
                        tree.findNeighbors(nearest, mesh.vertices[i].data(),
                                           nanoflann::SearchParams());
                        if (!nearest.full() || !(nearest.best_sq() <= max_sq)) {
                          ++local;
                          continue;
                        }
                        mesh.vertex_instance_ids[i] = labels.instance_ids[nearest.index()];
                        mesh.vertex_class_ids[i] = labels.class_ids[nearest.index()];
                      }
                      unmatched += local;
                    });
  return unmatched.load();
}

}  // namespace

Expected<std::size_t> AttachLabels(Mesh& mesh, const VertexLabels& labels, double max_distance_m) {
  if (labels.instance_ids.size() != labels.positions.size() ||
      labels.class_ids.size() != labels.positions.size()) {
    return Error{"AttachLabels: label arrays do not match the labelled vertices"};
  }
  if (labels.positions.empty()) return Error{"AttachLabels: the labels have no vertices"};
  for (const Eigen::Vector3i& t : labels.triangles) {
    if (t.minCoeff() < 0 || static_cast<std::size_t>(t.maxCoeff()) >= labels.positions.size()) {
      return Error{"AttachLabels: a labels triangle has a vertex index out of range"};
    }
  }
  mesh.labels_mesh.reset();
  if (labels.triangles.empty()) return NearestVertexTransfer(mesh, labels, max_distance_m);
  if (SameSurface(mesh, labels)) {
    mesh.vertex_instance_ids = labels.instance_ids;
    mesh.vertex_class_ids = labels.class_ids;
    return std::size_t{0};
  }
  auto labels_mesh = std::make_shared<Mesh>();
  labels_mesh->vertices = labels.positions;
  labels_mesh->triangles = labels.triangles;
  labels_mesh->vertex_instance_ids = labels.instance_ids;
  labels_mesh->vertex_class_ids = labels.class_ids;
  mesh.vertex_instance_ids.clear();
  mesh.vertex_class_ids.clear();
  mesh.labels_mesh = std::move(labels_mesh);
  return std::size_t{0};
}

Expected<std::size_t> PlyFaceCount(const std::filesystem::path& ply_path) {
  std::ifstream in(ply_path, std::ios::binary);
  if (!in) return Error{ply_path.string() + ": cannot open"};
  std::string head(64 * 1024, '\0');  // a header is a few hundred bytes
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  Expected<PlyHeader> header = ParsePlyHeader(head, ply_path.string());
  if (!header.ok()) return header.error();
  for (const PlyElement& element : header->elements) {
    if (element.name == "face") return element.count;
  }
  return std::size_t{0};
}

}  // namespace rio10
