#include "metrics/challenge_filters.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

namespace rio10 {
namespace {

// A frame inside every "usable" condition (sigma > 33, nu in [0.2, 8], eta <= 150) with easy
// changes; each test moves one statistic to an edge.
ChangeStats Base() {
  ChangeStats s;
  s.nssd = 0.1;
  s.nccoeff = 0.9;
  s.semantic_change = 0.05;
  s.geometric_change = 10;
  s.vol = 100;
  s.context = 3;
  s.pose_novelty = 100;
  return s;
}

bool Passes(ChallengeFilter f, ChangeStats s) { return PassesFilter(f, s); }

TEST(ChallengeFilters, NamesAsInSpec) {
  std::vector<std::string> names;
  for (const auto f : AllChallengeFilters()) names.emplace_back(ChallengeFilterName(f));
  EXPECT_EQ(names, (std::vector<std::string>{"well-textured", "texture-less", "high context",
                                             "medium context", "low context", "novel poses",
                                             "not novel poses", "easy changes", "hard changes"}));
  EXPECT_EQ(ChangeStatisticName(ChangeStatistic::kPoseNovelty), "PoseNovelity");
  EXPECT_EQ(ParseChangeStatistic("GeometricChange"), ChangeStatistic::kGeometricChange);
  EXPECT_FALSE(ParseChangeStatistic("PoseNovelty"));
}

TEST(ChallengeFilters, ContextRangeEdgesAreInclusive) {
  ChangeStats s = Base();
  for (const double nu : {0.2, 8.0}) {
    s.context = nu;
    EXPECT_TRUE(Passes(ChallengeFilter::kWellTextured, s)) << nu;
    EXPECT_TRUE(Passes(ChallengeFilter::kNotNovelPoses, s)) << nu;
  }
  s.context = 0.19999;
  EXPECT_FALSE(Passes(ChallengeFilter::kWellTextured, s));
  s.context = 8.00001;
  EXPECT_FALSE(Passes(ChallengeFilter::kWellTextured, s));
  // medium [0.9, 2.4] inclusive; high is nu > 2.4; low is nu <= 0.9.
  s.context = 2.4;
  EXPECT_TRUE(Passes(ChallengeFilter::kMediumContext, s));
  EXPECT_FALSE(Passes(ChallengeFilter::kHighContext, s));
  s.context = 0.9;
  EXPECT_TRUE(Passes(ChallengeFilter::kMediumContext, s));
  EXPECT_TRUE(Passes(ChallengeFilter::kLowContext, s));
  s.context = 0.0;  // low context has no lower bound
  EXPECT_TRUE(Passes(ChallengeFilter::kLowContext, s));
  s.context = 100;  // high context no upper bound
  EXPECT_TRUE(Passes(ChallengeFilter::kHighContext, s));
}

TEST(ChallengeFilters, TextureEdges) {
  ChangeStats s = Base();
  s.vol = 33;  // sigma exactly 33 is texture-less
  EXPECT_TRUE(Passes(ChallengeFilter::kTextureLess, s));
  EXPECT_FALSE(Passes(ChallengeFilter::kWellTextured, s));
  s.vol = 33.001;
  EXPECT_TRUE(Passes(ChallengeFilter::kWellTextured, s));
  EXPECT_FALSE(Passes(ChallengeFilter::kTextureLess, s));
  s.vol = 7.2;  // sigma > 7.2 is required by the other rows
  EXPECT_FALSE(Passes(ChallengeFilter::kHighContext, s));
  EXPECT_FALSE(Passes(ChallengeFilter::kNotNovelPoses, s));
  EXPECT_FALSE(Passes(ChallengeFilter::kEasyChanges, s));
  EXPECT_TRUE(Passes(ChallengeFilter::kTextureLess, s));
  s.vol = 7.2001;
  EXPECT_TRUE(Passes(ChallengeFilter::kHighContext, s));
}

TEST(ChallengeFilters, PoseNoveltyEdges) {
  ChangeStats s = Base();
  s.pose_novelty = 650;  // eta exactly 650 included
  EXPECT_TRUE(Passes(ChallengeFilter::kWellTextured, s));
  EXPECT_TRUE(Passes(ChallengeFilter::kHighContext, s));
  EXPECT_TRUE(Passes(ChallengeFilter::kNovelPoses, s));
  s.pose_novelty = 650.001;
  EXPECT_FALSE(Passes(ChallengeFilter::kWellTextured, s));
  EXPECT_TRUE(Passes(ChallengeFilter::kNovelPoses, s));  // novel has no upper bound
  s.pose_novelty = 500;                                  // eta exactly 500 is not novel
  EXPECT_FALSE(Passes(ChallengeFilter::kNovelPoses, s));
  s.pose_novelty = 500.001;
  EXPECT_TRUE(Passes(ChallengeFilter::kNovelPoses, s));
  s.pose_novelty = 150;  // exactly 150 is "not novel"
  EXPECT_TRUE(Passes(ChallengeFilter::kNotNovelPoses, s));
  s.pose_novelty = 150.001;
  EXPECT_FALSE(Passes(ChallengeFilter::kNotNovelPoses, s));
}

TEST(ChallengeFilters, ChangeEdges) {
  ChangeStats easy = Base();
  easy.nccoeff = 0.8;  // rho > 0.8 required
  EXPECT_FALSE(Passes(ChallengeFilter::kEasyChanges, easy));
  easy.nccoeff = 0.8001;
  easy.semantic_change = 0.1;  // zs <= 0.1 included
  easy.geometric_change = 30;  // zg <= 30 included
  EXPECT_TRUE(Passes(ChallengeFilter::kEasyChanges, easy));
  easy.geometric_change = 30.001;
  EXPECT_FALSE(Passes(ChallengeFilter::kEasyChanges, easy));

  ChangeStats hard = Base();
  hard.nccoeff = 0.7;          // rho <= 0.7 included
  hard.semantic_change = 0.4;  // zs > 0.4 required
  hard.geometric_change = 31;
  EXPECT_FALSE(Passes(ChallengeFilter::kHardChanges, hard));
  hard.semantic_change = 0.41;
  EXPECT_TRUE(Passes(ChallengeFilter::kHardChanges, hard));
  hard.geometric_change = 30;  // zg > 30 required
  EXPECT_FALSE(Passes(ChallengeFilter::kHardChanges, hard));
  hard.geometric_change = 31;
  hard.pose_novelty = 651;  // the common eta <= 650 applies to change rows too
  EXPECT_FALSE(Passes(ChallengeFilter::kHardChanges, hard));
}

TEST(ChallengeFilters, RemainingEdgesOfEveryRow) {
  // texture-less: nu in [0.2, 8] inclusive, eta <= 650 inclusive.
  ChangeStats s = Base();
  s.vol = 20;
  for (const double nu : {0.2, 8.0}) {
    s.context = nu;
    EXPECT_TRUE(Passes(ChallengeFilter::kTextureLess, s)) << nu;
  }
  s.context = 8.001;
  EXPECT_FALSE(Passes(ChallengeFilter::kTextureLess, s));
  s.context = 3;
  s.pose_novelty = 650;
  EXPECT_TRUE(Passes(ChallengeFilter::kTextureLess, s));
  s.pose_novelty = 650.001;
  EXPECT_FALSE(Passes(ChallengeFilter::kTextureLess, s));
  // texture-less has no lower bound on sigma (sigma <= 7.2 still counts).
  s = Base();
  s.vol = 0;
  EXPECT_TRUE(Passes(ChallengeFilter::kTextureLess, s));

  // medium context just outside its closed range.
  s = Base();
  s.context = 0.899;
  EXPECT_FALSE(Passes(ChallengeFilter::kMediumContext, s));
  s.context = 2.401;
  EXPECT_FALSE(Passes(ChallengeFilter::kMediumContext, s));
  EXPECT_TRUE(Passes(ChallengeFilter::kHighContext, s));
  s.context = 0.901;
  EXPECT_FALSE(Passes(ChallengeFilter::kLowContext, s));
  // high and low context ignore the [0.2, 8] range; novel/not-novel keep it.
  s.context = 0.1;
  EXPECT_TRUE(Passes(ChallengeFilter::kLowContext, s));
  EXPECT_FALSE(Passes(ChallengeFilter::kNotNovelPoses, s));
  s.context = 8.001;
  s.pose_novelty = 600;
  EXPECT_FALSE(Passes(ChallengeFilter::kNovelPoses, s));

  // easy changes: zs <= 0.1 (0.1 in, above out), rho > 0.8; the common conditions apply.
  ChangeStats easy = Base();
  easy.semantic_change = 0.101;
  EXPECT_FALSE(Passes(ChallengeFilter::kEasyChanges, easy));
  easy = Base();
  easy.context = 8.001;
  EXPECT_FALSE(Passes(ChallengeFilter::kEasyChanges, easy));
  easy = Base();
  easy.vol = 7.2;
  EXPECT_FALSE(Passes(ChallengeFilter::kEasyChanges, easy));
  // hard changes: rho <= 0.7 (just above fails).
  ChangeStats hard = Base();
  hard.nccoeff = 0.701;
  hard.semantic_change = 0.5;
  hard.geometric_change = 31;
  EXPECT_FALSE(Passes(ChallengeFilter::kHardChanges, hard));
  hard.nccoeff = 0.7;
  EXPECT_TRUE(Passes(ChallengeFilter::kHardChanges, hard));
  hard.context = 0.2;  // [0.2, 8] inclusive here too
  EXPECT_TRUE(Passes(ChallengeFilter::kHardChanges, hard));

  // A NaN statistic (stats.txt may print nan) fails every row.
  ChangeStats nan = Base();
  nan.context = std::numeric_limits<double>::quiet_NaN();
  for (const auto f : AllChallengeFilters()) EXPECT_FALSE(Passes(f, nan)) << static_cast<int>(f);
  // Also a statistic that only the change rows use: nothing compared, no filter.
  ChangeStats not_compared = Base();
  not_compared.semantic_change = std::numeric_limits<double>::quiet_NaN();
  for (const auto f : AllChallengeFilters()) {
    EXPECT_FALSE(Passes(f, not_compared)) << static_cast<int>(f);
  }
}

TEST(ScoreChallengeFilters, CountsAndScoresWithMissingAsFailure) {
  ChangeStats textured = Base();
  ChangeStats textureless = Base();
  textureless.vol = 20;
  const std::vector<ChangeStats> stats = {textured, textured, textured, textureless};
  const std::vector<std::optional<double>> dcre = {0.1, 0.2, std::nullopt, 0.01};
  const auto scores = ScoreChallengeFilters(stats, dcre);
  ASSERT_EQ(scores.size(), 9u);
  EXPECT_EQ(scores[0].filter, ChallengeFilter::kWellTextured);
  EXPECT_EQ(scores[0].frames, 3u);
  EXPECT_DOUBLE_EQ(*scores[0].e_f_015, 1.0 / 3);
  EXPECT_EQ(scores[1].frames, 1u);
  EXPECT_DOUBLE_EQ(*scores[1].e_f_015, 1.0);
  EXPECT_EQ(scores[5].frames, 0u);  // novel poses: none
  EXPECT_FALSE(scores[5].e_f_015);
  // Counts only.
  const auto counts = ScoreChallengeFilters(stats, {});
  EXPECT_EQ(counts[0].frames, 3u);
  EXPECT_FALSE(counts[0].e_f_015);
}

}  // namespace
}  // namespace rio10
