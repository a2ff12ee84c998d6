#include "render/render_scene.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "metrics/dcre.h"

namespace rio10 {
namespace {

// Appends a quad (two triangles a-b-c, a-c-d) with per-corner UVs and per-vertex ids.
void AddQuad(Mesh& mesh, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
             const Eigen::Vector3f& c, const Eigen::Vector3f& d, std::uint16_t instance = 0,
             std::uint16_t cls = 0) {
  const int base = static_cast<int>(mesh.vertices.size());
  for (const Eigen::Vector3f& p : {a, b, c, d}) {
    mesh.vertices.push_back(p);
    mesh.vertex_instance_ids.push_back(instance);
    mesh.vertex_class_ids.push_back(cls);
  }
  mesh.triangles.emplace_back(base, base + 1, base + 2);
  mesh.triangles.emplace_back(base, base + 2, base + 3);
}

// Axis-aligned quad at camera-frame depth z covering x in [x0, x1], y in [y0, y1].
void AddFrontQuad(Mesh& mesh, float x0, float x1, float y0, float y1, float z,
                  std::uint16_t instance = 0, std::uint16_t cls = 0) {
  AddQuad(mesh, {x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}, instance, cls);
}

// The box [lo, hi] as 12 triangles (seen from inside or outside; Embree hits both sides).
Mesh BoxRoom(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  Mesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                               i & 4 ? hi.z() : lo.z());
  }
  const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                           {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  for (const auto& f : faces) {
    mesh.triangles.emplace_back(f[0], f[1], f[2]);
    mesh.triangles.emplace_back(f[0], f[2], f[3]);
  }
  return mesh;
}

// Closed form: camera z of the first wall of the box hit by the ray of pixel (col, row).
double BoxDepth(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Intrinsics& k,
                const Pose& world_from_cam, int col, int row) {
  const Eigen::Vector3d dir =
      world_from_cam.rotation * Eigen::Vector3d((col - k.cx) / k.fx, (row - k.cy) / k.fy, 1.0);
  const Eigen::Vector3d& o = world_from_cam.translation;
  double best = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    for (double plane : {lo[axis], hi[axis]}) {
      if (std::abs(dir[axis]) < 1e-12) continue;
      const double t = (plane - o[axis]) / dir[axis];
      if (t > 0) best = std::min(best, t);
    }
  }
  return best;  // t along a direction with camera z = 1 is the camera z
}

