// Where one stats.txt frame's time goes (docs/PERFORMANCE.md, "Stats: per-frame cost"), on the
// synthetic world of `rio10 synth` at the official 540 x 960: each stage of ComputeFrameStats
// timed alone (decoding the frame's two images, the two renders, each measure, Context, pose
// novelty) and the whole frame; then the whole frame at the size of a 3RScan scan. The world (1
// scene, 2 scans, 16 frames each) is generated into a temporary folder, or taken from
// RIO10_BENCH_WORLD (a `rio10 synth --scenes 1 --rescans 2` root; its seq01_02 frames are the
// queries against seq01_01's training poses).
//   build/bench/stats_stages_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <vector>

#include "eval/dataset/dataset.h"
#include "eval/stats/stats_pipeline.h"
#include "eval/stats/view_context.h"
#include "eval/synth/synth_dataset.h"
#include "metrics/change_measures.h"
#include "metrics/dcre.h"
#include "metrics/pose_novelty.h"
#include "metrics/variance_of_laplacian.h"
#include "render/render_scene.h"
#include "tests/bench/scan_size_mesh.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

template <typename T>
T OrDie(Expected<T> value, const char* what) {
  if (!value) {
    std::fprintf(stderr, "%s: %s\n", what, value.message().c_str());
    std::exit(1);
  }
  return std::move(*value);
}

fs::path WorldRoot() {
  if (const char* given = std::getenv("RIO10_BENCH_WORLD")) return given;
  const fs::path root = fs::temp_directory_path() / "rio10_stats_stages_bench_world";
  SynthOptions options;
  options.root = root;
  options.scenes = 1;
  options.rescans = 2;
  options.frames = 16;
  options.overwrite = true;
  options.quiet = true;
  OrDie(GenerateSynthDataset(options), "synth");
  return root;
}

struct World {
  Dataset dataset = OrDie(Dataset::Open(WorldRoot()), "dataset");
  SequenceId query_sequence = *ParseSequenceId("seq01_02");
  SequenceId train_sequence = *ParseSequenceId("seq01_01");
  RenderScene scan =
      OrDie(RenderScene::Create(OrDie(LoadSequenceMesh(dataset, query_sequence), "mesh")), "scene");
  RenderScene reference =
      OrDie(RenderScene::Create(OrDie(LoadSequenceMesh(dataset, train_sequence), "mesh")), "scene");
  Intrinsics intrinsics = OrDie(dataset.IntrinsicsOf(query_sequence), "intrinsics");
  std::vector<FrameId> frames = OrDie(dataset.ListFrames(query_sequence), "frames");
  std::vector<Pose> training;
  std::vector<StatsFrameInputs> inputs;
  World() {
    for (const FrameId& f : OrDie(dataset.ListFrames(train_sequence), "frames")) {
      training.push_back(OrDie(ReadPoseMatrixFile(dataset.PosePath(f)), "pose"));
    }
    for (const FrameId& f : frames) {
      inputs.push_back({OrDie(ReadPoseMatrixFile(dataset.PosePath(f)), "pose"),
                        OrDie(ReadDepthPng(dataset.DepthPath(f)), "depth"),
                        OrDie(ReadColorImage(dataset.ColorPath(f)), "colour")});
    }
  }
  Intrinsics DepthK(const StatsFrameInputs& in) const {
    return IntrinsicsForDepth(intrinsics, in.depth_mm.width, in.depth_mm.height);
  }
  const StatsFrameInputs& Frame(std::size_t i) const { return inputs[i % inputs.size()]; }
};

const World& SharedWorld() {
  static const World world;
  return world;
}

// Every stage below: per query frame, cycling over the world's frames; process CPU time
// (renders run on TBB workers), so run them with one thread available or read CPU time.
#define STAGE_BENCHMARK(name) \
  BENCHMARK(name)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->Iterations(16)

void BM_DecodeDepthPng(benchmark::State& state) {
  const World& w = SharedWorld();
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(ReadDepthPng(w.dataset.DepthPath(w.frames[i++ % w.frames.size()])));
}
STAGE_BENCHMARK(BM_DecodeDepthPng);

void BM_DecodeColorJpeg(benchmark::State& state) {
  const World& w = SharedWorld();
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(ReadColorImage(w.dataset.ColorPath(w.frames[i++ % w.frames.size()])));
}
STAGE_BENCHMARK(BM_DecodeColorJpeg);

