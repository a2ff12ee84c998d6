// The synthetic world is difficult the way RIO10 is (docs/SYNTHETIC.md, "Camera paths"): the
// validation frames of a small world, at full image size (VoL depends on it), cover every
// challenge filter of docs/METRICS.md with a few frames at least, and most frames have the
// hand-held Context of real RIO10 (in [0.2, 8] m^3).
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>

#include "eval/formats/stats_table.h"
#include "eval/stats/stats_pipeline.h"
#include "eval/synth/synth_dataset.h"
#include "metrics/challenge_filters.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

constexpr int kFrames = 60;

TEST(SynthCoverage, ValidationFramesCoverEveryChallengeFilter) {
  testing::TempDir dir("rio10-synth-coverage");
  SynthOptions options;
  options.root = dir.path() / "world";
  options.scenes = 1;
  options.rescans = 2;
  options.frames = kFrames;
  options.seed = 1;
  options.quiet = true;
  const auto world = GenerateSynthDataset(options);
  ASSERT_TRUE(world) << world.message();

  StatsOptions stats;
  stats.data_root = options.root;
  stats.selection = {"val"};
  stats.out_path = dir.path() / "stats_val.txt";
  stats.quiet = true;
  const auto run = ComputeStatsFile(stats);
  ASSERT_TRUE(run) << run.message();
  const auto table = ReadStatsTable(stats.out_path);
  ASSERT_TRUE(table) << table.message();
  ASSERT_EQ(table->rows.size(), static_cast<std::size_t>(kFrames));

  std::map<ChallengeFilter, int> count;
  int hand_held = 0;
  for (const StatsRow& row : table->rows) {
    for (const ChallengeFilter f : AllChallengeFilters()) count[f] += PassesFilter(f, row.stats);
    hand_held += row.stats.context >= 0.2 && row.stats.context <= 8.0;
  }
  std::string summary;
  for (const ChallengeFilter f : AllChallengeFilters()) {
    summary += std::string(ChallengeFilterName(f)) + " " + std::to_string(count[f]) + "; ";
  }
  std::printf("%s Context in [0.2, 8]: %d of %d\n", summary.c_str(), hand_held, kFrames);
  for (const ChallengeFilter f : AllChallengeFilters()) {
    EXPECT_GE(count[f], 2) << ChallengeFilterName(f) << " (" << summary << ")";
  }
  EXPECT_GE(count[ChallengeFilter::kNotNovelPoses], kFrames / 4) << summary;
  EXPECT_GE(hand_held, kFrames * 6 / 10) << summary;
}

}  // namespace
}  // namespace rio10
