// The SIMD lanes (render/lane_shading.h) against the scalar shading they replace, pixel for
// pixel, on the synthetic world's scan meshes: several poses and image sizes (packets partly
// outside the image on the right and at the bottom), texture coordinates pushed past the edges
// (clamped lookups), vertex colours, grey, ids of one kind, a labels mesh, depth beyond 16 bits,
// and renders into reused, dirty frames.
#include "render/lane_shading.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "eval/synth/synth_rescan.h"
#include "eval/synth/synth_room.h"
#include "eval/synth/synth_trajectory.h"
#include "render/render_scene.h"

namespace rio10 {
namespace {

constexpr std::uint64_t kSeed = 7;

const Mesh& ScanMesh() {
  static const Mesh mesh = [] {
    const SynthRoom room = MakeSynthRoom(1, kSeed);
    return BuildScanMesh(room, MakeSynthScan(room, 2, kSeed));
  }();
  return mesh;
}

std::vector<Pose> Poses() {
  const SynthRoom room = MakeSynthRoom(1, kSeed);
  std::vector<Pose> poses;
  for (const SynthFrame& f : MakeSynthTrajectory(room, 2, 5, kSeed))
    poses.push_back(f.world_from_cam);
  // From 66 m away, looking back at the room: misses around it and depths past 65.535 m.
  Pose far = poses.front();
  far.translation -= far.rotation.toRotationMatrix().col(2) * 66.0;
  poses.push_back(far);
  return poses;
}

Intrinsics Camera(int width_px, int height_px) {
  const double s = width_px / 540.0;
  return {720 * s, 715 * s, 270.3 * s, 479.6 * height_px / 960.0, width_px, height_px};
}

RenderOptions AllImages(ShadeMode mode) {
  RenderOptions options;
  options.color = options.instances = true;
  options.far_m = 80;
  options.shade_mode = mode;
  return options;
}

template <typename T>
std::string FirstDifference(const Image<T>& simd, const Image<T>& scalar, const char* what) {
  if (simd.width != scalar.width || simd.height != scalar.height) {
    return std::string(what) + ": sizes differ";
  }
  for (int row = 0; row < simd.height; ++row) {
    for (int col = 0; col < simd.width; ++col) {
      if (!(simd.at(col, row) == scalar.at(col, row))) {
        return std::string(what) + " differs at pixel (" + std::to_string(col) + ", " +
               std::to_string(row) + ")";
      }
    }
  }
  return {};
}

std::string FirstDifference(const RenderedFrame& simd, const RenderedFrame& scalar) {
  for (const std::string& d : {FirstDifference(simd.depth_mm, scalar.depth_mm, "depth"),
                               FirstDifference(simd.color, scalar.color, "colour"),
                               FirstDifference(simd.instance_ids, scalar.instance_ids, "instance"),
                               FirstDifference(simd.class_ids, scalar.class_ids, "class")}) {
    if (!d.empty()) return d;
  }
  return {};
}

// The SIMD paths this CPU runs: the widest (16 lanes with AVX-512) and 8 AVX2 lanes.
std::vector<ShadeMode> SimdModes() {
  if (lane_shading::AvailableLanes() == 0) return {};
  if (lane_shading::AvailableLanes() == 8) return {ShadeMode::kSimdLanes};
  return {ShadeMode::kSimdLanes, ShadeMode::kAvx2Lanes};
}

// Renders every pose at several sizes with each SIMD path and the scalar one and expects the same
// bytes; the scalar renders must have at least `min_colors` distinct colours (so that a test sees
// it shaded something).
void ExpectLanesMatchScalar(const Mesh& mesh, std::size_t min_colors = 2,
                            const std::vector<Pose>& poses = Poses()) {
  if (SimdModes().empty()) GTEST_SKIP() << "no AVX2 on this CPU";
  const auto scene = RenderScene::Create(mesh);
  ASSERT_TRUE(scene.ok()) << scene.message();
  std::set<std::uint32_t> colors;
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{540, 960}, {97, 61}, {13, 3}}) {
    const Intrinsics k = Camera(w, h);
    int pose_index = 0;
    for (const Pose& pose : poses) {
      const RenderedFrame scalar = scene->Render(k, pose, AllImages(ShadeMode::kScalar));
      for (const ShadeMode mode : SimdModes()) {
        const RenderedFrame simd = scene->Render(k, pose, AllImages(mode));
        EXPECT_EQ(FirstDifference(simd, scalar), "")
            << w << "x" << h << " pose " << pose_index
            << (mode == ShadeMode::kAvx2Lanes ? ", 8 AVX2 lanes" : ", widest lanes");
      }
      for (const Rgb8& c : scalar.color.pixels) colors.insert(c.r | c.g << 8 | c.b << 16);
      ++pose_index;
    }
  }
  EXPECT_GE(colors.size(), min_colors);
}

TEST(LaneShading, TexturedScanMeshMatchesScalar) { ExpectLanesMatchScalar(ScanMesh(), 1000); }