// One render of the scan's own mesh: depth only (Arg 0), depth and colour (1), depth and ids
// (2), or depth, colour and ids (3, what stats asks for).
void BM_RenderOwn(benchmark::State& state) {
  const World& w = SharedWorld();
  RenderOptions options;
  options.color = (state.range(0) & 1) != 0;
  options.instances = (state.range(0) & 2) != 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const StatsFrameInputs& in = w.Frame(i++);
    benchmark::DoNotOptimize(w.scan.Render(w.DepthK(in), in.world_from_cam, options));
  }
}
STAGE_BENCHMARK(BM_RenderOwn)->DenseRange(0, 3);

// RenderOwn/3 shaded in 8 AVX2 lanes even on an AVX-512 CPU: the cost of the path CPUs without
// AVX-512 (e.g. AMD Zen 2 and 3) take.
void BM_RenderOwnAvx2Lanes(benchmark::State& state) {
  const World& w = SharedWorld();
  RenderOptions options;
  options.color = options.instances = true;
  options.shade_mode = ShadeMode::kAvx2Lanes;
  std::size_t i = 0;
  for (auto _ : state) {
    const StatsFrameInputs& in = w.Frame(i++);
    benchmark::DoNotOptimize(w.scan.Render(w.DepthK(in), in.world_from_cam, options));
  }
}
STAGE_BENCHMARK(BM_RenderOwnAvx2Lanes);

struct RenderPair {
  RenderedFrame own, ref;
};
const std::vector<RenderPair>& SharedRenders() {
  static const std::vector<RenderPair> renders = [] {
    const World& w = SharedWorld();
    RenderOptions options;
    options.color = options.instances = true;
    std::vector<RenderPair> out;
    for (const StatsFrameInputs& in : w.inputs) {
      out.push_back({w.scan.Render(w.DepthK(in), in.world_from_cam, options),
                     w.reference.Render(w.DepthK(in), in.world_from_cam, options)});
    }
    return out;
  }();
  return renders;
}

void BM_Nssd(benchmark::State& state) {
  const auto& r = SharedRenders();
  std::size_t i = 0;
  for (auto _ : state) {
    const RenderPair& p = r[i++ % r.size()];
    benchmark::DoNotOptimize(Nssd(p.own.color, p.ref.color));
  }
}
STAGE_BENCHMARK(BM_Nssd);

void BM_Nccoeff(benchmark::State& state) {
  const auto& r = SharedRenders();
  std::size_t i = 0;
  for (auto _ : state) {
    const RenderPair& p = r[i++ % r.size()];
    benchmark::DoNotOptimize(Nccoeff(p.own.color, p.ref.color));
  }
}
STAGE_BENCHMARK(BM_Nccoeff);

// Both from one pass (what ComputeFrameStats calls).
void BM_NssdAndNccoeff(benchmark::State& state) {
  const auto& r = SharedRenders();
  std::size_t i = 0;
  for (auto _ : state) {
    const RenderPair& p = r[i++ % r.size()];
    benchmark::DoNotOptimize(NssdAndNccoeff(p.own.color, p.ref.color));
  }
}
STAGE_BENCHMARK(BM_NssdAndNccoeff);

void BM_SemanticAndGeometricChange(benchmark::State& state) {
  const auto& r = SharedRenders();
  std::size_t i = 0;
  for (auto _ : state) {
    const RenderPair& p = r[i++ % r.size()];
    benchmark::DoNotOptimize(SemanticChange(p.own.instance_ids, p.ref.instance_ids));
    benchmark::DoNotOptimize(GeometricChangeMm(p.own.depth_mm, p.ref.depth_mm));
  }
}
STAGE_BENCHMARK(BM_SemanticAndGeometricChange);

void BM_VarianceOfLaplacian(benchmark::State& state) {
  const World& w = SharedWorld();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(VarianceOfLaplacianOfColor(w.Frame(i++).color));
}
STAGE_BENCHMARK(BM_VarianceOfLaplacian);

void BM_Context(benchmark::State& state) {
  const World& w = SharedWorld();
  std::size_t i = 0, hull_input = 0;
  for (auto _ : state) {
    const auto result = ViewContext(w.Frame(i++).depth_mm, w.intrinsics);
    hull_input += result->hull_input;
  }
  state.counters["qhull_points"] = double(hull_input) / double(state.iterations());
}
STAGE_BENCHMARK(BM_Context);

