// Scoring throughput (docs/PERFORMANCE.md, "Scoring"): frames/s of `rio10 eval` (Evaluate) from
// depth PNGs and from the depth store, side by side with a straightforward single-threaded
// implementation of the official algorithm and with the time to only decode the PNGs.
// 540 x 960 depth maps of a slanted noisy surface with holes, poses a few cm / deg off.
//   build-*/bench/eval_bench --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "eval/depth_store.h"
#include "eval/evaluate.h"
#include "metrics/dcre.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 24;
constexpr int kWidth = 540, kHeight = 960;
const Intrinsics kIntrinsics{756.0, 756.0, 270.0, 480.0, kWidth, kHeight};

struct World {
  testing::TempDir dir{"rio10-eval-bench"};
  fs::path root = dir / "root";
  std::vector<FrameId> frames;
  std::vector<Pose> truth;
  PoseFile predictions;
  fs::path store = dir / "val.depth";

  World() {
    testing::WriteTextFile(root / "metadata.json",
                           R"([{"train": "seq01_01", "val": "seq01_02", "test": ["seq01_03"]}])");
    testing::WriteTextFile(root / "intrinsics.txt",
                           "seq01_01 756 756 270 480\n"
                           "seq01_02 756 756 270 480\n"
                           "seq01_03 756 756 270 480\n");
    std::mt19937 rng(5);
    std::normal_distribution<double> noise(0.0, 1.0);
    predictions.name = "bench.txt";
    for (int i = 0; i < kFrames; ++i) {
      const FrameId frame{{1, 2}, i};
      frames.push_back(frame);
      Pose pose;
      pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitY()));
      pose.translation = {0.1 * i, 0.0, 1.5};
      truth.push_back(pose);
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
      Pose estimate = pose;
      estimate.translation += Eigen::Vector3d(0.03, -0.02, 0.05);
      estimate.rotation =
          pose.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()));
      predictions.records.push_back({frame, estimate, std::nullopt, i + 1});
    }
    auto dataset = Dataset::Open(root);
    if (!dataset) std::abort();
    PackDepthOptions pack;
    if (!PackDepthStore(*dataset, pack, store)) std::abort();
  }
  fs::path DepthPath(int i) const {
    return root / "seq01" / "seq01_02" / (frames[i].FileStem() + ".rendered.depth.png");
  }
};

World& TheWorld() {
  static World world;
  return world;
}

// The floor: decode each PNG with OpenCV, nothing else.
void BM_DecodePngOnly(benchmark::State& state) {
  World& w = TheWorld();
  int i = 0;
  for (auto _ : state) {
    cv::Mat depth = cv::imread(w.DepthPath(i).string(), cv::IMREAD_UNCHANGED);
    benchmark::DoNotOptimize(depth.data);
    i = (i + 1) % kFrames;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DecodePngOnly)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// Straightforward, single thread: decode with OpenCV, then every pixel through a 4x4
// homogeneous matrix product, projection and clamp (the official algorithm, in double).
void BM_StraightforwardOfficialAlgorithm(benchmark::State& state) {
  World& w = TheWorld();
  int i = 0;
  for (auto _ : state) {
    const cv::Mat depth = cv::imread(w.DepthPath(i).string(), cv::IMREAD_UNCHANGED);
    const Eigen::Matrix4d cam_hat_from_cam =
        w.predictions.records[i].world_from_cam.Matrix().inverse() * w.truth[i].Matrix();
    const double diagonal =
        std::sqrt(double(depth.cols) * depth.cols + double(depth.rows) * depth.rows);
    double sum = 0;
    long valid = 0;
    for (int row = 0; row < depth.rows; ++row) {
      for (int col = 0; col < depth.cols; ++col) {
        const std::uint16_t d = depth.at<std::uint16_t>(row, col);
        if (d == 0) continue;
        const double z = d / 1000.0;
        const Eigen::Vector4d p(z * (col - kIntrinsics.cx) / kIntrinsics.fx,
                                z * (row - kIntrinsics.cy) / kIntrinsics.fy, z, 1.0);
        const Eigen::Vector4d q = cam_hat_from_cam * p;
        const double u = kIntrinsics.fx * q.x() / q.z() + kIntrinsics.cx;
        const double v = kIntrinsics.fy * q.y() / q.z() + kIntrinsics.cy;
        sum += std::fmin(std::hypot(u - col, v - row) / diagonal, 1.0);
        ++valid;
      }
    }
    benchmark::DoNotOptimize(sum / valid);
    i = (i + 1) % kFrames;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_StraightforwardOfficialAlgorithm)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// The DCRE kernel alone on a decoded frame, one thread (no I/O).
void BM_DcreKernelOnly(benchmark::State& state) {
  World& w = TheWorld();
  const DepthImage depth = *ReadDepthPng(w.DepthPath(0));
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        *Dcre(depth, kIntrinsics, w.truth[0], w.predictions.records[0].world_from_cam));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DcreKernelOnly)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// One frame out of the depth store (pread + zstd + checksum), one thread.
void BM_DepthStoreReadOnly(benchmark::State& state) {
  World& w = TheWorld();
  const auto store = DepthStore::Open(w.store);
  DepthImage depth;
  int i = 0;
  for (auto _ : state) {
    if (!store->Read(w.frames[i], &depth)) std::abort();
    benchmark::DoNotOptimize(depth.pixels.data());
    i = (i + 1) % kFrames;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DepthStoreReadOnly)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// Evaluate() end to end (ground truth, matching, depth, scores, summary) with Arg threads.
void RunEvaluate(benchmark::State& state, bool from_store) {
  World& w = TheWorld();
  const auto dataset = Dataset::Open(w.root);
  EvaluateOptions options;
  options.threads = static_cast<int>(state.range(0));
  if (from_store) options.depth_store = w.store;
  for (auto _ : state) {
    auto result = Evaluate(*dataset, w.predictions, options);
    if (!result) {
      state.SkipWithError(result.message().c_str());
      return;
    }
    benchmark::DoNotOptimize(result->errors.data());
  }
  state.SetItemsProcessed(state.iterations() * kFrames);
}
void BM_EvaluateFromPng(benchmark::State& state) { RunEvaluate(state, false); }
void BM_EvaluateFromDepthStore(benchmark::State& state) { RunEvaluate(state, true); }
BENCHMARK(BM_EvaluateFromPng)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_EvaluateFromDepthStore)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace
}  // namespace rio10

BENCHMARK_MAIN();
