// Renderer throughput (docs/PERFORMANCE.md, section "Renderer"): depth-only frames/s and
// Mrays/s at 540x960 on a generated ~300k-triangle room, 16-ray packets over 8x8 tiles versus
// one rtcIntersect1 call per pixel on the same scene and threads, plus a plain serial
// rtcIntersect1 loop written directly against Embree; and the encode cost of the 16-bit PNG
// writer alone (OpenCV at zlib level 1); and the depth + colour + ids render of `rio10 stats`
// with scalar shading or SIMD lanes, into fresh or reused frames (BM_StatsRender).
//   build/bench/render_bench --benchmark_min_time=2
#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>
#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <memory>
#include <random>
#include <vector>

#include "render/image_writers.h"
#include "render/mesh_io.h"
#include "render/render_scene.h"

namespace rio10 {
namespace {

constexpr int kWidth = 540, kHeight = 960;
const Intrinsics kCamera{760.0, 760.0, 270.0, 480.0, kWidth, kHeight};

void AddGrid(Mesh& mesh, const Eigen::Vector3f& origin, const Eigen::Vector3f& du,
             const Eigen::Vector3f& dv, const Eigen::Vector3f& normal, int nu, int nv,
             std::mt19937& rng) {
  std::uniform_real_distribution<float> bump(-0.004f, 0.004f);
  const int base = static_cast<int>(mesh.vertices.size());
  for (int j = 0; j <= nv; ++j) {
    for (int i = 0; i <= nu; ++i) {
      mesh.vertices.push_back(origin + du * (static_cast<float>(i) / nu) +
                              dv * (static_cast<float>(j) / nv) + normal * bump(rng));
    }
  }
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const int a = base + j * (nu + 1) + i;
      mesh.triangles.emplace_back(a, a + 1, a + nu + 2);
      mesh.triangles.emplace_back(a, a + nu + 2, a + nu + 1);
    }
  }
}

void AddSphere(Mesh& mesh, const Eigen::Vector3f& c, float r, int slices, int stacks) {
  const int base = static_cast<int>(mesh.vertices.size());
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
      const int a = base + i * slices + j, b = base + i * slices + (j + 1) % slices;
      mesh.triangles.emplace_back(a, a + slices, b);
      mesh.triangles.emplace_back(b, a + slices, b + slices);
    }
  }
}

// A 5 m x 6 m x 2.6 m room of bumpy walls (about 183k triangles) with 12 spheres (120k).
const Mesh& RoomMesh() {
  static const Mesh mesh = [] {
    Mesh m;
    std::mt19937 rng(7);
    const float x = 5, y = 6, z = 2.6f;
    AddGrid(m, {0, 0, 0}, {x, 0, 0}, {0, y, 0}, {0, 0, 1}, 180, 210, rng);  // floor
    AddGrid(m, {0, 0, z}, {x, 0, 0}, {0, y, 0}, {0, 0, 1}, 110, 130, rng);  // ceiling
    AddGrid(m, {0, 0, 0}, {x, 0, 0}, {0, 0, z}, {0, 1, 0}, 130, 70, rng);
    AddGrid(m, {0, y, 0}, {x, 0, 0}, {0, 0, z}, {0, 1, 0}, 130, 70, rng);
    AddGrid(m, {0, 0, 0}, {0, y, 0}, {0, 0, z}, {1, 0, 0}, 150, 70, rng);
    AddGrid(m, {x, 0, 0}, {0, y, 0}, {0, 0, z}, {1, 0, 0}, 150, 70, rng);
    std::uniform_real_distribution<float> ux(0.5f, 4.5f), uy(0.5f, 5.5f), uz(0.3f, 1.6f);
    for (int s = 0; s < 12; ++s) AddSphere(m, {ux(rng), uy(rng), uz(rng)}, 0.3f, 100, 50);
    return m;
  }();
  return mesh;
}

const RenderScene& Scene() {
  static const RenderScene scene = [] {
    auto s = RenderScene::Create(RoomMesh());
    if (!s.ok()) throw std::runtime_error(s.message());
    return std::move(s.value());
  }();
  return scene;
}

// Eight views from the middle of the room, turning around.
std::vector<Pose> Views() {
  std::vector<Pose> poses;
  Eigen::Matrix3d base;
  base << 1, 0, 0, 0, 0, 1, 0, -1, 0;  // camera z = world +y, camera y = world -z
  for (int i = 0; i < 8; ++i) {
    Pose p;
    p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(i * M_PI / 4, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(-0.15, Eigen::Vector3d::UnitX()) * base);
    p.translation = {2.5, 3.0, 1.4};
    poses.push_back(p);
  }
  return poses;
}

