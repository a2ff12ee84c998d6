#include "eval/dataset/benchmark.h"

#include <gtest/gtest.h>

#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

TEST(Benchmark, OfficialSplitHasTheRio10Sequences) {
  const Benchmark& official = Benchmark::Official();
  EXPECT_EQ(official.scenes().size(), 10u);
  EXPECT_EQ(official.Sequences(Split::kTrain).size(), 10u);
  EXPECT_EQ(official.Sequences(Split::kVal).size(), 10u);
  EXPECT_EQ(official.Sequences(Split::kTest).size(), 54u);  // docs/FORMATS.md#dataset-layout
  EXPECT_EQ(official.SplitOf(SequenceId{6, 12}), Split::kTest);
  EXPECT_EQ(official.SplitOf(SequenceId{6, 2}), Split::kVal);
  EXPECT_FALSE(official.SplitOf(SequenceId{6, 13}));
  EXPECT_EQ(official.TrainOf(SequenceId{4, 9}), (SequenceId{4, 1}));
}

TEST(Benchmark, OfficialIntrinsicsCoverEverySequence) {
  const Benchmark& official = Benchmark::Official();
  for (const Split split : {Split::kTrain, Split::kVal, Split::kTest}) {
    for (const SequenceId sequence : official.Sequences(split)) {
      EXPECT_TRUE(official.IntrinsicsOf(sequence).ok()) << sequence.ToString();
    }
  }
  const Intrinsics k = *official.IntrinsicsOf(SequenceId{1, 4});
  EXPECT_DOUBLE_EQ(k.fx, 758.792);
  EXPECT_DOUBLE_EQ(k.cy, 485.694);
  EXPECT_EQ(k.width_px, 540);
  EXPECT_EQ(k.height_px, 960);
}

TEST(Benchmark, IntrinsicsScaleWithTheDepthWidth) {
  const Intrinsics k{756.0, 757.0, 270.0, 492.0, 540, 960};
  const Intrinsics half = k.ScaledTo(270, 480);
  EXPECT_DOUBLE_EQ(half.fx, 378.0);
  EXPECT_DOUBLE_EQ(half.fy, 378.5);
  EXPECT_DOUBLE_EQ(half.cx, 135.0);
  EXPECT_DOUBLE_EQ(half.cy, 246.0);
  EXPECT_EQ(half.width_px, 270);
  EXPECT_EQ(half.height_px, 480);
  // A factor that is not a power of two: every parameter by depth_width / 540.
  const Intrinsics odd = k.ScaledTo(180, 320);
  EXPECT_NEAR(odd.fx, 252.0, 1e-12);
  EXPECT_NEAR(odd.cy, 164.0, 1e-12);
}

TEST(Benchmark, LoadReportsTheBadLine) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "metadata.json",
                         R"([{"train":"seq01_01","val":"seq01_02","test":["seq01_03"]}])");
  testing::WriteTextFile(dir / "intrinsics.txt", "seq01_01 1 1 1 1\nseq01_02 1 1 x 1\n");
  const auto loaded = Benchmark::Load(dir / "metadata.json", dir / "intrinsics.txt");
  ASSERT_FALSE(loaded);
  EXPECT_NE(loaded.message().find("intrinsics.txt:2"), std::string::npos) << loaded.message();
}

TEST(Benchmark, LoadRejectsBadSequenceIds) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "metadata.json",
                         R"([{"train":"seq01_1","val":"seq01_02","test":[]}])");
  testing::WriteTextFile(dir / "intrinsics.txt", "seq01_01 1 1 1 1\n");
  const auto loaded = Benchmark::Load(dir / "metadata.json", dir / "intrinsics.txt");
  ASSERT_FALSE(loaded);
  EXPECT_NE(loaded.message().find("seq01_1"), std::string::npos) << loaded.message();
}

TEST(Benchmark, DatasetWithOnlyItsIntrinsicsKeepsTheOfficialSplit) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "intrinsics.txt", "seq01_02 700 710 260 480\n");
  const auto benchmark = Benchmark::ForDataset(dir.path());
  ASSERT_TRUE(benchmark) << benchmark.message();
  EXPECT_EQ(benchmark->Sequences(Split::kTest).size(), 54u);  // official split
  const auto k = benchmark->IntrinsicsOf(SequenceId{1, 2});
  ASSERT_TRUE(k);
  EXPECT_EQ(k->fx, 700);  // the dataset's own intrinsics
  EXPECT_EQ(k->cy, 480);
  EXPECT_FALSE(benchmark->IntrinsicsOf(SequenceId{1, 3}));  // not in its file

  testing::WriteTextFile(dir / "intrinsics.txt", "seq01_02 700 710 260\n");
  const auto broken = Benchmark::ForDataset(dir.path());
  ASSERT_FALSE(broken);
  EXPECT_NE(broken.message().find((dir / "intrinsics.txt").string() + ":1:"), std::string::npos)
      << broken.message();
}

TEST(Benchmark, DatasetWithOnlyItsSplitKeepsTheOfficialIntrinsics) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "metadata.json",
                         R"([{"train":"seq01_01","val":"seq01_02","test":["seq01_03"]}])");
  const auto benchmark = Benchmark::ForDataset(dir.path());
  ASSERT_TRUE(benchmark) << benchmark.message();
  EXPECT_EQ(benchmark->Sequences(Split::kTest).size(), 1u);
  EXPECT_EQ(benchmark->IntrinsicsOf(SequenceId{1, 3})->fx,
            Benchmark::Official().IntrinsicsOf(SequenceId{1, 3})->fx);
}

TEST(Benchmark, DatasetWithoutDefinitionUsesTheOfficialOne) {
  testing::TempDir dir;
  const auto benchmark = Benchmark::ForDataset(dir.path());
  ASSERT_TRUE(benchmark);
  EXPECT_EQ(benchmark->Sequences(Split::kTest).size(), 54u);
}

}  // namespace
}  // namespace rio10
