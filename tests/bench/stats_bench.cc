// stats.txt benchmarks (docs/PERFORMANCE.md, "Stats"): pose novelty pruned against brute force
// on the same inputs (identical values asserted before timing, all 16 queries x 5,000 poses), and
// whole-frame statistics (two renders, the four change measures, VoL, Context, pose novelty) on a
// synthetic room at the official 540 x 960 with a 5,000-pose training trajectory.
//   build-*/bench/stats_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "eval/stats/stats_pipeline.h"
#include "eval/stats/view_context.h"
#include "metrics/pose_novelty.h"
#include "render/render_scene.h"

namespace rio10 {
namespace {

// Adds a w x h grid of quads (cell_m) spanning origin + u * a + v * b, random colours.
void AddPanel(Mesh& mesh, const Eigen::Vector3d& origin, const Eigen::Vector3d& a,
              const Eigen::Vector3d& b, double cell_m, std::uint16_t instance, std::mt19937& rng) {
  const int nu = std::max(1, static_cast<int>(a.norm() / cell_m));
  const int nv = std::max(1, static_cast<int>(b.norm() / cell_m));
  std::uniform_int_distribution<int> c(30, 230);
  const Rgb8 tint{static_cast<std::uint8_t>(c(rng)), static_cast<std::uint8_t>(c(rng)),
                  static_cast<std::uint8_t>(c(rng))};
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const int base = static_cast<int>(mesh.vertices.size());
      for (const auto& [di, dj] : {std::pair{0, 0}, {1, 0}, {1, 1}, {0, 1}}) {
        const Eigen::Vector3d p = origin + a * (double(i + di) / nu) + b * (double(j + dj) / nv);
        mesh.vertices.push_back(p.cast<float>());
        const int shade = c(rng) / 3;
        mesh.vertex_colors.push_back({static_cast<std::uint8_t>((tint.r + shade) % 256),
                                      static_cast<std::uint8_t>((tint.g + shade) % 256),
                                      static_cast<std::uint8_t>((tint.b + shade) % 256)});
        mesh.vertex_instance_ids.push_back(instance);
        mesh.vertex_class_ids.push_back(instance);
      }
      mesh.triangles.push_back({base, base + 1, base + 2});
      mesh.triangles.push_back({base, base + 2, base + 3});
    }
  }
}

void AddBox(Mesh& mesh, const Eigen::Vector3d& lo, const Eigen::Vector3d& size,
            std::uint16_t instance, std::mt19937& rng) {
  const Eigen::Vector3d x(size.x(), 0, 0), y(0, size.y(), 0), z(0, 0, size.z());
  AddPanel(mesh, lo, x, y, 0.1, instance, rng);
  AddPanel(mesh, lo + z, x, y, 0.1, instance, rng);
  AddPanel(mesh, lo, x, z, 0.1, instance, rng);
  AddPanel(mesh, lo + y, x, z, 0.1, instance, rng);
  AddPanel(mesh, lo, y, z, 0.1, instance, rng);
  AddPanel(mesh, lo + x, y, z, 0.1, instance, rng);
}

// A 6 x 5 x 2.6 m room with three pieces of furniture; `moved` shifts one of them.
Mesh Room(bool moved) {
  std::mt19937 rng(11);
  Mesh mesh;
  AddBox(mesh, {0, 0, 0}, {6, 5, 2.6}, 1, rng);  // walls, floor, ceiling (seen from inside)
  AddBox(mesh, {moved ? 1.4 : 1.0, 0.3, 0}, {1.2, 0.6, 0.8}, 2, rng);
  AddBox(mesh, {4.2, 3.5, 0}, {1.0, 1.0, 1.6}, 3, rng);
  AddBox(mesh, {2.5, 2.2, 0}, {0.8, 0.8, 0.75}, 4, rng);
  return mesh;
}