void RenderDepth(benchmark::State& state, RayMode mode) {
  std::unique_ptr<tbb::global_control> threads;
  if (state.range(0) > 0) {
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    state.range(0));
  }
  const RenderScene& scene = Scene();
  const std::vector<Pose> views = Views();
  RenderOptions options;
  options.ray_mode = mode;
  std::size_t frame = 0;
  for (auto _ : state) {
    RenderedFrame out = scene.Render(kCamera, views[frame++ % views.size()], options);
    benchmark::DoNotOptimize(out.depth_mm.pixels.data());
  }
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["Mrays/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kWidth * kHeight / 1e6,
                         benchmark::Counter::kIsRate);
  state.counters["triangles"] = static_cast<double>(RoomMesh().triangles.size());
}

void BM_DepthPackets16(benchmark::State& state) { RenderDepth(state, RayMode::kPackets16); }
void BM_DepthSingleRays(benchmark::State& state) { RenderDepth(state, RayMode::kSingleRays); }
// Argument: worker threads (0 = all cores).
BENCHMARK(BM_DepthPackets16)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DepthSingleRays)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// What `rio10 stats` renders (depth, texture colour, ids) on the room with a 2048 x 896 texture
// and planar UVs, one thread. Args: shading (0 scalar, 1 SIMD lanes), frame (0 fresh per render,
// 1 one frame rendered into again and again). CPU time.
void BM_StatsRender(benchmark::State& state) {
  static const RenderScene scene = [] {
    Mesh m = RoomMesh();
    std::mt19937 rng(3);
    m.texture = ColorImage(2048, 896);
    for (Rgb8& c : m.texture.pixels) {
      c = {static_cast<std::uint8_t>(rng()), static_cast<std::uint8_t>(rng()),
           static_cast<std::uint8_t>(rng())};
    }
    for (const Eigen::Vector3i& t : m.triangles) {
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3f& v = m.vertices[t[k]];
        m.corner_uvs.emplace_back(0.17f * v.x() + 0.05f * v.z(), 0.13f * v.y() + 0.11f * v.z());
      }
    }
    m.vertex_instance_ids.assign(m.vertices.size(), 1);
    m.vertex_class_ids.assign(m.vertices.size(), 3);
    return std::move(RenderScene::Create(std::move(m)).value());
  }();
  const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  const std::vector<Pose> views = Views();
  RenderOptions options;
  options.color = options.instances = true;
  options.shade_mode = state.range(0) == 1 ? ShadeMode::kSimdLanes : ShadeMode::kScalar;
  RenderedFrame reused;
  std::size_t frame = 0;
  for (auto _ : state) {
    const Pose& pose = views[frame++ % views.size()];
    if (state.range(1) == 1) {
      scene.Render(kCamera, pose, options, reused);
      benchmark::DoNotOptimize(reused.color.pixels.data());
    } else {
      RenderedFrame out = scene.Render(kCamera, pose, options);
      benchmark::DoNotOptimize(out.color.pixels.data());
    }
  }
}
BENCHMARK(BM_StatsRender)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