Pose LookingPose(const Eigen::Vector3d& centre, double yaw_deg, double pitch_deg, double roll_deg) {
  // Camera looking along world +y (z forward = +y, x right = +x, y down = -z), then rotated.
  Eigen::Matrix3d base;
  base << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  const double d = M_PI / 180.0;
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(yaw_deg * d, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(pitch_deg * d, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix() *
                            base * Eigen::AngleAxisd(roll_deg * d, Eigen::Vector3d::UnitZ());
  Pose pose;
  pose.rotation = Eigen::Quaterniond(r);
  pose.translation = centre;
  return pose;
}

const Intrinsics kSmallCamera{200.0, 210.0, 66.0, 121.0, 135, 240};

TEST(RenderScene, BoxRoomDepthMatchesClosedFormWithin1mm) {
  const Eigen::Vector3d lo(-2.0, -3.0, 0.0), hi(2.5, 3.5, 2.6);
  auto scene = RenderScene::Create(BoxRoom(lo.cast<float>(), hi.cast<float>()));
  ASSERT_TRUE(scene.ok()) << scene.message();
  for (const Pose& pose :
       {LookingPose({0.3, -0.5, 1.2}, 30, -10, 5), LookingPose({-1.5, 2.0, 0.4}, 200, 25, -3)}) {
    const RenderedFrame frame = scene->Render(kSmallCamera, pose);
    ASSERT_EQ(frame.depth_mm.width, 135);
    ASSERT_EQ(frame.depth_mm.height, 240);
    int checked = 0;
    for (int row = 0; row < 240; ++row) {
      for (int col = 0; col < 135; ++col) {
        const double z_m = BoxDepth(lo, hi, kSmallCamera, pose, col, row);
        ASSERT_LT(z_m, 10.0);
        EXPECT_NEAR(frame.depth_mm.at(col, row), z_m * 1000.0, 1.0) << col << "," << row;
        ++checked;
      }
    }
    EXPECT_EQ(checked, 135 * 240);
  }
}

TEST(RenderScene, SingleRaysAndPacketsGiveTheSameImage) {
  Mesh mesh = BoxRoom({-2, -3, 0}, {2.5f, 3.5f, 2.6f});
  AddQuad(mesh, {-0.5f, 1.0f, 0.2f}, {0.5f, 1.2f, 0.2f}, {0.5f, 1.2f, 1.5f}, {-0.5f, 1.0f, 1.5f}, 4,
          2);
  mesh.vertex_instance_ids.resize(mesh.vertices.size(), 0);
  mesh.vertex_class_ids.resize(mesh.vertices.size(), 0);
  auto scene = RenderScene::Create(mesh);
  ASSERT_TRUE(scene.ok()) << scene.message();
  RenderOptions options;
  options.instances = true;
  const Pose pose = LookingPose({0.1, -1.0, 1.0}, 5, 0, 0);
  const RenderedFrame packets = scene->Render(kSmallCamera, pose, options);
  options.ray_mode = RayMode::kSingleRays;
  const RenderedFrame single = scene->Render(kSmallCamera, pose, options);
  EXPECT_EQ(packets.depth_mm.pixels, single.depth_mm.pixels);
  EXPECT_EQ(packets.instance_ids.pixels, single.instance_ids.pixels);
  int quad_px = 0;
  for (std::uint16_t id : packets.instance_ids.pixels) quad_px += id == 4;
  EXPECT_GT(quad_px, 100);
}

// A UV sphere of radius r around c, fine enough (sagitta < 0.1 mm) for a 1 mm comparison.
Mesh Sphere(const Eigen::Vector3f& c, float r, int slices, int stacks) {
  Mesh mesh;
  for (int i = 0; i <= stacks; ++i) {
    const double theta = M_PI * i / stacks;
    for (int j = 0; j < slices; ++j) {
      const double phi = 2 * M_PI * j / slices;
      mesh.vertices.push_back(c + r * Eigen::Vector3f(std::sin(theta) * std::cos(phi),
                                                      std::sin(theta) * std::sin(phi),
                                                      std::cos(theta)));
    }
  }
  for (int i = 0; i < stacks; ++i) {
    for (int j = 0; j < slices; ++j) {
      const int a = i * slices + j, b = i * slices + (j + 1) % slices;
      const int c2 = a + slices, d = b + slices;
      mesh.triangles.emplace_back(a, c2, b);
      mesh.triangles.emplace_back(b, c2, d);
    }
  }
  return mesh;
}

TEST(RenderScene, SphereDepthMatchesClosedFormWithin1mm) {
  const Eigen::Vector3d centre(0.2, 3.0, 1.0);
  const double radius = 0.8;
  auto scene = RenderScene::Create(Sphere(centre.cast<float>(), radius, 720, 360));
  ASSERT_TRUE(scene.ok()) << scene.message();
  const Pose pose = LookingPose({0.0, 0.0, 1.1}, 0, 0, 10);
  const RenderedFrame frame = scene->Render(kSmallCamera, pose);
  int inner = 0, outside = 0;
  for (int row = 0; row < 240; ++row) {
    for (int col = 0; col < 135; ++col) {
      const Eigen::Vector3d d = pose.rotation * kSmallCamera.BackProject(col, row, 1.0);
      const Eigen::Vector3d oc = pose.translation - centre;
      // |o + t d - c|^2 = r^2: a t^2 + 2 b t + c = 0
      const double a = d.squaredNorm(), b = oc.dot(d), c = oc.squaredNorm() - radius * radius;
      const double closest = std::sqrt(std::max(0.0, oc.squaredNorm() - b * b / a));
      if (closest < 0.9 * radius) {
        const double t = (-b - std::sqrt(b * b - a * c)) / a;
        EXPECT_NEAR(frame.depth_mm.at(col, row), t * 1000.0, 1.0) << col << "," << row;
        ++inner;
      } else if (closest > radius) {
        EXPECT_EQ(frame.depth_mm.at(col, row), 0) << col << "," << row;
        ++outside;
      }
    }
  }
  EXPECT_GT(inner, 1000);
  EXPECT_GT(outside, 1000);
}

TEST(RenderScene, DcreOfOwnRenderedDepthIsZero) {
  // DCRE (metrics/dcre.h): the rendered depth evaluated against its own pose.
  auto scene = RenderScene::Create(BoxRoom({-2, -3, 0}, {2.5f, 3.5f, 2.6f}));
  ASSERT_TRUE(scene.ok()) << scene.message();
  const Pose pose = LookingPose({0.3, -0.5, 1.2}, 30, -10, 5);
  const RenderedFrame frame = scene->Render(kSmallCamera, pose);
  Expected<double> own = Dcre(frame.depth_mm, kSmallCamera, pose, pose);
  ASSERT_TRUE(own.ok()) << own.message();
  EXPECT_NEAR(*own, 0.0, 1e-9);
  // And the depth is the geometry: a pose 10 cm off gives the displacement the closed-form
  // depth gives (same DCRE to 1e-4 from mm rounding).
  Pose off = pose;
  off.translation.x() += 0.1;
  DepthImage exact(135, 240);
  for (int row = 0; row < 240; ++row) {
    for (int col = 0; col < 135; ++col) {
      exact.at(col, row) = static_cast<std::uint16_t>(std::lround(
          1000.0 * BoxDepth({-2, -3, 0}, {2.5, 3.5, 2.6}, kSmallCamera, pose, col, row)));
    }
  }
  Expected<double> rendered_off = Dcre(frame.depth_mm, kSmallCamera, pose, off);
  Expected<double> exact_off = Dcre(exact, kSmallCamera, pose, off);
  ASSERT_TRUE(rendered_off.ok() && exact_off.ok());
  EXPECT_GT(*rendered_off, 0.01);
  EXPECT_NEAR(*rendered_off, *exact_off, 1e-4);
}

TEST(RenderScene, NearAndFarClip) {
  Mesh mesh;
  AddFrontQuad(mesh, -5, 5, -5, 5, 0.05f);  // closer than near: ignored
  AddFrontQuad(mesh, -5, 0, -5, 5, 2.0f);   // left half at 2 m
  AddFrontQuad(mesh, 0, 5, -5, 5, 6.0f);    // right half at 6 m
  auto scene = RenderScene::Create(mesh);
  ASSERT_TRUE(scene.ok()) << scene.message();
  const Intrinsics k{100, 100, 49.5, 49.5, 100, 100};
  RenderOptions options;
  options.far_m = 5.0;
  const RenderedFrame frame = scene->Render(k, Pose{}, options);
  EXPECT_EQ(frame.depth_mm.at(10, 50), 2000);
  EXPECT_EQ(frame.depth_mm.at(90, 50), 0);  // beyond far
  options.far_m = 10.0;
  EXPECT_EQ(scene->Render(k, Pose{}, options).depth_mm.at(90, 50), 6000);
  options.near_m = 0.01;  // now the close quad is hit: depth 50 mm
  EXPECT_EQ(scene->Render(k, Pose{}, options).depth_mm.at(90, 50), 50);
}

TEST(RenderScene, CheckerTexturedQuadTexelsBilinearAndInstanceIds) {
  // A 2 m x 2 m quad at z = 2 m in front of the identity camera with fx = 160 covers cols
  // 20..180; its 4x4 texels are 40 px wide, so texel (i, j) has its centre at pixel
  // (40 + 40 i, 40 + 40 j) (v up in OBJ = image row 0 of the texture at the top).
  Mesh mesh;
  AddFrontQuad(mesh, -1, 1, -1, 1, 2.0f, /*instance=*/6, /*cls=*/2);
  // Corners (x0,y0) (x1,y0) (x1,y1) (x0,y1); y0 = -1 is the top of the image: v = 1.
  for (int t = 0; t < 2; ++t) {
    const Eigen::Vector2f uv[4] = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
    const int corners[2][3] = {{0, 1, 2}, {0, 2, 3}};
    for (int k = 0; k < 3; ++k) mesh.corner_uvs.push_back(uv[corners[t][k]]);
  }
  mesh.texture = ColorImage(4, 4);
  auto texel = [](int i, int j) {
    return Rgb8{static_cast<std::uint8_t>(40 + 50 * i), static_cast<std::uint8_t>(30 + 60 * j),
                static_cast<std::uint8_t>((i + j) % 2 == 0 ? 250 : 10)};
  };
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 4; ++i) mesh.texture.at(i, j) = texel(i, j);
  }
  auto scene = RenderScene::Create(mesh);
  ASSERT_TRUE(scene.ok()) << scene.message();
  const Intrinsics k{160, 160, 100, 100, 200, 200};
  RenderOptions options;
  options.color = true;
  options.instances = true;
  const RenderedFrame frame = scene->Render(k, Pose{}, options);
  // Instance and class ids on the same textured quad: 6 / 2 on every pixel it covers (x in
  // [-1, 1] at z = 2: cols and rows 20..180), 0 elsewhere.
  int id_px = 0;
  for (int row = 0; row < 200; ++row) {
    for (int col = 0; col < 200; ++col) {
      const bool inside = col >= 20 && col <= 180 && row >= 20 && row <= 180;
      const bool interior = col > 20 && col < 180 && row > 20 && row < 180;
      const std::uint16_t id = frame.instance_ids.at(col, row);
      if (interior) {
        EXPECT_EQ(id, 6) << col << "," << row;
        EXPECT_EQ(frame.class_ids.at(col, row), 2) << col << "," << row;
      } else if (!inside) {
        EXPECT_EQ(id, 0) << col << "," << row;
      }
      id_px += id == 6;
      EXPECT_EQ(id == 6, frame.depth_mm.at(col, row) != 0) << col << "," << row;
    }
  }
  EXPECT_GE(id_px, 159 * 159);
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(frame.color.at(40 + 40 * i, 40 + 40 * j), texel(i, j)) << i << "," << j;
    }
  }
  // Halfway between texel centres (0,1) and (1,1) horizontally: the average, to rounding.
  const Rgb8 mid = frame.color.at(60, 80);
  EXPECT_NEAR(mid.r, (texel(0, 1).r + texel(1, 1).r) / 2.0, 1.0);
  EXPECT_NEAR(mid.b, (texel(0, 1).b + texel(1, 1).b) / 2.0, 1.0);
  EXPECT_EQ(frame.color.at(5, 5), (Rgb8{0, 0, 0}));  // miss: black
  EXPECT_EQ(frame.depth_mm.at(100, 100), 2000);
}

