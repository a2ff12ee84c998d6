// Shards of `rio10 stats` on a synthetic world (val + two test scans, 7 frames each): three
// shards merged in any order are the bytes of one run; merges of missing, doubled, foreign,
// other-N or edited shards are refused with the files named.
#include "eval/stats/stats_shards.h"

#include <gtest/gtest.h>

#include <set>

#include "eval/formats/stats_shard_file.h"
#include "eval/formats/stats_writer.h"
#include "eval/synth/synth_dataset.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

TEST(StatsShards, ParsesKOfNCountingFromZero) {
  const StatsShard s = ParseStatsShard("2/8").value();
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 8);
  EXPECT_EQ(ParseStatsShard("0/1").value().count, 1);
  const auto last = ParseStatsShard("8/8");
  ASSERT_FALSE(last.ok());
  EXPECT_NE(last.message().find("0 to 7"), std::string::npos) << last.message();
  for (const char* bad : {"1/0", "a/b", "-1/3", "1", "1/3/4", " 1/3", "1/", "/3", "1.5/3"}) {
    EXPECT_FALSE(ParseStatsShard(bad).ok()) << bad;
  }
}

TEST(StatsShards, SlicesAreContiguousBalancedAndCoverEveryFrame) {
  for (std::size_t total = 0; total <= 40; ++total) {
    for (int count = 1; count <= 12; ++count) {
      std::size_t next = 0, smallest = total, largest = 0;
      for (int k = 0; k < count; ++k) {
        const FrameRange range = ShardFrameRange({k, count}, total);
        EXPECT_EQ(range.begin, next) << k << "/" << count << " of " << total;
        next = range.end;
        smallest = std::min(smallest, range.size());
        largest = std::max(largest, range.size());
      }
      EXPECT_EQ(next, total);
      EXPECT_LE(largest - smallest, 1u) << count << " of " << total;
    }
  }
  // Whole-benchmark sizes do not overflow.
  EXPECT_EQ(ShardFrameRange({999, 1000}, 200159).end, 200159u);
  EXPECT_EQ(ShardFrameRange({1, 3}, 14).begin, 4u);
  EXPECT_EQ(ShardFrameRange({1, 3}, 14).end, 9u);
}

TEST(StatsShards, ShardFilesLiveBesideOut) {
  EXPECT_EQ(StatsShardPath("/o/stats.txt", {2, 8}), fs::path("/o/stats.shard-2-of-8.txt"));
  EXPECT_EQ(StatsShardPath("out/stats", {0, 1}), fs::path("out/stats.shard-0-of-1"));
}

class StatsShardsWorld : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir("rio10-stats-shards");
    for (const std::uint64_t seed : {1, 2}) {
      SynthOptions options;
      options.root = World(seed);
      options.scenes = 1;
      options.rescans = 3;
      options.frames = 7;
      options.seed = seed;
      options.width_px = 64;
      options.height_px = 114;
      options.quiet = true;
      const auto world = GenerateSynthDataset(options);
      ASSERT_TRUE(world) << world.message();
    }
    // The whole run, the reference bytes.
    const auto whole = ComputeStatsFile(Options(1, dir_->path() / "whole" / "stats.txt"));
    ASSERT_TRUE(whole) << whole.message();
    ASSERT_EQ(whole->frames, 21u);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path World(std::uint64_t seed) {
    return dir_->path() / ("world" + std::to_string(seed));
  }
  static StatsOptions Options(std::uint64_t seed, const fs::path& out) {
    StatsOptions options;
    options.data_root = World(seed);
    options.selection = {"val", "test"};
    options.ground_truth = fs::path(World(seed).string() + ".hidden") / "test_gt.txt";
    options.out_path = out;
    options.quiet = true;
    options.jobs = 2;
    options.batch_frames = 2;
    return options;
  }
  static std::string Whole() { return testing::ReadTextFile(dir_->path() / "whole" / "stats.txt"); }
  // Shards `indices` of `count` of world `seed` into DIR/stats.shard-K-of-N.txt.
  static std::vector<fs::path> Shards(std::uint64_t seed, int count,
                                      const std::vector<int>& indices, const fs::path& dir) {
    std::vector<fs::path> paths;
    for (const int k : indices) {
      StatsOptions options = Options(seed, dir / "stats.txt");
      options.jobs = 1 + k % 2;  // thread counts differ between shards
      const auto summary = ComputeStatsShard(options, {k, count});
      EXPECT_TRUE(summary) << summary.message();
      if (!summary) return paths;
      EXPECT_EQ(summary->stats.frames, ShardFrameRange({k, count}, 21).size());
      paths.push_back(summary->shard_path);
    }
    return paths;
  }
  static std::string Merge(const std::vector<fs::path>& paths, const fs::path& out,
                           bool allow_gaps = false) {
    StatsMergeOptions merge;
    merge.shard_paths = paths;
    merge.out_path = out;
    merge.allow_gaps = allow_gaps;
    const auto summary = MergeStatsShards(merge);
    return summary ? "" : summary.message();
  }
  static testing::TempDir* dir_;
};
testing::TempDir* StatsShardsWorld::dir_ = nullptr;