void BM_PoseNovelty(benchmark::State& state) {
  const World& w = SharedWorld();
  std::size_t i = 0;
  for (auto _ : state) {
    const StatsFrameInputs& in = w.Frame(i++);
    benchmark::DoNotOptimize(
        PoseNoveltyPx(in.depth_mm, w.intrinsics, in.world_from_cam, w.training));
  }
}
STAGE_BENCHMARK(BM_PoseNovelty);

// The whole ComputeFrameStats (decoding excluded: add the two decode stages).
void BM_FrameStats(benchmark::State& state) {
  const World& w = SharedWorld();
  const StatsSceneInputs scene{&w.scan, &w.reference, w.intrinsics, w.training};
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(ComputeFrameStats(scene, w.Frame(i++)));
}
STAGE_BENCHMARK(BM_FrameStats);

// The whole frame at the size of a 3RScan scan: both meshes subdivided to ~301k triangles
// (4,712 x 4^3), their texture resampled to 4096 x 4096, and the training sequence made 5,000
// poses long (the path through seq01_01's poses). Reports the process's peak resident memory
// (ru_maxrss, whole process: run this benchmark alone for a meaningful figure).
struct ScanSizeWorld {
  RenderScene scan, reference;
  std::vector<Pose> training;
  std::size_t triangles = 0;
};
RenderScene ScanSizeScene(const Mesh& mesh) {
  Mesh big = bench::SubdividedMesh(mesh, 3);
  big.texture = bench::ResampledTexture(big.texture, 4096, 4096);
  return OrDie(RenderScene::Create(std::move(big)), "scene");
}
const ScanSizeWorld& SharedScanSizeWorld() {
  static const ScanSizeWorld world = [] {
    const World& w = SharedWorld();
    ScanSizeWorld out{ScanSizeScene(OrDie(LoadSequenceMesh(w.dataset, w.query_sequence), "mesh")),
                      ScanSizeScene(OrDie(LoadSequenceMesh(w.dataset, w.train_sequence), "mesh")),
                      bench::DensePath(w.training, 5000), 0};
    out.triangles = out.scan.mesh().triangles.size();
    return out;
  }();
  return world;
}

void BM_FrameStatsScanSize(benchmark::State& state) {
  const World& w = SharedWorld();
  const ScanSizeWorld& big = SharedScanSizeWorld();
  const StatsSceneInputs scene{&big.scan, &big.reference, w.intrinsics, big.training};
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(ComputeFrameStats(scene, w.Frame(i++)));
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["peak_rss_MB"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
  state.counters["triangles"] = static_cast<double>(big.triangles);
  state.counters["training_poses"] = static_cast<double>(big.training.size());
}
STAGE_BENCHMARK(BM_FrameStatsScanSize);

// The renders alone at that size (depth, colour and ids, as stats asks).
void BM_RenderScanSize(benchmark::State& state) {
  const World& w = SharedWorld();
  const ScanSizeWorld& big = SharedScanSizeWorld();
  RenderOptions options;
  options.color = options.instances = true;
  std::size_t i = 0;
  for (auto _ : state) {
    const StatsFrameInputs& in = w.Frame(i++);
    benchmark::DoNotOptimize(big.scan.Render(w.DepthK(in), in.world_from_cam, options));
  }
}
STAGE_BENCHMARK(BM_RenderScanSize);

// Pose novelty against the 5,000 training poses (the pruning counters of the search).
void BM_PoseNovelty5000(benchmark::State& state) {
  const World& w = SharedWorld();
  const ScanSizeWorld& big = SharedScanSizeWorld();
  std::size_t i = 0;
  PoseNoveltyStats stats;
  double coarse = 0, fine = 0, summed = 0, bands = 0;
  for (auto _ : state) {
    const StatsFrameInputs& in = w.Frame(i++);
    benchmark::DoNotOptimize(
        PoseNoveltyPx(in.depth_mm, w.intrinsics, in.world_from_cam, big.training, {}, &stats));
    coarse += stats.pruned_by_coarse_bound;
    fine += stats.pruned_by_fine_bound;
    summed += stats.summed;
    bands += stats.bands_summed;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["coarse_pruned"] = coarse / n;
  state.counters["fine_pruned"] = fine / n;
  state.counters["summed"] = summed / n;
  state.counters["bands_summed"] = bands / n;
}
STAGE_BENCHMARK(BM_PoseNovelty5000);

}  // namespace
}  // namespace rio10

BENCHMARK_MAIN();
