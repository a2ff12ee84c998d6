// The label rule on a hand-made room corner: a floor (instance 1) meets a wall (instance 2)
// along an edge where the labels mesh holds coincident vertices with different ids, as real
// labels.ply files do wherever two objects touch.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <numeric>
#include <random>

#include "render/mesh_io.h"
#include "render/render_scene.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;

constexpr float kWallY = 4.0f;

// Floor z = 0 (x in [-2, 2], y in [-1, 4]) and wall y = 4 (x in [-2, 2], z in [0, 3]), two
// triangles each; the wall's bottom corners coincide with the floor's far corners.
VertexLabels FloorAndWall() {
  VertexLabels labels;
  labels.positions = {{-2, -1, 0},     {2, -1, 0},     {2, kWallY, 0}, {-2, kWallY, 0},   // floor
                      {-2, kWallY, 0}, {2, kWallY, 0}, {2, kWallY, 3}, {-2, kWallY, 3}};  // wall
  labels.instance_ids = {1, 1, 1, 1, 2, 2, 2, 2};
  labels.class_ids = {10, 10, 10, 10, 20, 20, 20, 20};
  labels.triangles = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
  return labels;
}

// The same surface with its vertices in another order (`order[new] = old`).
VertexLabels Reordered(const VertexLabels& labels, const std::vector<int>& order) {
  VertexLabels out;
  std::vector<int> new_of(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    out.positions.push_back(labels.positions[order[i]]);
    out.instance_ids.push_back(labels.instance_ids[order[i]]);
    out.class_ids.push_back(labels.class_ids[order[i]]);
    new_of[order[i]] = static_cast<int>(i);
  }
  for (const Eigen::Vector3i& t : labels.triangles) {
    out.triangles.emplace_back(new_of[t[0]], new_of[t[1]], new_of[t[2]]);
  }
  return out;
}

// The geometry of `labels` as a plain mesh (what mesh.obj holds: no ids).
Mesh GeometryOf(const VertexLabels& labels) {
  Mesh mesh;
  mesh.vertices = labels.positions;
  mesh.triangles = labels.triangles;
  return mesh;
}

// Camera at (0, 0, 1.5) looking along +y, pitched 25 degrees down: floor, edge and wall.
Pose CornerCamera() {
  const double a = 25.0 * M_PI / 180.0;
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(1, 0, 0);                        // camera x: right
  r.col(1) = Eigen::Vector3d(0, -std::sin(a), -std::cos(a));  // camera y: down
  r.col(2) = Eigen::Vector3d(0, std::cos(a), -std::sin(a));   // camera z: forward
  Pose pose;
  pose.rotation = Eigen::Quaterniond(r);
  pose.translation = {0, 0, 1.5};
  return pose;
}
const Intrinsics kCamera{100, 100, 80, 60, 160, 120};

// Per pixel the id the triangles say, from the ray alone: 1 where it meets the floor first,
// 2 the wall, 0 nothing, -1 within 1e-5 of both (a tie on the edge: not checked).
std::vector<int> ExpectedIds() {
  const Pose pose = CornerCamera();
  std::vector<int> ids;
  for (int row = 0; row < kCamera.height_px; ++row) {
    for (int col = 0; col < kCamera.width_px; ++col) {
      const Eigen::Vector3d d =
          pose.rotation *
          Eigen::Vector3d((col - kCamera.cx) / kCamera.fx, (row - kCamera.cy) / kCamera.fy, 1.0);
      const Eigen::Vector3d o = pose.translation;
      double t_floor = d.z() < 0 ? -o.z() / d.z() : INFINITY;
      double t_wall = d.y() > 0 ? (kWallY - o.y()) / d.y() : INFINITY;
      const Eigen::Vector3d pf = o + t_floor * d, pw = o + t_wall * d;
      if (!(std::abs(pf.x()) <= 2 && pf.y() >= -1 && pf.y() <= kWallY)) t_floor = INFINITY;
      if (!(std::abs(pw.x()) <= 2 && pw.z() >= 0 && pw.z() <= 3)) t_wall = INFINITY;
      if (std::isinf(t_floor) && std::isinf(t_wall)) {
        ids.push_back(0);
      } else if (std::abs(t_floor - t_wall) < 1e-5) {
        ids.push_back(-1);
      } else {
        ids.push_back(t_floor < t_wall ? 1 : 2);
      }
    }
  }
  return ids;
}

