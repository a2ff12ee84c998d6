// Image decoding (docs/PERFORMANCE.md, "Image decoding"): one image of each kind of a
// full-size synthetic world (540 x 960 colour JPEG, 16-bit depth PNG, instance PNG, the mesh
// texture) decoded by the decoders rio10 used before (cv::imdecode, OpenImageIO) and by
// metrics/base/image_decode.h (libspng, TurboJPEG), side by side in one run.
//   build/bench/image_decode_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

#include "eval/dataset/dataset.h"
#include "eval/dataset/depth_png.h"
#include "eval/synth/synth_dataset.h"
#include "metrics/base/file_io.h"
#include "metrics/base/image_decode.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/reference_decode.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

struct World {
  testing::TempDir dir{"rio10-image-decode-bench"};
  fs::path color, depth, instances, texture;
  std::string color_bytes, depth_bytes, instances_bytes, texture_bytes;

  World() {
    SynthOptions options;
    options.root = dir / "world";
    options.scenes = 1;
    options.rescans = 2;
    options.frames = 2;
    options.quiet = true;
    if (!GenerateSynthDataset(options)) std::abort();
    const fs::path seq = options.root / "seq01" / "seq01_01";
    color = seq / "frame-000001.color.jpg";
    depth = seq / "frame-000001.rendered.depth.png";
    instances = options.root / "semantics" / "seq01_01" / "frame-000001.instances.png";
    texture = options.root / "models" / "seq01_01" / "mesh.refined_0.png";
    color_bytes = testing::ReadTextFile(color);
    depth_bytes = testing::ReadTextFile(depth);
    instances_bytes = testing::ReadTextFile(instances);
    texture_bytes = testing::ReadTextFile(texture);
    if (color_bytes.empty() || depth_bytes.empty() || instances_bytes.empty() ||
        texture_bytes.empty()) {
      std::abort();
    }
  }
};

World& TheWorld() {
  static World world;
  return world;
}

// Decoding from bytes in memory: OpenCV (the flags the dataset readers passed) against the new.
void BM_ColorJpeg_OpenCv(benchmark::State& state) {
  const std::string& bytes = TheWorld().color_bytes;
  for (auto _ : state) benchmark::DoNotOptimize(testing::OpenCvColor(bytes));
}
// cv::imdecode alone, without the BGR -> RGB copy the old ReadColorImage made after it.
void BM_ColorJpeg_OpenCvDecodeOnly(benchmark::State& state) {
  const std::string& bytes = TheWorld().color_bytes;
  for (auto _ : state) {
    benchmark::DoNotOptimize(testing::OpenCvDecode(bytes, cv::IMREAD_COLOR));
  }
}
void BM_ColorJpeg_TurboJpeg(benchmark::State& state) {
  const std::string& bytes = TheWorld().color_bytes;
  for (auto _ : state) benchmark::DoNotOptimize(DecodeColorImage(bytes, "c.jpg"));
}
void BM_DepthPng_OpenCv(benchmark::State& state) {
  const std::string& bytes = TheWorld().depth_bytes;
  for (auto _ : state) {
    benchmark::DoNotOptimize(testing::OpenCvDecode(bytes, cv::IMREAD_UNCHANGED));
  }
}
void BM_DepthPng_Spng(benchmark::State& state) {
  const std::string& bytes = TheWorld().depth_bytes;
  for (auto _ : state) benchmark::DoNotOptimize(DecodeGreyPng(bytes, "d.png"));
}
// The eval path's reader (ReadDepthPng with a thread's file buffer and the caller's pixels).
void BM_DepthPng_FastReader(benchmark::State& state) {
  const fs::path& path = TheWorld().depth;
  DepthImage depth;
  for (auto _ : state) {
    if (!ReadDepthPngFast(path, &depth)) std::abort();
    benchmark::DoNotOptimize(depth.pixels.data());
  }
}
// What `rio10 stats` calls per frame: the file read, its layout checked, then decoded.
void BM_DepthPng_ReadDepthPng(benchmark::State& state) {
  const fs::path& path = TheWorld().depth;
  for (auto _ : state) benchmark::DoNotOptimize(ReadDepthPng(path));
}
void BM_InstancePng_OpenCv(benchmark::State& state) {
  const std::string& bytes = TheWorld().instances_bytes;
  for (auto _ : state) {
    benchmark::DoNotOptimize(testing::OpenCvDecode(bytes, cv::IMREAD_UNCHANGED));
  }
}
void BM_InstancePng_Spng(benchmark::State& state) {
  const std::string& bytes = TheWorld().instances_bytes;
  for (auto _ : state) benchmark::DoNotOptimize(DecodeGreyPng(bytes, "i.png"));
}
// Textures from the file (OpenImageIO opens the file itself).
void BM_Texture_OpenImageIo(benchmark::State& state) {
  const fs::path& path = TheWorld().texture;
  for (auto _ : state) benchmark::DoNotOptimize(testing::OiioTexture(path));
}
void BM_Texture_Spng(benchmark::State& state) {
  const fs::path& path = TheWorld().texture;
  for (auto _ : state) {
    const Expected<std::string> bytes = ReadFile(path);
    benchmark::DoNotOptimize(DecodeTextureImage(*bytes, path.string()));
  }
}

BENCHMARK(BM_ColorJpeg_OpenCv)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ColorJpeg_OpenCvDecodeOnly)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ColorJpeg_TurboJpeg)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DepthPng_OpenCv)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DepthPng_Spng)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DepthPng_FastReader)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DepthPng_ReadDepthPng)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InstancePng_OpenCv)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InstancePng_Spng)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Texture_OpenImageIo)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Texture_Spng)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rio10

BENCHMARK_MAIN();
