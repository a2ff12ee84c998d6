#include "metrics/retrieval_ranking.h"

#include <gtest/gtest.h>

#include <vector>

namespace rio10 {
namespace {

TEST(RankQuery, UniqueBestIsRankOne) {
  const std::vector<double> scores = {0.2, 0.9, 0.5};
  const QueryRank rank = RankQuery(scores, 1);
  EXPECT_EQ(rank.rank, 1);
  EXPECT_EQ(rank.best_index, 1u);
  EXPECT_DOUBLE_EQ(rank.best_score, 0.9);
}

TEST(RankQuery, TiesCountPessimistically) {
  // Truth 0.5 ties with two others and one scores higher: rank 1 + 3 = 4.
  const std::vector<double> scores = {0.5, 0.7, 0.5, 0.1, 0.5};
  EXPECT_EQ(RankQuery(scores, 2).rank, 4);
  // All equal: the truth is last.
  const std::vector<double> flat = {0.0, 0.0, 0.0};
  EXPECT_EQ(RankQuery(flat, 0).rank, 3);
  EXPECT_EQ(RankQuery(flat, 0).best_index, 0u);  // first in pool order
}

TEST(RankQuery, SingletonPool) {
  const std::vector<double> scores = {0.0};
  EXPECT_EQ(RankQuery(scores, 0).rank, 1);
}

TEST(TopKAccuracy, FractionWithinK) {
  const std::vector<int> ranks = {1, 2, 4, 1, 6};
  EXPECT_DOUBLE_EQ(TopKAccuracy(ranks, 1), 0.4);
  EXPECT_DOUBLE_EQ(TopKAccuracy(ranks, 3), 0.6);
  EXPECT_DOUBLE_EQ(TopKAccuracy(ranks, 5), 0.8);
  EXPECT_EQ(TopKAccuracy(std::vector<int>{}, 1), 0.0);
}

}  // namespace
}  // namespace rio10