TEST(RenderScene, VertexColoursInterpolate) {
  Mesh mesh;
  AddFrontQuad(mesh, -1, 1, -1, 1, 1.0f);
  mesh.vertex_colors = {{200, 0, 0}, {200, 0, 0}, {0, 0, 100}, {0, 0, 100}};  // top red
  auto scene = RenderScene::Create(mesh);
  ASSERT_TRUE(scene.ok()) << scene.message();
  RenderOptions options;
  options.color = true;
  const RenderedFrame frame = scene->Render({100, 100, 100, 100, 201, 201}, Pose{}, options);
  EXPECT_EQ(frame.color.at(100, 100), (Rgb8{100, 0, 50}));  // y = 0: halfway
  EXPECT_EQ(frame.color.at(100, 50), (Rgb8{150, 0, 25}));   // y = -0.5
}

TEST(RenderScene, InstanceAndClassIdsOfNearestVertex) {
  Mesh mesh;
  AddFrontQuad(mesh, -1, 0, -1, 1, 2.0f, /*instance=*/5, /*cls=*/7);
  AddFrontQuad(mesh, 0, 1, -1, 1, 2.0f, /*instance=*/9, /*cls=*/3);
  // A quad whose corners carry different ids: each pixel takes its nearest corner's id.
  AddQuad(mesh, {-1, 1.5f, 2}, {1, 1.5f, 2}, {1, 3.5f, 2}, {-1, 3.5f, 2});
  for (int k = 0; k < 4; ++k) mesh.vertex_instance_ids[8 + k] = static_cast<std::uint16_t>(11 + k);
  auto scene = RenderScene::Create(mesh);
  ASSERT_TRUE(scene.ok()) << scene.message();
  const Intrinsics k{100, 100, 100.5, 100.5, 201, 301};
  RenderOptions options;
  options.instances = true;
  const RenderedFrame frame = scene->Render(k, Pose{}, options);
  EXPECT_EQ(frame.instance_ids.at(60, 100), 5);
  EXPECT_EQ(frame.class_ids.at(60, 100), 7);
  EXPECT_EQ(frame.instance_ids.at(140, 100), 9);
  EXPECT_EQ(frame.class_ids.at(140, 100), 3);
  EXPECT_EQ(frame.instance_ids.at(10, 10), 0);  // miss
  // Rows 175..275 show the mixed quad (y from 1.5 to 3.5 at z = 2: row = 100.5 + 50 y).
  EXPECT_EQ(frame.instance_ids.at(55, 180), 11);   // near corner (-1, 1.5)
  EXPECT_EQ(frame.instance_ids.at(145, 180), 12);  // near corner (1, 1.5)
  EXPECT_EQ(frame.instance_ids.at(145, 270), 13);  // near corner (1, 3.5)
  EXPECT_EQ(frame.instance_ids.at(55, 270), 14);   // near corner (-1, 3.5)
  EXPECT_EQ(frame.class_ids.at(55, 180), 0);
}

