// What the dataset fingerprint costs a start of `rio10 serve` / `rio10 worker` (docs/DEPLOYMENT.md,
// "Dataset fingerprint"), side by side on one synthetic world (540 x 960 depth maps): the first
// start (every depth PNG decoded, an empty checksum cache), a later start (checksums from the
// cache: one stat per frame) and the depth store of each split (checksums from its index).
// The world: RIO10_BENCH_DATA=ROOT (with ROOT.hidden beside it), else one generated with
// eval/synth (1 scene, 3 scans of 100 frames; about a minute). The files are in the page
// cache after the first pass: the first-start figure is the decoding cost, not the disk's.
//   build/bench/fingerprint_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <cstdlib>

#include "eval/dataset/depth_store.h"
#include "eval/synth/synth_dataset.h"
#include "server/dataset_fingerprint.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

struct World {
  testing::TempDir dir{"rio10-fingerprint-bench"};
  fs::path data, hidden;
  std::optional<Dataset> dataset;
  std::size_t frames = 0;
  FingerprintOptions stores;
  World() {
    if (const char* given = std::getenv("RIO10_BENCH_DATA"); given != nullptr) {
      data = given;
      hidden = data.string() + ".hidden";
    } else {
      SynthOptions synth;
      synth.root = dir / "data";
      synth.scenes = 1;
      synth.rescans = 3;
      synth.frames = 100;
      synth.quiet = true;
      if (!GenerateSynthDataset(synth).ok()) std::abort();
      data = synth.root;
      hidden = SynthHiddenGtDir(synth);
    }
    Expected<Dataset> opened = Dataset::Open(data);
    if (!opened.ok()) std::abort();
    dataset.emplace(std::move(*opened));
    stores.val_depth_store = dir / "val.depth";
    stores.test_depth_store = dir / "test.depth";
    for (const Split split : {Split::kVal, Split::kTest}) {
      frames += dataset->ListFrames(split)->size();
      PackDepthOptions pack;
      pack.split = split;
      if (!PackDepthStore(*dataset, pack,
                          split == Split::kVal ? *stores.val_depth_store : *stores.test_depth_store)
               .ok()) {
        std::abort();
      }
    }
  }
};

World& TheWorld() {
  static World world;
  return world;
}

void Report(benchmark::State& state, const World& w) {
  state.counters["frames"] = static_cast<double>(w.frames);
  state.counters["frames/s"] = benchmark::Counter(
      static_cast<double>(w.frames * state.iterations()), benchmark::Counter::kIsRate);
}

void BM_FingerprintFirstStart(benchmark::State& state) {
  World& w = TheWorld();
  FingerprintOptions options;
  options.threads = static_cast<int>(state.range(0));
  int run = 0;
  for (auto _ : state) {
    options.cache_dir = w.dir / ("cold" + std::to_string(run++));  // an empty cache each time
    benchmark::DoNotOptimize(DatasetFingerprint(*w.dataset, w.hidden, options));
  }
  Report(state, w);
}
BENCHMARK(BM_FingerprintFirstStart)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FingerprintCached(benchmark::State& state) {
  World& w = TheWorld();
  FingerprintOptions options;
  options.cache_dir = w.dir / "warm";
  (void)DatasetFingerprint(*w.dataset, w.hidden, options);
  for (auto _ : state) {
    benchmark::DoNotOptimize(DatasetFingerprint(*w.dataset, w.hidden, options));
  }
  Report(state, w);
}
BENCHMARK(BM_FingerprintCached)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FingerprintFromDepthStores(benchmark::State& state) {
  World& w = TheWorld();
  for (auto _ : state) {
    benchmark::DoNotOptimize(DatasetFingerprint(*w.dataset, w.hidden, w.stores));
  }
  Report(state, w);
}
BENCHMARK(BM_FingerprintFromDepthStores)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace rio10

BENCHMARK_MAIN();
