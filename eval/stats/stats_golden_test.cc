// stats.txt of a synthetic world, byte for byte against the file the pipeline wrote before its
// per-frame cost was cut (tests/fixtures/stats/, written by that build on the same world:
// `rio10 synth --scenes 1 --rescans 2 --frames 8`, then `rio10 stats --split seq01_01 seq01_02
// seq01_03 --ground-truth HIDDEN/test_gt.txt`). The world is generated again here; its bytes
// depend only on the options. Any change to the renders' colour, depth or ids, the measures,
// Context or pose novelty that moves a printed digit fails here.
#include <gtest/gtest.h>

#include "eval/stats/stats_pipeline.h"
#include "eval/synth/synth_dataset.h"
#include "metrics/base/file_io.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

TEST(StatsGolden, SyntheticWorldGivesTheRecordedStatsBytes) {
  const testing::TempDir dir("rio10-stats-golden");
  SynthOptions synth;
  synth.root = dir / "world";
  synth.scenes = 1;
  synth.rescans = 2;
  synth.frames = 8;
  synth.quiet = true;
  const auto world = GenerateSynthDataset(synth);
  ASSERT_TRUE(world) << world.message();

  StatsOptions options;
  options.data_root = synth.root;
  options.selection = {"seq01_01", "seq01_02", "seq01_03"};
  options.ground_truth = world->hidden_gt_dir / "test_gt.txt";
  options.out_path = dir / "stats.txt";
  options.jobs = 2;
  options.quiet = true;
  const auto summary = ComputeStatsFile(options);
  ASSERT_TRUE(summary) << summary.message();
  EXPECT_EQ(summary->computed, 24u);

  const auto written = ReadFile(options.out_path);
  ASSERT_TRUE(written) << written.message();
  const auto golden =
      ReadFile(testing::SourceDir() / "tests/fixtures/stats/synth_1x2_8frames.stats.txt");
  ASSERT_TRUE(golden) << golden.message();
  EXPECT_EQ(*written, *golden);
}

}  // namespace
}  // namespace rio10