RenderedFrame RenderIds(const Mesh& mesh) {
  Expected<RenderScene> scene = RenderScene::Create(mesh);
  EXPECT_TRUE(scene.ok()) << scene.message();
  RenderOptions options;
  options.instances = true;
  return scene->Render(kCamera, CornerCamera(), options);
}

// Pixels whose id is not the one of the triangle hit; counts the edge ties skipped.
int WrongPixels(const RenderedFrame& frame, int& ties) {
  const std::vector<int> expected = ExpectedIds();
  int wrong = 0, floor_px = 0, wall_px = 0;
  ties = 0;
  for (std::size_t p = 0; p < expected.size(); ++p) {
    if (expected[p] < 0) {
      ++ties;
      continue;
    }
    floor_px += expected[p] == 1;
    wall_px += expected[p] == 2;
    const std::uint16_t cls = expected[p] == 0 ? 0 : 10 * expected[p];
    wrong += frame.instance_ids.pixels[p] != expected[p] || frame.class_ids.pixels[p] != cls;
  }
  EXPECT_GT(floor_px, 2000);
  EXPECT_GT(wall_px, 2000);
  return wrong;
}

TEST(AttachLabels, ThroughFacesEveryPixelTakesItsTrianglesId) {
  const VertexLabels labels = FloorAndWall();
  // mesh.obj holds the same surface with its vertices in other orders: the ids must not depend
  // on which of two coincident vertices a search finds first.
  for (const std::vector<int>& order :
       {std::vector<int>{7, 6, 5, 4, 3, 2, 1, 0}, std::vector<int>{4, 5, 6, 7, 0, 1, 2, 3},
        std::vector<int>{2, 5, 0, 7, 3, 4, 1, 6}}) {
    Mesh mesh = GeometryOf(Reordered(labels, order));
    Expected<std::size_t> unmatched = AttachLabels(mesh, labels);
    ASSERT_TRUE(unmatched.ok()) << unmatched.message();
    EXPECT_EQ(*unmatched, 0u);
    ASSERT_NE(mesh.labels_mesh, nullptr);  // another vertex order: the labels mesh's own scene
    EXPECT_TRUE(mesh.vertex_instance_ids.empty());
    int ties = 0;
    EXPECT_EQ(WrongPixels(RenderIds(mesh), ties), 0);
    EXPECT_LE(ties, 2 * kCamera.width_px);  // at most the pixels along the edge
  }
}

TEST(AttachLabels, TheSameSurfaceCopiesTheIdsAndTracesOnce) {
  const VertexLabels labels = FloorAndWall();
  Mesh mesh = GeometryOf(labels);
  mesh.vertices[6].z() += 0.5e-5f;  // text round trips move a vertex by far less than this
  ASSERT_TRUE(AttachLabels(mesh, labels).ok());
  EXPECT_EQ(mesh.labels_mesh, nullptr);
  EXPECT_EQ(mesh.vertex_instance_ids, labels.instance_ids);
  EXPECT_EQ(mesh.vertex_class_ids, labels.class_ids);
  int ties = 0;
  const RenderedFrame same = RenderIds(mesh);
  EXPECT_EQ(WrongPixels(same, ties), 0);
  // The two ways give the same image (one and two ray casts).
  Mesh other = GeometryOf(Reordered(labels, {1, 0, 3, 2, 5, 4, 7, 6}));
  ASSERT_TRUE(AttachLabels(other, labels).ok());
  ASSERT_NE(other.labels_mesh, nullptr);
  EXPECT_EQ(RenderIds(other).instance_ids.pixels, same.instance_ids.pixels);
}