TEST(RenderScene, VisibilityWithKnownOccluderAndTruncation) {
  // Identity camera, fx = fy = 100, cx = cy = 100, 200 x 200. Edges sit on half pixels.
  const Intrinsics k{100, 100, 100, 100, 200, 200};
  Mesh mesh;
  AddFrontQuad(mesh, -30, 30, -30, 30, 5.0f, /*instance=*/1, /*cls=*/1);  // back wall
  // Target at z = 3: col = 100 + 100 x / 3, x = +-0.615 -> cols 80..120, rows 80..120.
  AddFrontQuad(mesh, -0.615f, 0.615f, -0.615f, 0.615f, 3.0f, 3, 8);
  // Occluder at z = 2: col = 100 + 50 x; x in [0.01, 0.61] -> cols 101..130; y -> rows 80..130.
  AddFrontQuad(mesh, 0.01f, 0.61f, -0.41f, 0.61f, 2.0f, 2, 5);
  // Truncated quad at z = 4: col = 100 + 25 x; x in [3.22, 5.22] -> cols 181..230 (19 inside),
  // y in [-0.38, 0.42] -> rows 91..110.
  AddFrontQuad(mesh, 3.22f, 5.22f, -0.38f, 0.42f, 4.0f, 4, 6);
  auto scene = RenderScene::Create(mesh);
  ASSERT_TRUE(scene.ok()) << scene.message();
  const std::vector<InstanceVisibility> table = scene->Visibility(k, Pose{});
  ASSERT_EQ(table.size(), 4u);
  auto row = [&](std::uint16_t id) -> const InstanceVisibility& {
    for (const auto& v : table) {
      if (v.instance_id == id) return v;
    }
    throw std::runtime_error("no row");
  };
  const InstanceVisibility& target = row(3);
  EXPECT_EQ(target.class_id, 8);
  EXPECT_EQ(target.visible_px, 41 * 21);
  EXPECT_EQ(target.alone_px, 41 * 41);
  EXPECT_DOUBLE_EQ(target.occlusion_ratio, 21.0 / 41.0);
  EXPECT_DOUBLE_EQ(target.truncation_ratio, 1.0);
  EXPECT_EQ(target.min_col, 80);
  EXPECT_EQ(target.max_col, 100);
  EXPECT_EQ(target.min_row, 80);
  EXPECT_EQ(target.max_row, 120);
  const InstanceVisibility& occluder = row(2);
  EXPECT_EQ(occluder.visible_px, 30 * 51);
  EXPECT_DOUBLE_EQ(occluder.occlusion_ratio, 1.0);
  const InstanceVisibility& cut = row(4);
  EXPECT_EQ(cut.visible_px, 19 * 20);
  EXPECT_EQ(cut.wide_fov_px, 50 * 20);
  EXPECT_DOUBLE_EQ(cut.truncation_ratio, 19.0 / 50.0);
  EXPECT_DOUBLE_EQ(cut.occlusion_ratio, 1.0);
  EXPECT_EQ(cut.min_col, 181);
  EXPECT_EQ(cut.max_col, 199);
  const InstanceVisibility& wall = row(1);
  EXPECT_LT(wall.occlusion_ratio, 1.0);
  EXPECT_LT(wall.truncation_ratio, 1.0);
  EXPECT_EQ(wall.visible_px, 200 * 200 - 41 * 21 - 30 * 51 - 19 * 20);
}