// Camera at `centre` looking along yaw (about +Z) and pitch, +Z up (camera x right, y down).
Pose LookPose(const Eigen::Vector3d& centre, double yaw, double pitch) {
  const Eigen::Vector3d f(std::cos(yaw) * std::cos(pitch), std::sin(yaw) * std::cos(pitch),
                          std::sin(pitch));
  const Eigen::Vector3d r = f.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d d = f.cross(r);
  Eigen::Matrix3d m;
  m.col(0) = r;
  m.col(1) = d;
  m.col(2) = f;
  Pose pose;
  pose.rotation = Eigen::Quaterniond(m).normalized();
  pose.translation = centre;
  return pose;
}

// A scan walking a loop around the room, looking outwards with a slow sweep.
std::vector<Pose> Trajectory(int count, double phase, double offset_m) {
  std::vector<Pose> poses;
  for (int i = 0; i < count; ++i) {
    const double t = 2 * M_PI * i / count;
    const Eigen::Vector3d c(3 + (1.6 + offset_m) * std::cos(t),
                            2.5 + (1.2 + offset_m) * std::sin(t), 1.4 + 0.1 * std::sin(5 * t));
    poses.push_back(LookPose(c, t + phase + 0.6 * std::sin(3 * t), -0.15 + 0.1 * std::cos(7 * t)));
  }
  return poses;
}

const Intrinsics kIntrinsics{756.026, 756.832, 270.419, 492.889, 540, 960};

struct Inputs {
  RenderScene scan = RenderScene::Create(Room(true)).value();
  RenderScene reference = RenderScene::Create(Room(false)).value();
  std::vector<Pose> training = Trajectory(5000, 0.0, 0.0);
  std::vector<Pose> queries = Trajectory(16, 0.3, 0.15);
  std::vector<DepthImage> depth;
  std::vector<ColorImage> color;
  Inputs() {
    RenderOptions options;
    options.color = true;
    for (const Pose& q : queries) {
      RenderedFrame f = scan.Render(kIntrinsics, q, options);
      depth.push_back(std::move(f.depth_mm));
      color.push_back(std::move(f.color));
    }
  }
};

const Inputs& SharedInputs() {
  static const Inputs inputs;
  return inputs;
}

// Brute force and pruned search agree exactly on every query (checked before timing).
void CheckIdentical(std::span<const Pose> training, int queries) {
  const Inputs& in = SharedInputs();
  for (int q = 0; q < queries; ++q) {
    const double brute =
        PoseNoveltyBruteForcePx(in.depth[q], kIntrinsics, in.queries[q], training).value();
    const double pruned = PoseNoveltyPx(in.depth[q], kIntrinsics, in.queries[q], training).value();
    if (brute != pruned) {
      std::fprintf(stderr, "MISMATCH query %d: brute %.17g pruned %.17g\n", q, brute, pruned);
      std::abort();
    }
  }
}

// Brute force over 500 training poses (every 10th of the trajectory) vs the pruned search
// on the same 500: the ratio of these two is the speed-up.
std::vector<Pose> EveryTenth() {
  std::vector<Pose> out;
  for (std::size_t j = 0; j < SharedInputs().training.size(); j += 10)
    out.push_back(SharedInputs().training[j]);
  return out;
}

void BM_PoseNoveltyBruteForce500(benchmark::State& state) {
  const Inputs& in = SharedInputs();
  static const std::vector<Pose> training = EveryTenth();
  static const bool checked = (CheckIdentical(training, 4), true);
  (void)checked;
  int q = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        PoseNoveltyBruteForcePx(in.depth[q % 4], kIntrinsics, in.queries[q % 4], training));
    ++q;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PoseNoveltyBruteForce500)->Unit(benchmark::kMillisecond)->Iterations(8);

void BM_PoseNoveltyPruned500(benchmark::State& state) {
  const Inputs& in = SharedInputs();
  static const std::vector<Pose> training = EveryTenth();
  int q = 0;
  PoseNoveltyStats stats;
  std::int64_t summed = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        PoseNoveltyPx(in.depth[q % 4], kIntrinsics, in.queries[q % 4], training, {}, &stats));
    summed += stats.summed;
    ++q;
  }
  state.counters["summed_per_query"] = double(summed) / state.iterations();
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PoseNoveltyPruned500)->Unit(benchmark::kMillisecond)->Iterations(40);