TEST(AttachLabels, DepthAndColourStayTheMeshsOwn) {
  // The labels mesh is a floor only; mesh.obj has a box in front of it: depth from mesh.obj,
  // ids from the labels mesh's triangles behind the box.
  VertexLabels labels;
  labels.positions = {{-5, -5, 4}, {5, -5, 4}, {5, 5, 4}, {-5, 5, 4}};
  labels.instance_ids = {9, 9, 9, 9};
  labels.class_ids = {3, 3, 3, 3};
  labels.triangles = {{0, 1, 2}, {0, 2, 3}};
  Mesh mesh = GeometryOf(labels);
  mesh.vertices.insert(mesh.vertices.end(), {{-1, -1, 2}, {1, -1, 2}, {1, 1, 2}, {-1, 1, 2}});
  mesh.triangles.insert(mesh.triangles.end(), {{4, 5, 6}, {4, 6, 7}});
  ASSERT_TRUE(AttachLabels(mesh, labels).ok());
  ASSERT_NE(mesh.labels_mesh, nullptr);
  Expected<RenderScene> scene = RenderScene::Create(mesh);
  ASSERT_TRUE(scene.ok()) << scene.message();
  RenderOptions options;
  options.instances = true;
  const Intrinsics k{50, 50, 50, 50, 101, 101};
  const RenderedFrame frame = scene->Render(k, Pose{}, options);
  EXPECT_EQ(frame.depth_mm.at(50, 50), 2000);
  EXPECT_EQ(frame.depth_mm.at(5, 5), 4000);
  EXPECT_EQ(frame.instance_ids.at(50, 50), 9);
  EXPECT_EQ(frame.class_ids.at(50, 50), 3);
  // Visibility is measured on the labels mesh: the floor, whole and unoccluded there.
  const std::vector<InstanceVisibility> table = scene->Visibility(k, Pose{}, options, &frame);
  ASSERT_EQ(table.size(), 1u);
  EXPECT_EQ(table[0].instance_id, 9);
  EXPECT_EQ(table[0].class_id, 3);
  EXPECT_EQ(table[0].visible_px, 101 * 101);
  EXPECT_DOUBLE_EQ(table[0].occlusion_ratio, 1.0);
}

TEST(AttachLabels, WithoutFacesTheSmallestVertexIndexWinsAmongEquidistant) {
  // 40 labelled points at one place (ids 100 + their index) among 400 others: each mesh vertex
  // there takes id 100 + the smallest index, whatever the tree's search order.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> coord(-1.0f, 1.0f);
  const Eigen::Vector3f corner(0.25f, -0.5f, 0.125f);
  for (int trial = 0; trial < 5; ++trial) {
    VertexLabels labels;
    std::vector<int> slots(440);
    std::iota(slots.begin(), slots.end(), 0);
    std::shuffle(slots.begin(), slots.end(), rng);
    const int smallest = *std::min_element(slots.begin(), slots.begin() + 40);
    labels.positions.resize(440);
    labels.instance_ids.resize(440);
    labels.class_ids.resize(440);
    for (int i = 0; i < 440; ++i) {
      const int slot = slots[i];
      labels.positions[slot] = i < 40 ? corner : Eigen::Vector3f(coord(rng), coord(rng), 2.0f);
      labels.instance_ids[slot] = static_cast<std::uint16_t>(i < 40 ? 100 + slot : 1);
      labels.class_ids[slot] = static_cast<std::uint16_t>(i < 40 ? 500 + slot : 1);
    }
    Mesh mesh;
    mesh.vertices = {corner, corner + Eigen::Vector3f(0, 0, 0.001f), {9, 9, 9}};
    Expected<std::size_t> unmatched = AttachLabels(mesh, labels, 0.01);
    ASSERT_TRUE(unmatched.ok()) << unmatched.message();
    EXPECT_EQ(*unmatched, 1u);
    EXPECT_EQ(mesh.labels_mesh, nullptr);
    EXPECT_EQ(mesh.vertex_instance_ids,
              (std::vector<std::uint16_t>{static_cast<std::uint16_t>(100 + smallest),
                                          static_cast<std::uint16_t>(100 + smallest), 0}))
        << "trial " << trial;
    EXPECT_EQ(mesh.vertex_class_ids[0], 500 + smallest);
  }
}

TEST(AttachLabels, RejectsBadLabels) {
  VertexLabels labels = FloorAndWall();
  labels.triangles.push_back({0, 1, 8});
  Mesh mesh = GeometryOf(FloorAndWall());
  Expected<std::size_t> bad = AttachLabels(mesh, labels);
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.message(), HasSubstr("out of range"));
  labels = FloorAndWall();
  labels.class_ids.pop_back();
  EXPECT_FALSE(AttachLabels(mesh, labels).ok());
  // A labels mesh without ids cannot be rendered from.
  Mesh broken = GeometryOf(FloorAndWall());
  auto surface = std::make_shared<Mesh>(GeometryOf(FloorAndWall()));
  broken.labels_mesh = surface;
  Expected<RenderScene> scene = RenderScene::Create(broken);
  ASSERT_FALSE(scene.ok());
  EXPECT_THAT(scene.message(), HasSubstr("labels mesh has no instance or class ids"));
}

}  // namespace
}  // namespace rio10