TEST(LaneShading, TextureCoordinatesPastTheEdgesClampLikeScalar) {
  Mesh mesh = ScanMesh();
  for (Eigen::Vector2f& uv : mesh.corner_uvs) uv = uv * 1.7f - Eigen::Vector2f(0.35f, 0.4f);
  ExpectLanesMatchScalar(mesh, 1000);
}

TEST(LaneShading, TexelCentresAndExactEdgesMatchScalar) {
  // Coordinates on texel centres, 0 and 1 exactly, so that bilinear weights hit 0 and 0.5.
  Mesh mesh = ScanMesh();
  const float w = static_cast<float>(mesh.texture.width);
  for (std::size_t i = 0; i < mesh.corner_uvs.size(); ++i) {
    Eigen::Vector2f& uv = mesh.corner_uvs[i];
    if (i % 3 == 0) uv = Eigen::Vector2f(0.0f, 1.0f);
    if (i % 3 == 1) uv.x() = (std::floor(uv.x() * w) + 0.5f) / w;
    if (i % 3 == 2) uv.y() = 1.0f;
  }
  ExpectLanesMatchScalar(mesh);
}

TEST(LaneShading, TinyAndOddTexturesClampLikeScalar) {
  // One texel wide or high (both neighbours of a lookup are the same texel), two, and odd sizes;
  // coordinates past every edge so that rows and columns clamp on both sides.
  for (const auto& [w, h] :
       std::vector<std::pair<int, int>>{{1, 1}, {2, 1}, {1, 2}, {3, 5}, {7, 3}}) {
    Mesh mesh = ScanMesh();
    mesh.texture = ColorImage(w, h);
    for (int i = 0; i < w * h; ++i) {
      mesh.texture.pixels[static_cast<std::size_t>(i)] = {static_cast<std::uint8_t>(40 + 50 * i),
                                                          static_cast<std::uint8_t>(250 - 30 * i),
                                                          static_cast<std::uint8_t>(7 * i * i)};
    }
    for (Eigen::Vector2f& uv : mesh.corner_uvs) uv = uv * 1.7f - Eigen::Vector2f(0.35f, 0.4f);
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h) + " texture");
    ExpectLanesMatchScalar(mesh, w * h == 1 ? 2 : 50);
  }
}

// A wall 2 m in front of the identity pose, 4 m wide and high, cut into n x n squares of two
// triangles: texture coordinates, colours and ids differ per vertex.
Mesh WallMesh(int n) {
  Mesh mesh;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const float x = static_cast<float>(i) / n, y = static_cast<float>(j) / n;
      const int k = j * (n + 1) + i;
      mesh.vertices.emplace_back(4 * x - 2, 4 * y - 2, 2 + 0.3f * x);
      mesh.vertex_colors.push_back({static_cast<std::uint8_t>(37 * k),
                                    static_cast<std::uint8_t>(91 * k + 5),
                                    static_cast<std::uint8_t>(k * k)});
      mesh.vertex_instance_ids.push_back(static_cast<std::uint16_t>(1 + k % 61));
      mesh.vertex_class_ids.push_back(static_cast<std::uint16_t>(1 + k % 17));
    }
  }
  auto vertex = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      for (const Eigen::Vector3i& t :
           {Eigen::Vector3i(vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1)),
            Eigen::Vector3i(vertex(i, j), vertex(i + 1, j + 1), vertex(i, j + 1))}) {
        mesh.triangles.push_back(t);
        for (int c = 0; c < 3; ++c) {
          const Eigen::Vector3f& p = mesh.vertices[static_cast<std::size_t>(t[c])];
          mesh.corner_uvs.emplace_back((p.x() + 2) / 4, (p.y() + 2) / 4);
        }
      }
    }
  }
  mesh.texture = ColorImage(64, 48);
  for (std::size_t i = 0; i < mesh.texture.pixels.size(); ++i) {
    mesh.texture.pixels[i] = {static_cast<std::uint8_t>(3 * i), static_cast<std::uint8_t>(i / 5),
                              static_cast<std::uint8_t>(255 - i % 199)};
  }
  return mesh;
}

TEST(LaneShading, CoarseAndFineTrianglesMatchScalar) {
  // Squares larger than the image (every row of 8 lanes on one triangle but along the diagonal),
  // tens of pixels, and a pixel or less (rows on up to 8 triangles); straight on and turned.
  Pose turned;
  turned.rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX());
  turned.translation = Eigen::Vector3d(0.4, -0.1, 0.5);
  for (const int n : {1, 8, 300}) {
    SCOPED_TRACE(std::to_string(n) + " x " + std::to_string(n) + " squares");
    Mesh textured = WallMesh(n);
    ExpectLanesMatchScalar(textured, 50, {Pose(), turned});
    Mesh coloured = std::move(textured);
    coloured.corner_uvs.clear();
    coloured.texture = ColorImage();
    ExpectLanesMatchScalar(coloured, n == 1 ? 50 : 1000, {Pose(), turned});
  }
}

