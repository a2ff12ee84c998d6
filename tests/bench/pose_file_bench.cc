// Pose file parsing at the size of the full RIO10 test split (165,744 lines,
// docs/FORMATS.md#dataset-layout): ParsePoseFile from memory, ReadPoseFile from disk (plain and
// gzip), and, side by side, a straightforward std::istringstream parser as the baseline. Figures in
// docs/PERFORMANCE.md.
#include <benchmark/benchmark.h>
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>

#include "eval/dataset/benchmark.h"
#include "eval/formats/pose_file.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

constexpr int kTestFrames = 165744;

// Test-split-like file: the 54 official test sequences, frames spread evenly, unit
// quaternions with 9 decimals and centimetre-range translations with 6, plus a confidence.
const std::string& TestSplitFile() {
  static const std::string text = [] {
    const std::vector<SequenceId> sequences = Benchmark::Official().Sequences(Split::kTest);
    std::mt19937 random(7);
    std::normal_distribution<double> gauss(0, 1);
    std::string out = "# frame_id qw qx qy qz tx ty tz confidence\n";
    out.reserve(kTestFrames * 110);
    for (int i = 0; i < kTestFrames; ++i) {
      const SequenceId sequence = sequences[i % sequences.size()];
      const int index = static_cast<int>(i / sequences.size());
      double q[4], norm = 0;
      for (double& v : q) {
        v = gauss(random);
        norm += v * v;
      }
      norm = std::sqrt(norm);
      char line[200];
      std::snprintf(line, sizeof line, "%s %.9f %.9f %.9f %.9f %.6f %.6f %.6f %.4f\n",
                    FrameId{sequence, index}.ToString().c_str(), q[0] / norm, q[1] / norm,
                    q[2] / norm, q[3] / norm, gauss(random), gauss(random), gauss(random),
                    std::abs(gauss(random)));
      out += line;
    }
    return out;
  }();
  return text;
}

// Baseline: what a first implementation usually looks like (getline, istringstream, strings).
std::size_t ParseWithIstream(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  std::size_t records = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string frame;
    double v[8];
    fields >> frame;
    int n = 0;
    while (n < 8 && fields >> v[n]) ++n;
    if (n >= 7 && ParseFrameId(frame)) ++records;
  }
  return records;
}

void BM_ParsePoseFile(benchmark::State& state) {
  const std::string& text = TestSplitFile();
  for (auto _ : state) {
    const PoseFile file = ParsePoseFile(text, "bench.txt");
    if (file.records.size() != kTestFrames) state.SkipWithError("wrong record count");
    benchmark::DoNotOptimize(file.records.data());
  }
  state.SetItemsProcessed(state.iterations() * kTestFrames);
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(text.size()));
}
BENCHMARK(BM_ParsePoseFile)->Unit(benchmark::kMillisecond);

void BM_IstreamBaseline(benchmark::State& state) {
  const std::string& text = TestSplitFile();
  for (auto _ : state) {
    if (ParseWithIstream(text) != kTestFrames) state.SkipWithError("wrong record count");
  }
  state.SetItemsProcessed(state.iterations() * kTestFrames);
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(text.size()));
}
BENCHMARK(BM_IstreamBaseline)->Unit(benchmark::kMillisecond);

void BM_ReadPoseFile(benchmark::State& state) {
  const bool gzip = state.range(0) != 0;
  testing::TempDir dir("rio10-bench");
  const auto path = dir / (gzip ? "bench.txt.gz" : "bench.txt");
  const std::string& text = TestSplitFile();
  if (gzip) {
    gzFile out = gzopen(path.c_str(), "wb6");
    gzwrite(out, text.data(), static_cast<unsigned>(text.size()));
    gzclose(out);
  } else {
    testing::WriteTextFile(path, text);
  }
  for (auto _ : state) {
    const auto file = ReadPoseFile(path);
    if (!file || file->records.size() != kTestFrames) state.SkipWithError("read failed");
  }
  state.SetItemsProcessed(state.iterations() * kTestFrames);
  state.SetLabel(gzip ? "gzip" : "plain");
}
BENCHMARK(BM_ReadPoseFile)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_FormatPoseFile(benchmark::State& state) {
  const PoseFile file = ParsePoseFile(TestSplitFile(), "bench.txt");
  for (auto _ : state) {
    const std::string text = FormatPoseFile(file.records);
    benchmark::DoNotOptimize(text.data());
  }
  state.SetItemsProcessed(state.iterations() * kTestFrames);
}
BENCHMARK(BM_FormatPoseFile)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rio10

BENCHMARK_MAIN();
