#include "metrics/change_correlation.h"

#include <cmath>
#include <stdexcept>

#include "metrics/recall_summary.h"

namespace rio10 {

std::vector<CorrelationRange> DefaultCorrelationRanges() {
  return {{ChangeStatistic::kSemanticChange, 0.0, 1.0, 0.01},
          {ChangeStatistic::kGeometricChange, 0.0, 1500.0, 15.0},
          {ChangeStatistic::kNssd, 0.0, 1.1, 0.011},
          {ChangeStatistic::kNccoeff, 0.0, 1.1, 0.011}};
}

std::vector<double> RunningAverage(std::span<const double> values, int window) {
  if (window < 1) throw std::invalid_argument("RunningAverage: window < 1");
  const long n = static_cast<long>(values.size());
  const long shift = (window - 1) / 2;  // 'same' keeps the centre of the full convolution
  std::vector<double> out(values.size(), 0.0);
  for (long i = 0; i < n; ++i) {
    double sum = 0;
    for (long k = 0; k < window; ++k) {
      const long j = i + shift - k;
      if (j >= 0 && j < n) sum += values[j];
    }
    out[i] = sum / window;
  }
  return out;
}

ChangeCorrelation CorrelateWithChange(const CorrelationRange& range,
                                      std::span<const ChangeStats> stats,
                                      std::span<const std::optional<double>> dcre, int window) {
  if (!(range.step > 0) || !(range.to > range.from)) {
    throw std::invalid_argument("CorrelateWithChange: empty range or step <= 0");
  }
  if (dcre.size() != stats.size()) {
    throw std::invalid_argument("CorrelateWithChange: stats and dcre differ in length");
  }
  ChangeCorrelation result{range.statistic, range.from, range.to, range.step, {}, {}};
  // A small tolerance so that (1.1 - 0) / 0.011 = 100.00000000000001 gives 100 bins.
  const long count = static_cast<long>(std::ceil((range.to - range.from) / range.step - 1e-9));
  std::vector<std::size_t> correct(count, 0);
  result.bins.resize(count);
  for (long k = 0; k < count; ++k) {
    result.bins[k].lo = range.from + k * range.step;
    result.bins[k].hi = range.from + (k + 1) * range.step;
  }
  for (std::size_t i = 0; i < stats.size(); ++i) {
    const double value = StatisticValue(stats[i], range.statistic);
    if (!(value >= range.from)) continue;
    long k = static_cast<long>(std::floor((value - range.from) / range.step));
    // Floating point can put a value on the wrong side of an edge: settle it with the edges.
    if (k < count && k >= 0 && value < result.bins[k].lo) --k;
    if (k >= 0 && k < count && value >= result.bins[k].hi) ++k;
    if (k < 0 || k >= count) continue;
    ++result.bins[k].frames;
    if (dcre[i] && *dcre[i] < kDcreCoarse) ++correct[k];
  }
  std::vector<double> fractions(count, 0.0);
  for (long k = 0; k < count; ++k) {
    if (result.bins[k].frames == 0) continue;
    fractions[k] = static_cast<double>(correct[k]) / static_cast<double>(result.bins[k].frames);
    result.bins[k].e_f_015 = fractions[k];
  }
  result.running_average = RunningAverage(fractions, window);
  return result;
}

}  // namespace rio10