// The plain reference: one thread, one rtcIntersect1 per pixel, depth written per pixel, on a
// scene of the same Embree build with default flags (no tiles, no packets, no TBB).
void BM_DepthPlainSerialLoop(benchmark::State& state) {
  const Mesh& mesh = RoomMesh();
  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(device);
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                        RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                        mesh.vertices.size()));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    for (int k = 0; k < 3; ++k) v[3 * i + k] = mesh.vertices[i][k];
  }
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0,
                                                             RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                             mesh.triangles.size()));
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) idx[3 * t + k] = static_cast<unsigned>(mesh.triangles[t][k]);
  }
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(scene);
  const std::vector<Pose> views = Views();
  std::vector<std::uint16_t> depth(static_cast<std::size_t>(kWidth) * kHeight);
  std::size_t frame = 0;
  for (auto _ : state) {
    const Pose& pose = views[frame++ % views.size()];
    const Eigen::Matrix3d r = pose.rotation.toRotationMatrix();
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (int row = 0; row < kHeight; ++row) {
      for (int col = 0; col < kWidth; ++col) {
        const Eigen::Vector3d d = r * Eigen::Vector3d((col - kCamera.cx) / kCamera.fx,
                                                      (row - kCamera.cy) / kCamera.fy, 1);
        RTCRayHit rh{};
        rh.ray.org_x = static_cast<float>(pose.translation.x());
        rh.ray.org_y = static_cast<float>(pose.translation.y());
        rh.ray.org_z = static_cast<float>(pose.translation.z());
        rh.ray.dir_x = static_cast<float>(d.x());
        rh.ray.dir_y = static_cast<float>(d.y());
        rh.ray.dir_z = static_cast<float>(d.z());
        rh.ray.tnear = 0.1f;
        rh.ray.tfar = 10.0f;
        rh.ray.mask = 0xFFFFFFFFu;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene, &context, &rh);
        depth[static_cast<std::size_t>(row) * kWidth + col] =
            rh.hit.geomID == RTC_INVALID_GEOMETRY_ID
                ? 0
                : static_cast<std::uint16_t>(std::lround(rh.ray.tfar * 1000.0f));
      }
    }
    benchmark::DoNotOptimize(depth.data());
  }
  rtcReleaseScene(scene);
  rtcReleaseDevice(device);
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["Mrays/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kWidth * kHeight / 1e6,
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DepthPlainSerialLoop)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Visibility(benchmark::State& state) {
  // Instance ids: each sphere is one instance, the room shell instance 1.
  static const RenderScene scene = [] {
    Mesh m = RoomMesh();
    m.vertex_instance_ids.assign(m.vertices.size(), 1);
    m.vertex_class_ids.assign(m.vertices.size(), 1);
    const std::size_t spheres_start = m.vertices.size() - 12 * 51 * 100;
    for (std::size_t i = spheres_start; i < m.vertices.size(); ++i) {
      m.vertex_instance_ids[i] = static_cast<std::uint16_t>(2 + (i - spheres_start) / (51 * 100));
    }
    return std::move(RenderScene::Create(std::move(m)).value());
  }();
  const std::vector<Pose> views = Views();
  std::size_t frame = 0;
  for (auto _ : state) {
    auto table = scene.Visibility(kCamera, views[frame++ % views.size()]);
    benchmark::DoNotOptimize(table.data());
  }
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Visibility)->Unit(benchmark::kMillisecond)->UseRealTime();

const DepthImage& DepthToEncode() {
  static const DepthImage depth = Scene().Render(kCamera, Views()[1]).depth_mm;
  return depth;
}

void BM_EncodeDepthPng(benchmark::State& state) {
  const DepthImage& depth = DepthToEncode();
  std::size_t bytes = 0;
  for (auto _ : state) {
    Expected<std::string> png = EncodePng16(depth, 1);
    if (!png.ok()) {
      state.SkipWithError(png.message().c_str());
      return;
    }
    bytes = png->size();
    benchmark::DoNotOptimize(png->data());
  }
  state.counters["bytes"] = static_cast<double>(bytes);
  state.counters["images/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EncodeDepthPng)->Unit(benchmark::kMillisecond)->UseRealTime();

// Reading the ~300k-triangle room back from files our writers produced (in the temp folder).
const std::filesystem::path& MeshFiles() {
  static const std::filesystem::path dir = [] {
    const auto d = std::filesystem::temp_directory_path() / "rio10-render-bench";
    Mesh m = RoomMesh();
    m.vertex_instance_ids.assign(m.vertices.size(), 3);
    m.vertex_class_ids.assign(m.vertices.size(), 5);
    m.corner_uvs.assign(3 * m.triangles.size(), Eigen::Vector2f(0.5f, 0.5f));
    m.texture = ColorImage(1024, 1024, Rgb8{90, 80, 70});
    if (!WritePly(m, d / "labels.ply", true).ok() || !WriteObj(m, d, "mesh").ok()) {
      throw std::runtime_error("cannot write the benchmark meshes to " + d.string());
    }
    return d;
  }();
  return dir;
}

void BM_ReadPlyBinary(benchmark::State& state) {
  const auto path = MeshFiles() / "labels.ply";
  for (auto _ : state) {
    Expected<Mesh> mesh = ReadPlyMesh(path);
    if (!mesh.ok()) state.SkipWithError(mesh.message().c_str());
    benchmark::DoNotOptimize(mesh);
  }
}
BENCHMARK(BM_ReadPlyBinary)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ReadObjWithTexture(benchmark::State& state) {
  const auto path = MeshFiles() / "mesh.obj";
  for (auto _ : state) {
    Expected<Mesh> mesh = ReadObjMesh(path);
    if (!mesh.ok()) state.SkipWithError(mesh.message().c_str());
    benchmark::DoNotOptimize(mesh);
  }
}
BENCHMARK(BM_ReadObjWithTexture)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SceneBuild(benchmark::State& state) {
  for (auto _ : state) {
    auto scene = RenderScene::Create(RoomMesh());
    benchmark::DoNotOptimize(scene);
  }
}
BENCHMARK(BM_SceneBuild)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace rio10

BENCHMARK_MAIN();