TEST(RenderScene, RejectsInvalidMeshes) {
  Mesh mesh;
  AddFrontQuad(mesh, -1, 1, -1, 1, 2.0f);
  Mesh bad_index = mesh;
  bad_index.triangles[1][2] = 17;
  auto r1 = RenderScene::Create(bad_index);
  ASSERT_FALSE(r1.ok());
  EXPECT_NE(r1.message().find("vertex index 17 out of range"), std::string::npos) << r1.message();
  Mesh no_texture = mesh;
  no_texture.corner_uvs.assign(6, Eigen::Vector2f(0, 0));
  auto r2 = RenderScene::Create(no_texture);
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.message().find("no texture"), std::string::npos) << r2.message();
  Mesh short_colors = mesh;
  short_colors.vertex_colors.resize(3);
  EXPECT_FALSE(RenderScene::Create(short_colors).ok());
  Mesh nan_vertex = mesh;
  nan_vertex.vertices[2].x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(RenderScene::Create(nan_vertex).ok());
  EXPECT_TRUE(RenderScene::Create(Mesh{}).ok());  // empty mesh: every pixel misses
}

TEST(RenderScene, RenderIsSafeFromManyThreadsAndAfterMove) {
  auto created = RenderScene::Create(BoxRoom({-2, -3, 0}, {2.5f, 3.5f, 2.6f}));
  ASSERT_TRUE(created.ok());
  RenderScene scene = std::move(created.value());
  const Pose pose = LookingPose({0.3, -0.5, 1.2}, 30, -10, 5);
  const RenderedFrame reference = scene.Render(kSmallCamera, pose);
  std::vector<std::optional<RenderedFrame>> frames(8);
  std::vector<std::thread> threads;
  for (auto& f : frames) threads.emplace_back([&] { f = scene.Render(kSmallCamera, pose); });
  for (auto& t : threads) t.join();
  for (auto& f : frames) EXPECT_EQ(f->depth_mm.pixels, reference.depth_mm.pixels);
}

}  // namespace
}  // namespace rio10
