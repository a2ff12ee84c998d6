// Scoring throughput (docs/PERFORMANCE.md, "Scoring"): frames/s of `rio10 eval` (Evaluate) from
// depth PNGs and from the depth store, side by side with a straightforward single-threaded
// implementation of the official algorithm and with the time to only decode the PNGs.
// 540 x 960 depth maps of a slanted noisy surface with holes, poses a few cm / deg off. Also the
// depth-store codecs side by side (decode and encode of one frame, bytes stored) on the noisy
// frame and on the same surface without noise (closer to rendered depth).
//   build/bench/eval_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <zstd.h>
#include <Eigen/Dense>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "eval/dataset/depth_store.h"
#include "eval/scoring/evaluate.h"
#include "metrics/dcre.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 96;  // per-call costs of Evaluate (arena, store open, buffers) amortised
constexpr int kWidth = 540, kHeight = 960;
const Intrinsics kIntrinsics{756.0, 756.0, 270.0, 480.0, kWidth, kHeight};

struct World {
  testing::TempDir dir{"rio10-eval-bench"};
  fs::path root = dir / "root";
  std::vector<FrameId> frames;
  std::vector<Pose> truth;
  PoseFile predictions;
  fs::path store = dir / "val.depth";                   // LZ4HC-4, the default
  fs::path store_zstd = dir / "val.zstd.depth";         // zstd level 1
  fs::path store_lz4_fast = dir / "val.lz4fast.depth";  // lz4 fast (level 0)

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
    pack.codec = {DepthCodec::kZstd, 1};
    if (!PackDepthStore(*dataset, pack, store_zstd)) std::abort();
    pack.codec = {DepthCodec::kLz4, 0};
    if (!PackDepthStore(*dataset, pack, store_lz4_fast)) std::abort();
  }
  fs::path DepthPath(int i) const {
    return root / "seq01" / "seq01_02" / (frames[i].FileStem() + ".rendered.depth.png");
  }
};

// Store variant: 0 = the default (LZ4HC-4), 1 = zstd-1, 2 = lz4 fast.
const fs::path& StoreOf(const World& w, std::int64_t variant) {
  return variant == 0 ? w.store : variant == 1 ? w.store_zstd : w.store_lz4_fast;
}
const char* StoreLabel(std::int64_t variant) {
  return variant == 0 ? "lz4hc-4 (default)" : variant == 1 ? "zstd-1" : "lz4 fast";
}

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