TEST_F(StatsShardsWorld, ThreeShardsMergedInAnyOrderAreTheBytesOfOneRun) {
  const fs::path dir = dir_->path() / "three";
  const std::vector<fs::path> shards = Shards(1, 3, {2, 0, 1}, dir);
  ASSERT_EQ(shards.size(), 3u);
  const StatsShardFile middle = ReadStatsShardFile(dir / "stats.shard-1-of-3.txt").value();
  EXPECT_EQ(middle.header.begin, 7u);
  EXPECT_EQ(middle.header.end, 14u);
  EXPECT_EQ(middle.header.first_frame, "seq01_03/frame-000000");
  EXPECT_EQ(middle.rows.size(), 7u);
  ASSERT_EQ(Merge(shards, dir / "stats.txt"), "");  // given 2, 0, 1
  EXPECT_EQ(testing::ReadTextFile(dir / "stats.txt"), Whole());
  ASSERT_EQ(Merge({shards[1], shards[2], shards[0]}, dir / "again.txt"), "");
  EXPECT_EQ(testing::ReadTextFile(dir / "again.txt"), Whole());

  // A rerun of a finished shard computes nothing and keeps its bytes.
  const std::string before = testing::ReadTextFile(shards[0]);
  const auto rerun = ComputeStatsShard(Options(1, dir / "stats.txt"), {2, 3});
  ASSERT_TRUE(rerun) << rerun.message();
  EXPECT_EQ(rerun->stats.computed, 0u);
  EXPECT_EQ(rerun->stats.skipped, 7u);
  EXPECT_EQ(testing::ReadTextFile(shards[0]), before);
}

TEST_F(StatsShardsWorld, UnevenShardsAndEmptyShardsMergeToo) {
  const fs::path dir = dir_->path() / "uneven";
  std::vector<int> all(4);
  for (int k = 0; k < 4; ++k) all[k] = k;
  ASSERT_EQ(Merge(Shards(1, 4, all, dir), dir / "stats.txt"), "");  // 5, 5, 5, 6 frames
  EXPECT_EQ(testing::ReadTextFile(dir / "stats.txt"), Whole());
  // 9 shards of the 7 validation frames: two are empty.
  const fs::path many = dir_->path() / "many";
  std::vector<fs::path> paths;
  for (int k = 0; k < 9; ++k) {
    StatsOptions options = Options(1, many / "stats.txt");
    options.selection = {"seq01_02"};
    options.ground_truth.reset();
    const auto summary = ComputeStatsShard(options, {k, 9});
    ASSERT_TRUE(summary) << summary.message();
    paths.push_back(summary->shard_path);
  }
  ASSERT_EQ(Merge(paths, many / "stats.txt"), "");
  std::string validation_rows = StatsHeaderLine();
  const std::string whole = Whole();
  for (std::size_t at = whole.find("seq01_02/"); at != std::string::npos;
       at = whole.find("seq01_02/", at + 1)) {
    validation_rows += whole.substr(at, whole.find('\n', at) + 1 - at);
  }
  EXPECT_EQ(testing::ReadTextFile(many / "stats.txt"), validation_rows);
}

