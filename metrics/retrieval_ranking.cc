#include "metrics/retrieval_ranking.h"

#include <stdexcept>

namespace rio10 {

QueryRank RankQuery(std::span<const double> pool_scores, std::size_t truth_index) {
  if (truth_index >= pool_scores.size()) {
    throw std::invalid_argument("RankQuery: truth index outside the pool");
  }
  QueryRank result;
  result.rank = 1;
  result.best_index = 0;
  result.best_score = pool_scores[0];
  const double truth = pool_scores[truth_index];
  for (std::size_t i = 0; i < pool_scores.size(); ++i) {
    if (i != truth_index && pool_scores[i] >= truth) ++result.rank;
    if (pool_scores[i] > result.best_score) {
      result.best_score = pool_scores[i];
      result.best_index = i;
    }
  }
  return result;
}

double TopKAccuracy(std::span<const int> ranks, int k) {
  if (ranks.empty()) return 0.0;
  std::size_t hits = 0;
  for (const int rank : ranks) hits += rank <= k ? 1 : 0;
  return static_cast<double>(hits) / static_cast<double>(ranks.size());
}

}  // namespace rio10