// One frame out of the depth store (pread + decode + checksum), one thread; Arg: StoreOf.
void BM_DepthStoreReadOnly(benchmark::State& state) {
  World& w = TheWorld();
  const auto store = DepthStore::Open(StoreOf(w, state.range(0)));
  DepthImage depth;
  int i = 0;
  for (auto _ : state) {
    if (!store->Read(w.frames[i], &depth)) std::abort();
    benchmark::DoNotOptimize(depth.pixels.data());
    i = (i + 1) % kFrames;
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(StoreLabel(state.range(0)));
}
BENCHMARK(BM_DepthStoreReadOnly)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// Codec comparison on one 540 x 960 frame. Arg 0: 0 = the noisy bench frame, 1 = the same
// surface without noise. Arg 1: 0 = zstd-1 over raw uint16 with zstd's checksum (store format 1),
// then byte planes (format 2, plain or row delta as pack-depth chooses) with 1 = lz4,
// 2 = LZ4HC-4, 3 = LZ4HC-9, 4 = zstd-1, 5 = zstd-3; format 2 includes the XXH3 pixel checksum.
// Counter stored_pct: bytes stored, % of raw.
struct CodecCase {
  DepthImage depth;
  int variant = 0;
  std::string label;
};
CodecCase MakeCodecCase(const benchmark::State& state) {
  World& w = TheWorld();
  CodecCase c;
  c.depth = *ReadDepthPng(w.DepthPath(0));
  if (state.range(0) == 1) {
    for (int row = 0; row < kHeight; ++row) {
      for (int col = 0; col < kWidth; ++col) {
        std::uint16_t& d = c.depth.at(col, row);
        if (d != 0) d = static_cast<std::uint16_t>(1500 + 2 * row + col);
      }
    }
  }
  c.variant = static_cast<int>(state.range(1));
  static const char* const kLabels[] = {"zstd-1 raw (format 1)", "lz4 planes",    "lz4hc-4 planes",
                                        "lz4hc-9 planes",        "zstd-1 planes", "zstd-3 planes"};
  c.label = std::string(state.range(0) == 0 ? "noisy, " : "smooth, ") + kLabels[c.variant];
  return c;
}
DepthCodecOptions CodecOf(int variant) {
  switch (variant) {
    case 1:
      return {DepthCodec::kLz4, 0};
    case 2:
      return {DepthCodec::kLz4, 4};
    case 3:
      return {DepthCodec::kLz4, 9};
    case 4:
      return {DepthCodec::kZstd, 1};
    default:
      return {DepthCodec::kZstd, 3};
  }
}
std::string ZstdRaw(const DepthImage& depth) {
  const std::size_t bytes = depth.pixels.size() * 2;
  std::string out(ZSTD_compressBound(bytes), '\0');
  ZSTD_CCtx* cctx = ZSTD_createCCtx();
  ZSTD_CCtx_setParameter(cctx, ZSTD_c_compressionLevel, 1);
  ZSTD_CCtx_setParameter(cctx, ZSTD_c_checksumFlag, 1);
  out.resize(ZSTD_compress2(cctx, out.data(), out.size(), depth.pixels.data(), bytes));
  ZSTD_freeCCtx(cctx);
  return out;
}

void BM_CodecDecode(benchmark::State& state) {
  const CodecCase c = MakeCodecCase(state);
  DepthImage out(kWidth, kHeight);
  std::size_t stored = 0;
  if (c.variant == 0) {
    const std::string bytes = ZstdRaw(c.depth);
    stored = bytes.size();
    ZSTD_DCtx* dctx = ZSTD_createDCtx();
    for (auto _ : state) {
      const std::size_t n = ZSTD_decompressDCtx(dctx, out.pixels.data(), out.pixels.size() * 2,
                                                bytes.data(), bytes.size());
      if (ZSTD_isError(n)) std::abort();
      benchmark::DoNotOptimize(out.pixels.data());
    }
    ZSTD_freeDCtx(dctx);
  } else {
    const DepthCodecOptions codec = CodecOf(c.variant);
    DepthCodecScratch scratch;
    EncodedDepth encoded;
    if (!EncodeDepth(c.depth, codec, &scratch, &encoded)) std::abort();
    stored = encoded.bytes.size();
    for (auto _ : state) {
      if (!DecodeDepth(encoded.bytes, codec.codec, encoded.transform, kWidth, kHeight, &scratch,
                       &out)) {
        std::abort();
      }
      if (DepthPixelChecksum(out.pixels.data(), out.pixels.size()) != encoded.checksum) {
        std::abort();
      }
      benchmark::DoNotOptimize(out.pixels.data());
    }
  }
  if (out.pixels != c.depth.pixels) std::abort();
  state.counters["stored_pct"] = 100.0 * stored / (c.depth.pixels.size() * 2);
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(c.label);
}
void BM_CodecEncode(benchmark::State& state) {
  const CodecCase c = MakeCodecCase(state);
  DepthCodecScratch scratch;
  EncodedDepth encoded;
  for (auto _ : state) {
    if (c.variant == 0) {
      benchmark::DoNotOptimize(ZstdRaw(c.depth).size());
    } else if (!EncodeDepth(c.depth, CodecOf(c.variant), &scratch, &encoded)) {
      std::abort();
    }
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(c.label);
}
BENCHMARK(BM_CodecDecode)
    ->ArgsProduct({{0, 1}, {0, 1, 2, 3, 4, 5}})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_CodecEncode)
    ->ArgsProduct({{0, 1}, {0, 1, 2, 3, 4, 5}})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// Evaluate() end to end (ground truth, matching, depth, scores, summary) with Arg threads
// (store: second Arg, StoreOf).
void RunEvaluate(benchmark::State& state, bool from_store) {
  World& w = TheWorld();
  const auto dataset = Dataset::Open(w.root);
  EvaluateOptions options;
  options.threads = static_cast<int>(state.range(0));
  if (from_store) {
    options.depth_store = StoreOf(w, state.range(1));
    state.SetLabel(StoreLabel(state.range(1)));
  }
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
    ->ArgsProduct({{1, 2}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace
}  // namespace rio10

BENCHMARK_MAIN();
