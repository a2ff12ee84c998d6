// `rio10 compare` against separate `rio10 eval` runs (docs/PERFORMANCE.md, "Comparing
// methods"): 10 prediction files of one split scored and written (parse, score, summary.json,
// report.html, ...) by 10 EvaluatePoseFileToFolder calls, and by one CompareMethods +
// WriteComparison, which reads each frame's depth map once for all 10. From the depth PNGs and
// from the depth store, on 1 and 2 threads. 540 x 960 depth maps of a slanted noisy surface
// with holes (as eval_bench), poses a few cm / deg off, a different offset per method.
//   build/bench/compare_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <cstdio>
#include <random>

#include "eval/dataset/depth_store.h"
#include "eval/scoring/compare_methods.h"
#include "eval/scoring/evaluate_pose_file.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 48;
constexpr int kMethods = 10;
constexpr int kWidth = 540, kHeight = 960;

struct World {
  testing::TempDir dir{"rio10-compare-bench"};
  fs::path root = dir / "root";
  fs::path store = dir / "val.depth";
  std::vector<fs::path> predictions;

  World() {
    testing::WriteTextFile(root / "metadata.json",
                           R"([{"train": "seq01_01", "val": "seq01_02", "test": ["seq01_03"]}])");
    testing::WriteTextFile(root / "intrinsics.txt",
                           "seq01_01 756 756 270 480\nseq01_02 756 756 270 480\n"
                           "seq01_03 756 756 270 480\n");
    std::mt19937 rng(5);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::vector<std::string> files(kMethods);
    for (int i = 0; i < kFrames; ++i) {
      const FrameId frame{{1, 2}, i};
      Pose pose;
      pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitY()));
      pose.translation = {0.1 * i, 0.0, 1.5};
      const fs::path dir_of = root / "seq01" / "seq01_02";
      if (!WritePoseMatrixFile(dir_of / (frame.FileStem() + ".pose.txt"), pose)) std::abort();
      DepthImage depth(kWidth, kHeight);
      for (int row = 0; row < kHeight; ++row) {
        for (int col = 0; col < kWidth; ++col) {
          const bool hole = (row / 40 + col / 30 + i) % 11 == 0;
          const double mm = 1500 + 2 * row + col + 20 * noise(rng);
          depth.at(col, row) = hole ? 0 : static_cast<std::uint16_t>(mm);
        }
      }
      testing::WriteDepthPngFixture(dir_of / (frame.FileStem() + ".rendered.depth.png"), depth);
      for (int m = 0; m < kMethods; ++m) {
        const Eigen::Quaterniond q = pose.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(
                                                         0.01 * (m + 1), Eigen::Vector3d::UnitX()));
        const Eigen::Vector3d t = pose.translation + Eigen::Vector3d(0.01 * (m + 1), -0.02, 0.05);
        char line[256];
        std::snprintf(line, sizeof line, "%s %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n",
                      frame.ToString().c_str(), q.w(), q.x(), q.y(), q.z(), t.x(), t.y(), t.z());
        files[m] += line;
      }
    }
    for (int m = 0; m < kMethods; ++m) {
      predictions.push_back(dir / "pred" / ("method" + std::to_string(m) + ".txt"));
      testing::WriteTextFile(predictions.back(), files[m]);
    }
    auto dataset = Dataset::Open(root);
    if (!dataset || !PackDepthStore(*dataset, PackDepthOptions{}, store)) std::abort();
  }
};

World& TheWorld() {
  static World world;
  return world;
}

EvaluateOptions Options(const benchmark::State& state) {
  EvaluateOptions options;
  options.threads = static_cast<int>(state.range(0));
  if (state.range(1) == 1) options.depth_store = TheWorld().store;
  return options;
}

void Report(benchmark::State& state) {
  state.counters["method_frames/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * kMethods * kFrames, benchmark::Counter::kIsRate);
}

// Ten `rio10 eval` runs, one after the other.
void BM_TenEvals(benchmark::State& state) {
  World& world = TheWorld();
  auto dataset = Dataset::Open(world.root);
  const EvaluateOptions options = Options(state);
  for (auto _ : state) {
    for (int m = 0; m < kMethods; ++m) {
      auto result = EvaluatePoseFileToFolder(*dataset, world.predictions[m], {}, options,
                                             world.dir / "eval" / std::to_string(m));
      if (!result) state.SkipWithError(result.message().c_str());
    }
  }
  Report(state);
}

// One `rio10 compare` of the ten files.
void BM_CompareTen(benchmark::State& state) {
  World& world = TheWorld();
  auto dataset = Dataset::Open(world.root);
  const EvaluateOptions options = Options(state);
  auto inputs = ResolveMethodInputs(world.predictions, {});
  if (!inputs) std::abort();
  for (auto _ : state) {
    auto compared = CompareMethods(*dataset, *inputs, {}, options, "compare_bench");
    if (!compared) state.SkipWithError(compared.message().c_str());
    if (auto s = WriteComparison(*compared, world.dir / "compare"); !s) {
      state.SkipWithError(s.message().c_str());
    }
  }
  Report(state);
}

// Args: threads, depth source (0 PNG, 1 depth store).
#define RIO10_COMPARE_ARGS            \
  ArgNames({"threads", "store"})      \
      ->Args({1, 0})                  \
      ->Args({2, 0})                  \
      ->Args({1, 1})                  \
      ->Args({2, 1})                  \
      ->Unit(benchmark::kMillisecond) \
      ->MeasureProcessCPUTime()       \
      ->UseRealTime()
BENCHMARK(BM_TenEvals)->RIO10_COMPARE_ARGS;
BENCHMARK(BM_CompareTen)->RIO10_COMPARE_ARGS;

}  // namespace
}  // namespace rio10

BENCHMARK_MAIN();
