#include "metrics/change_correlation.h"

#include <gtest/gtest.h>

#include <vector>

namespace rio10 {
namespace {

ChangeStats WithSemantic(double zs) {
  ChangeStats s;
  s.semantic_change = zs;
  return s;
}

TEST(ChangeCorrelation, HalfOpenBinsAndFractions) {
  const CorrelationRange range{ChangeStatistic::kSemanticChange, 0.0, 1.0, 0.25};
  // 0.25 exactly falls in [0.25, 0.5); 1.0 is outside [0, 1); -0.1 outside.
  const std::vector<ChangeStats> stats = {WithSemantic(0.0), WithSemantic(0.1), WithSemantic(0.25),
                                          WithSemantic(0.3), WithSemantic(0.3), WithSemantic(1.0),
                                          WithSemantic(-0.1)};
  const std::vector<std::optional<double>> dcre = {0.1, 0.2, 0.01, std::nullopt, 0.149, 0.0, 0.0};
  const ChangeCorrelation c = CorrelateWithChange(range, stats, dcre, /*window=*/2);
  ASSERT_EQ(c.bins.size(), 4u);
  EXPECT_DOUBLE_EQ(c.bins[1].lo, 0.25);
  EXPECT_DOUBLE_EQ(c.bins[1].hi, 0.5);
  EXPECT_EQ(c.bins[0].frames, 2u);
  EXPECT_DOUBLE_EQ(*c.bins[0].e_f_015, 0.5);
  EXPECT_EQ(c.bins[1].frames, 3u);
  EXPECT_DOUBLE_EQ(*c.bins[1].e_f_015, 2.0 / 3);  // the missing prediction fails
  EXPECT_EQ(c.bins[2].frames, 0u);
  EXPECT_FALSE(c.bins[2].e_f_015);
  EXPECT_EQ(c.bins[3].frames, 0u);
  // numpy.convolve([0.5, 2/3, 0, 0], [0.5, 0.5], 'same') = [0.25, 7/12, 1/3, 0].
  ASSERT_EQ(c.running_average.size(), 4u);
  EXPECT_DOUBLE_EQ(c.running_average[0], 0.25);
  EXPECT_DOUBLE_EQ(c.running_average[1], 0.5 * (0.5 + 2.0 / 3));
  EXPECT_DOUBLE_EQ(c.running_average[2], 1.0 / 3);
  EXPECT_DOUBLE_EQ(c.running_average[3], 0.0);
}

TEST(RunningAverage, MatchesNumpySameModeForWindowTen) {
  // numpy.convolve(arange(12), ones(10) / 10, 'same'): numpy's 'same' keeps n_left = 10 / 2
  // values on the left, so out[i] = sum(a[i-5 .. i+4]) / 10 with zeros outside.
  std::vector<double> values(12);
  for (int i = 0; i < 12; ++i) values[i] = i;
  const std::vector<double> expected = {1.0, 1.5, 2.1, 2.8, 3.6, 4.5, 5.5, 6.5, 6.3, 6.0, 5.6, 5.1};
  const auto average = RunningAverage(values, 10);
  ASSERT_EQ(average.size(), 12u);
  for (int i = 0; i < 12; ++i) EXPECT_NEAR(average[i], expected[i], 1e-12) << i;
}

TEST(ChangeCorrelation, DefaultRangesGiveOfficialBinCounts) {
  const auto ranges = DefaultCorrelationRanges();
  ASSERT_EQ(ranges.size(), 4u);
  const std::vector<std::size_t> counts = {100, 100, 100, 100};
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    const auto c = CorrelateWithChange(ranges[i], {}, {});
    EXPECT_EQ(c.bins.size(), counts[i]) << ChangeStatisticName(ranges[i].statistic);
  }
}

}  // namespace
}  // namespace rio10
