#include "metrics/challenge_filters.h"

#include <cmath>
#include <stdexcept>

#include "metrics/recall_summary.h"

namespace rio10 {
namespace {

constexpr std::array<std::string_view, kChangeStatisticCount> kStatisticNames = {
    "NSSD", "NCCOEFF", "SemanticChange", "GeometricChange", "VoL", "Context", "PoseNovelity"};

constexpr std::array<std::string_view, kChallengeFilterCount> kFilterNames = {
    "well-textured", "texture-less",    "high context", "medium context", "low context",
    "novel poses",   "not novel poses", "easy changes", "hard changes"};

bool InRange(double value, double lo, double hi) { return value >= lo && value <= hi; }

}  // namespace

std::string_view ChangeStatisticName(ChangeStatistic statistic) {
  return kStatisticNames.at(static_cast<std::size_t>(statistic));
}

std::optional<ChangeStatistic> ParseChangeStatistic(std::string_view name) {
  for (std::size_t i = 0; i < kStatisticNames.size(); ++i) {
    if (kStatisticNames[i] == name) return static_cast<ChangeStatistic>(i);
  }
  return std::nullopt;
}

double StatisticValue(const ChangeStats& s, ChangeStatistic statistic) {
  switch (statistic) {
    case ChangeStatistic::kNssd:
      return s.nssd;
    case ChangeStatistic::kNccoeff:
      return s.nccoeff;
    case ChangeStatistic::kSemanticChange:
      return s.semantic_change;
    case ChangeStatistic::kGeometricChange:
      return s.geometric_change;
    case ChangeStatistic::kVol:
      return s.vol;
    case ChangeStatistic::kContext:
      return s.context;
    case ChangeStatistic::kPoseNovelty:
      return s.pose_novelty;
  }
  throw std::invalid_argument("StatisticValue: unknown statistic");
}

const std::array<ChallengeFilter, kChallengeFilterCount>& AllChallengeFilters() {
  static constexpr std::array<ChallengeFilter, kChallengeFilterCount> kAll = {
      ChallengeFilter::kWellTextured,  ChallengeFilter::kTextureLess,
      ChallengeFilter::kHighContext,   ChallengeFilter::kMediumContext,
      ChallengeFilter::kLowContext,    ChallengeFilter::kNovelPoses,
      ChallengeFilter::kNotNovelPoses, ChallengeFilter::kEasyChanges,
      ChallengeFilter::kHardChanges};
  return kAll;
}

std::string_view ChallengeFilterName(ChallengeFilter filter) {
  return kFilterNames.at(static_cast<std::size_t>(filter));
}

bool PassesFilter(ChallengeFilter filter, const ChangeStats& s) {
  // A statistic without a value (nothing was compared) puts the frame in no filter at all.
  for (int k = 0; k < kChangeStatisticCount; ++k) {
    if (std::isnan(StatisticValue(s, static_cast<ChangeStatistic>(k)))) return false;
  }
  const double sigma = s.vol, nu = s.context, eta = s.pose_novelty;
  const double rho = s.nccoeff, zs = s.semantic_change, zg = s.geometric_change;
  // The common "sigma > 7.2, nu in [0.2, 8], eta <= 650" of most rows.
  const bool usable = sigma > 7.2 && InRange(nu, 0.2, 8) && eta <= 650;
  switch (filter) {
    case ChallengeFilter::kWellTextured:
      return sigma > 33 && InRange(nu, 0.2, 8) && eta <= 650;
    case ChallengeFilter::kTextureLess:
      return sigma <= 33 && InRange(nu, 0.2, 8) && eta <= 650;
    case ChallengeFilter::kHighContext:
      return sigma > 7.2 && nu > 2.4 && eta <= 650;
    case ChallengeFilter::kMediumContext:
      return sigma > 7.2 && InRange(nu, 0.9, 2.4) && eta <= 650;
    case ChallengeFilter::kLowContext:
      return sigma > 7.2 && nu <= 0.9 && eta <= 650;
    case ChallengeFilter::kNovelPoses:
      return sigma > 7.2 && InRange(nu, 0.2, 8) && eta > 500;
    case ChallengeFilter::kNotNovelPoses:
      return sigma > 7.2 && InRange(nu, 0.2, 8) && eta <= 150;
    case ChallengeFilter::kEasyChanges:
      return rho > 0.8 && zs <= 0.1 && zg <= 30 && usable;
    case ChallengeFilter::kHardChanges:
      return rho <= 0.7 && zs > 0.4 && zg > 30 && usable;
  }
  throw std::invalid_argument("PassesFilter: unknown filter");
}

std::vector<FilterScore> ScoreChallengeFilters(std::span<const ChangeStats> stats,
                                               std::span<const std::optional<double>> dcre) {
  if (!dcre.empty() && dcre.size() != stats.size()) {
    throw std::invalid_argument("ScoreChallengeFilters: stats and dcre differ in length");
  }
  std::vector<FilterScore> scores;
  for (const ChallengeFilter filter : AllChallengeFilters()) {
    FilterScore score;
    score.filter = filter;
    std::size_t correct = 0;
    for (std::size_t i = 0; i < stats.size(); ++i) {
      if (!PassesFilter(filter, stats[i])) continue;
      ++score.frames;
      if (!dcre.empty() && dcre[i] && *dcre[i] < kDcreCoarse) ++correct;
    }
    if (!dcre.empty() && score.frames > 0) {
      score.e_f_015 = static_cast<double>(correct) / static_cast<double>(score.frames);
    }
    scores.push_back(score);
  }
  return scores;
}

}  // namespace rio10