TEST_F(StatsShardsWorld, AMissingShardIsRefusedUnlessGapsAreAllowed) {
  const fs::path dir = dir_->path() / "gap";
  const std::vector<fs::path> shards = Shards(1, 3, {0, 2}, dir);
  const std::string refused = Merge(shards, dir / "stats.txt");
  EXPECT_NE(refused.find("missing 1 of 3 shards: 1/3 (frames [7, 14) of 21)"), std::string::npos)
      << refused;
  EXPECT_NE(refused.find("--allow-gaps"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "stats.txt"));
  ASSERT_EQ(Merge(shards, dir / "stats.txt", true), "");
  const std::string merged = testing::ReadTextFile(dir / "stats.txt");
  EXPECT_EQ(merged.find("seq01_03/frame-000000"), std::string::npos);
  EXPECT_NE(merged.find("seq01_02/frame-000006"), std::string::npos);
  EXPECT_NE(merged.find("seq01_04/frame-000000"), std::string::npos);
}

TEST_F(StatsShardsWorld, OverlapsOtherNForeignWorldsAndEditedShardsAreRefused) {
  const fs::path dir = dir_->path() / "mixed";
  const std::vector<fs::path> shards = Shards(1, 3, {0, 1, 2}, dir);
  ASSERT_EQ(shards.size(), 3u);
  const auto refused = [&](const std::vector<fs::path>& paths) {
    const std::string message = Merge(paths, dir / "out.txt");
    EXPECT_FALSE(fs::exists(dir / "out.txt")) << message;
    return message;
  };
  // The same file twice, and a copy of a shard under another name.
  EXPECT_NE(refused({shards[0], shards[1], shards[2], shards[1]}).find("is given twice"),
            std::string::npos);
  fs::copy_file(shards[1], dir / "copy.txt");
  const std::string copy = refused({shards[0], shards[1], shards[2], dir / "copy.txt"});
  EXPECT_NE(copy.find("overlap: " + shards[1].string() + " and " + (dir / "copy.txt").string() +
                      " are both shard 1/3"),
            std::string::npos)
      << copy;
  // A shard of a run with another N.
  const std::vector<fs::path> halves = Shards(1, 2, {0}, dir);
  const std::string other_n = refused({shards[0], shards[1], shards[2], halves[0]});
  EXPECT_NE(other_n.find("is shard 0/2 but"), std::string::npos) << other_n;
  // A shard of another world (same sequence names and frame list, other files).
  const fs::path foreign_dir = dir_->path() / "foreign";
  const std::vector<fs::path> foreign = Shards(2, 3, {1}, foreign_dir);
  const std::string mixed = refused({shards[0], foreign[0], shards[2]});
  EXPECT_NE(mixed.find(shards[0].string() + " and " + foreign[0].string() +
                       " were computed from different inputs (data 'xxh3"),
            std::string::npos)
      << mixed;
  EXPECT_EQ(mixed.find("frame-list"), std::string::npos) << mixed;
  // A shard with a row removed.
  std::string text = testing::ReadTextFile(shards[1]);
  const std::size_t row = text.find("seq01_03/frame-000003");
  text.erase(row, text.find('\n', row) + 1 - row);
  testing::WriteTextFile(dir / "edited.txt", text);
  const std::string edited = refused({shards[0], dir / "edited.txt", shards[2]});
  EXPECT_NE(edited.find("edited.txt: holds 6 rows, but shard 1/3 is frames [7, 14) of 21"),
            std::string::npos)
      << edited;
  // Merging onto one of the shard files.
  EXPECT_NE(Merge(shards, shards[2]).find("is a shard file and the --out file"), std::string::npos);
  // A plain stats.txt is no shard.
  const std::string plain = refused({shards[0], dir_->path() / "whole" / "stats.txt"});
  EXPECT_NE(plain.find("not a shard file"), std::string::npos) << plain;
}

TEST_F(StatsShardsWorld, AShardFileOfOtherInputsIsNotResumed) {
  const fs::path dir = dir_->path() / "stale";
  ASSERT_EQ(Shards(2, 3, {1}, dir).size(), 1u);  // world 2's shard at the path
  const auto run = ComputeStatsShard(Options(1, dir / "stats.txt"), {1, 3});
  ASSERT_FALSE(run.ok());
  EXPECT_NE(run.message().find("stats.shard-1-of-3.txt: was computed from other inputs (data"),
            std::string::npos)
      << run.message();
  // A plain run onto a shard file is refused as well.
  const auto plain = ComputeStatsFile(Options(1, dir / "stats.shard-1-of-3.txt"));
  ASSERT_FALSE(plain.ok());
  EXPECT_NE(plain.message().find("--merge"), std::string::npos) << plain.message();
}

}  // namespace
}  // namespace rio10
