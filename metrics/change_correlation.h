// Change correlation (thesis Fig. 8.5, docs/METRICS.md): frames binned by one statistic of
// stats.txt into [x, x + step); per bin the fraction with DCRE < 0.15, plus a running average.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "metrics/challenge_filters.h"

namespace rio10 {

struct CorrelationBin {
  double lo = 0;  // inclusive
  double hi = 0;  // exclusive
  std::size_t frames = 0;
  std::optional<double> e_f_015;  // nullopt for an empty bin
};

struct ChangeCorrelation {
  ChangeStatistic statistic = ChangeStatistic::kNccoeff;
  double from = 0, to = 0, step = 0;
  std::vector<CorrelationBin> bins;
  // Moving average of the per-bin fractions over `window` bins, as the official plot script
  // (numpy.convolve(values, ones(w) / w, 'same')): output i averages bins i - w/2 .. i + w/2 - 1
  // (for even w), empty bins and bins beyond the ends count as 0.
  std::vector<double> running_average;
};

// The official plot ranges (RIO10 config.json): SemanticChange [0, 1) step 0.01,
// GeometricChange [0, 1500) step 15, NSSD and NCCOEFF [0, 1.1) step 0.011.
struct CorrelationRange {
  ChangeStatistic statistic;
  double from, to, step;
};
std::vector<CorrelationRange> DefaultCorrelationRanges();

// stats[i] and dcre[i] are the same ground-truth frame; dcre nullopt = not predicted (counts
// as a failure in its bin). Bins: lo = from + k * step for k = 0 .. ceil((to - from) / step) - 1.
ChangeCorrelation CorrelateWithChange(const CorrelationRange& range,
                                      std::span<const ChangeStats> stats,
                                      std::span<const std::optional<double>> dcre, int window = 10);

// numpy.convolve(values, ones(window) / window, 'same').
std::vector<double> RunningAverage(std::span<const double> values, int window);

}  // namespace rio10