// Brute force over all 5,000 poses for every query, computed once (outside any timing) and
// compared bit for bit with the pruned search below.
const std::vector<double>& BruteForce5000() {
  static const std::vector<double> values = [] {
    const Inputs& in = SharedInputs();
    std::vector<double> out;
    for (std::size_t q = 0; q < in.queries.size(); ++q) {
      out.push_back(
          PoseNoveltyBruteForcePx(in.depth[q], kIntrinsics, in.queries[q], in.training).value());
    }
    return out;
  }();
  return values;
}

// The full 5,000-pose training sequence by brute force, timed directly (not extrapolated).
void BM_PoseNoveltyBruteForce5000(benchmark::State& state) {
  const Inputs& in = SharedInputs();
  int q = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        PoseNoveltyBruteForcePx(in.depth[q % 16], kIntrinsics, in.queries[q % 16], in.training));
    ++q;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PoseNoveltyBruteForce5000)->Unit(benchmark::kMillisecond)->Iterations(4);

// The pruned search on the same 5,000 poses, all 16 queries (each identical to brute force,
// checked before timing).
void BM_PoseNoveltyPruned5000(benchmark::State& state) {
  const Inputs& in = SharedInputs();
  static const bool checked = [&] {
    for (std::size_t q = 0; q < in.queries.size(); ++q) {
      const double pruned =
          PoseNoveltyPx(in.depth[q], kIntrinsics, in.queries[q], in.training).value();
      if (pruned != BruteForce5000()[q]) {
        std::fprintf(stderr, "MISMATCH query %zu: brute %.17g pruned %.17g\n", q,
                     BruteForce5000()[q], pruned);
        std::abort();
      }
    }
    return true;
  }();
  (void)checked;
  int q = 0;
  PoseNoveltyStats stats;
  std::int64_t summed = 0, coarse = 0, fine = 0, stopped = 0, bands = 0, full = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        PoseNoveltyPx(in.depth[q % 16], kIntrinsics, in.queries[q % 16], in.training, {}, &stats));
    summed += stats.summed;
    coarse += stats.pruned_by_coarse_bound;
    fine += stats.pruned_by_fine_bound;
    stopped += stats.stopped_early;
    bands += stats.bands_summed;
    full += stats.full_sums;
    ++q;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["coarse_pruned"] = double(coarse) / n;
  state.counters["fine_pruned"] = double(fine) / n;
  state.counters["summed"] = double(summed) / n;
  state.counters["stopped_early"] = double(stopped) / n;
  state.counters["bands_summed"] = double(bands) / n;  // of 120 per whole image
  state.counters["full_sums"] = double(full) / n;
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PoseNoveltyPruned5000)->Unit(benchmark::kMillisecond)->Iterations(48);

void BM_ViewContext(benchmark::State& state) {
  const Inputs& in = SharedInputs();
  const bool prefilter = state.range(0) != 0;
  int q = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ViewContext(in.depth[q % 16], kIntrinsics, {prefilter}));
    ++q;
  }
}
BENCHMARK(BM_ViewContext)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(8);

// One whole frame, single thread (renders included): frames/s of the stats pipeline per core.
void BM_FrameStats5000(benchmark::State& state) {
  const Inputs& in = SharedInputs();
  const StatsSceneInputs scene{&in.scan, &in.reference, kIntrinsics, in.training};
  int q = 0;
  for (auto _ : state) {
    const StatsFrameInputs frame{in.queries[q % 16], in.depth[q % 16], in.color[q % 16]};
    benchmark::DoNotOptimize(ComputeFrameStats(scene, frame));
    ++q;
  }
  state.SetItemsProcessed(state.iterations());
}
// The renders run on TBB workers: count the whole process's CPU time.
BENCHMARK(BM_FrameStats5000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(16)
    ->MeasureProcessCPUTime();

}  // namespace
}  // namespace rio10

BENCHMARK_MAIN();
