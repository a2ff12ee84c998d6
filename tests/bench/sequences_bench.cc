// The cost of `rio10 eval --sequence-lengths 10,30,100` (docs/PERFORMANCE.md, "Sequences"): on a
// synthetic world (2 scenes, 100 validation frames each, 270 x 480 depth), Evaluate without and
// with the three lengths side by side, from the depth PNGs and from the depth store, and the
// refinement alone (windows, clusters, blends; no scoring). Predictions: the ground truth 2 cm
// off, every fourth frame 1 m off (an outlier the windows repair).
//   build/bench/sequences_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <cstdlib>

#include "eval/dataset/depth_store.h"
#include "eval/dataset/ground_truth.h"
#include "eval/scoring/evaluate.h"
#include "eval/scoring/sequence_predictions.h"
#include "eval/scoring/sequence_scores.h"
#include "eval/synth/synth_dataset.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

struct World {
  testing::TempDir dir{"rio10-sequences-bench"};
  std::filesystem::path store = dir / "val.depth";
  std::vector<PoseRecord> truth;
  PoseFile predictions;

  World() {
    SynthOptions synth;
    synth.root = dir / "world";
    synth.scenes = 2;
    synth.rescans = 2;
    synth.frames = 100;
    synth.width_px = 270;
    synth.height_px = 480;
    synth.quiet = true;
    if (!GenerateSynthDataset(synth)) std::abort();
    auto dataset = Dataset::Open(synth.root);
    if (!dataset) std::abort();
    auto gt = LoadGroundTruth(*dataset, Split::kVal, std::nullopt);
    if (!gt) std::abort();
    truth = *gt;
    predictions.name = "bench.txt";
    for (PoseRecord r : truth) {
      r.world_from_cam.translation.x() += r.frame.index % 4 == 0 ? 1.0 : 0.02;
      predictions.records.push_back(r);
    }
    PackDepthOptions pack;
    if (!PackDepthStore(*dataset, pack, store)) std::abort();
  }
  Dataset Open() const { return *Dataset::Open(dir / "world"); }
};

World& TheWorld() {
  static World world;
  return world;
}

// range(0): 0 = PNGs, 1 = depth store; range(1): 0 = plain eval, 1 = + lengths 10, 30, 100.
void BM_Evaluate(benchmark::State& state) {
  World& w = TheWorld();
  const Dataset dataset = w.Open();
  EvaluateOptions options;
  options.threads = 1;
  if (state.range(0) == 1) options.depth_store = w.store;
  if (state.range(1) == 1) options.sequence_lengths = DefaultSequenceLengths();
  for (auto _ : state) {
    auto result = Evaluate(dataset, w.predictions, options);
    if (!result) state.SkipWithError(result.message().c_str());
    benchmark::DoNotOptimize(result);
  }
  state.SetItemsProcessed(state.iterations() * w.truth.size());
  state.SetLabel(std::string(state.range(0) ? "store" : "png") +
                 (state.range(1) ? " +sequences 10,30,100" : " plain"));
}
BENCHMARK(BM_Evaluate)
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_RefineOnly(benchmark::State& state) {
  World& w = TheWorld();
  for (auto _ : state) {
    for (const int length : DefaultSequenceLengths()) {
      auto refined = RefinePredictions(w.predictions.records, w.truth, length);
      benchmark::DoNotOptimize(refined);
    }
  }
  state.SetItemsProcessed(state.iterations() * w.truth.size());
  state.SetLabel("lengths 10, 30, 100");
}
BENCHMARK(BM_RefineOnly)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace
}  // namespace rio10

BENCHMARK_MAIN();
