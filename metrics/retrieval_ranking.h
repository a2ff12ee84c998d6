// Ranking a pool of candidate scenes for one retrieval query, and top-k accuracy
// (docs/METRICS.md#scene-retrieval). Pure: std only.
#pragma once

#include <cstddef>
#include <span>

namespace rio10 {

struct QueryRank {
  int rank = 0;                // 1 = the truth is the unique best; pessimistic ties
  std::size_t best_index = 0;  // pool index of the highest score (first in pool order on ties)
  double best_score = 0;
};

// rank = 1 + number of OTHER pool entries scoring >= the truth's score (ties count against
// the query). pool_scores must not be empty and truth_index must index it.
QueryRank RankQuery(std::span<const double> pool_scores, std::size_t truth_index);

// Fraction of queries whose rank is <= k; 0 for no queries.
double TopKAccuracy(std::span<const int> ranks, int k);

}  // namespace rio10
