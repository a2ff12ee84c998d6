// Per-frame scene-change statistics (the 7 columns of stats.txt, docs/METRICS.md), the nine
// challenge filters of thesis Tbl. 8.3 and their per-filter score e_f(0.15) (Tbl. 8.4).
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace rio10 {

// Column order of stats.txt.
struct ChangeStats {
  double nssd = 0;              // NSSD, [0, 1]
  double nccoeff = 0;           // NCCOEFF (rho), high = similar
  double semantic_change = 0;   // SemanticChange (zs), fraction
  double geometric_change = 0;  // GeometricChange (zg), mm
  double vol = 0;               // VoL (sigma), variance of the Laplacian
  double context = 0;           // Context (nu), m^3
  double pose_novelty = 0;      // PoseNovelity (eta), pixels
};

enum class ChangeStatistic {
  kNssd,
  kNccoeff,
  kSemanticChange,
  kGeometricChange,
  kVol,
  kContext,
  kPoseNovelty
};
inline constexpr int kChangeStatisticCount = 7;
// The stats.txt header names, spelling kept: "NSSD", ..., "PoseNovelity".
std::string_view ChangeStatisticName(ChangeStatistic statistic);
std::optional<ChangeStatistic> ParseChangeStatistic(std::string_view name);
double StatisticValue(const ChangeStats& stats, ChangeStatistic statistic);

enum class ChallengeFilter {
  kWellTextured,
  kTextureLess,
  kHighContext,
  kMediumContext,
  kLowContext,
  kNovelPoses,
  kNotNovelPoses,
  kEasyChanges,
  kHardChanges
};
inline constexpr int kChallengeFilterCount = 9;
// All nine in the order of docs/METRICS.md.
const std::array<ChallengeFilter, kChallengeFilterCount>& AllChallengeFilters();
// Names exactly as docs/METRICS.md writes them: "well-textured", "texture-less", "high context",
// "medium context", "low context", "novel poses", "not novel poses", "easy changes",
// "hard changes".
std::string_view ChallengeFilterName(ChallengeFilter filter);
// The conditions of docs/METRICS.md#challenge-filters (all must hold; ranges [a, b]
// inclusive, > and <= as written); a NaN in any of the seven statistics fails every filter.
bool PassesFilter(ChallengeFilter filter, const ChangeStats& stats);

struct FilterScore {
  ChallengeFilter filter = ChallengeFilter::kWellTextured;
  std::size_t frames = 0;         // ground-truth frames in the subset
  std::optional<double> e_f_015;  // fraction with DCRE < 0.15; nullopt for an empty subset
};
// stats[i] and dcre[i] describe the same ground-truth frame; dcre nullopt = not predicted
// (a failure). Frame counts only when `dcre` is empty.
std::vector<FilterScore> ScoreChallengeFilters(std::span<const ChangeStats> stats,
                                               std::span<const std::optional<double>> dcre);

}  // namespace rio10