TEST(LaneShading, VertexColoursMatchScalar) {
  Mesh mesh = ScanMesh();
  ASSERT_FALSE(mesh.vertex_colors.empty());
  mesh.corner_uvs.clear();
  mesh.texture = ColorImage();
  ExpectLanesMatchScalar(mesh, 100);
}

TEST(LaneShading, GreyAndClassIdsOnlyMatchScalar) {
  Mesh mesh = ScanMesh();
  mesh.corner_uvs.clear();
  mesh.texture = ColorImage();
  mesh.vertex_colors.clear();
  mesh.vertex_instance_ids.clear();
  ExpectLanesMatchScalar(mesh, 2);  // grey and black
}

TEST(LaneShading, LabelsMeshIdsMatchScalar) {
  Mesh mesh = ScanMesh();
  auto labels = std::make_shared<Mesh>();
  labels->vertices = mesh.vertices;
  labels->triangles = mesh.triangles;
  labels->vertex_instance_ids = mesh.vertex_instance_ids;
  // Shift the ids so that they differ from anything the main mesh could give.
  for (std::uint16_t& id : labels->vertex_instance_ids) id = static_cast<std::uint16_t>(id + 100);
  mesh.vertex_instance_ids.clear();
  mesh.vertex_class_ids.clear();
  mesh.labels_mesh = labels;
  ExpectLanesMatchScalar(mesh, 1000);
}

TEST(LaneShading, RenderIntoReusedDirtyFramesGivesTheFreshImages) {
  const auto scene = RenderScene::Create(ScanMesh());
  ASSERT_TRUE(scene.ok()) << scene.message();
  const std::vector<Pose> poses = Poses();
  for (const ShadeMode mode : {ShadeMode::kSimdLanes, ShadeMode::kAvx2Lanes, ShadeMode::kScalar}) {
    RenderedFrame reused;
    for (const auto& [w, h] : std::vector<std::pair<int, int>>{{97, 61}, {97, 61}, {540, 960}}) {
      for (const Pose& pose : poses) {
        // Dirty every buffer the next render may reuse.
        std::fill(reused.depth_mm.pixels.begin(), reused.depth_mm.pixels.end(), 0xABCD);
        std::fill(reused.color.pixels.begin(), reused.color.pixels.end(), Rgb8{1, 2, 3});
        std::fill(reused.instance_ids.pixels.begin(), reused.instance_ids.pixels.end(), 77);
        std::fill(reused.class_ids.pixels.begin(), reused.class_ids.pixels.end(), 78);
        const RenderOptions options = AllImages(mode);
        scene->Render(Camera(w, h), pose, options, reused);
        EXPECT_EQ(FirstDifference(reused, scene->Render(Camera(w, h), pose, options)), "");
      }
    }
    // Images no longer asked are emptied, as a fresh render leaves them.
    RenderOptions depth_only = AllImages(mode);
    depth_only.color = depth_only.instances = false;
    scene->Render(Camera(97, 61), poses.front(), depth_only, reused);
    EXPECT_TRUE(reused.color.empty());
    EXPECT_TRUE(reused.instance_ids.empty());
    EXPECT_EQ(reused.depth_mm.width, 97);
  }
}

TEST(LaneShading, WithoutClassIdsTheRestIsTheSame) {
  const auto scene = RenderScene::Create(ScanMesh());
  ASSERT_TRUE(scene.ok()) << scene.message();
  for (const ShadeMode mode : {ShadeMode::kSimdLanes, ShadeMode::kAvx2Lanes, ShadeMode::kScalar}) {
    RenderOptions no_classes = AllImages(mode);
    no_classes.class_ids = false;
    RenderedFrame reused = scene->Render(Camera(97, 61), Poses().front(), AllImages(mode));
    for (const Pose& pose : Poses()) {
      RenderedFrame all = scene->Render(Camera(97, 61), pose, AllImages(mode));
      ASSERT_FALSE(all.class_ids.empty());
      scene->Render(Camera(97, 61), pose, no_classes, reused);
      EXPECT_TRUE(reused.class_ids.empty());
      all.class_ids = {};
      EXPECT_EQ(FirstDifference(reused, all), "");
    }
  }
}

TEST(LaneShading, DepthOnlyAndIdsOnlyMatchScalar) {
  if (SimdModes().empty()) GTEST_SKIP() << "no AVX2 on this CPU";
  const auto scene = RenderScene::Create(ScanMesh());
  ASSERT_TRUE(scene.ok()) << scene.message();
  for (const Pose& pose : Poses()) {
    for (const int which : {0, 2, 4, 6}) {
      RenderOptions simd = AllImages(which < 4 ? ShadeMode::kSimdLanes : ShadeMode::kAvx2Lanes);
      simd.color = false;
      simd.depth = which % 4 == 0;
      simd.instances = which % 4 == 2;
      RenderOptions scalar = simd;
      scalar.shade_mode = ShadeMode::kScalar;
      EXPECT_EQ(FirstDifference(scene->Render(Camera(97, 61), pose, simd),
                                scene->Render(Camera(97, 61), pose, scalar)),
                "");
    }
  }
}

}  // namespace
}  // namespace rio10
