// The camera re-localization summary of docs/METRICS.md (thesis Tbl. 8.1) over N ground-truth
// frames, its cumulative curves, and precision/recall by confidence (Map-free style).
// Missing predictions count as failures: every fraction divides by N.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

namespace rio10 {

// One ground-truth frame's outcome. Errors are meaningful only when `predicted`.
// The median (an even count: the mean of the two middle values); nullopt for no value.
std::optional<double> Median(std::vector<double> values);

struct FrameScore {
  bool predicted = false;
  double dt_m = 0;
  double dr_deg = 0;
  double dcre = 0;
  std::optional<double> confidence;  // >= 0 when the prediction file had a confidence column
};

// Thresholds of the table (strict "<" for successes, ">=" for outliers, as docs/METRICS.md).
inline constexpr double kSuccessDtM = 0.05;
inline constexpr double kSuccessDrDeg = 5.0;
inline constexpr double kOutlierDtM = 0.5;
inline constexpr double kOutlierDrDeg = 25.0;
inline constexpr double kDcreFine = 0.05;
inline constexpr double kDcreCoarse = 0.15;
inline constexpr double kDcreOutlier = 0.5;

struct SummaryMetrics {
  std::size_t frames = 0;               // N
  std::size_t predicted = 0;            // P
  double e_a_5cm_5deg = 0;              // #(dt < 0.05 and dr < 5) / N
  std::optional<double> median_dt_m;    // over predicted frames; nullopt when P = 0
  std::optional<double> median_dr_deg;  // (even P: mean of the two middle values, as numpy)
  double e_f_005 = 0;                   // #(DCRE < 0.05) / N
  double e_f_015 = 0;                   // #(DCRE < 0.15) / N
  double not_available = 0;             // 1 - P / N
  double outlier_a = 0;                 // #(predicted and (dt >= 0.5 or dr >= 25)) / N
  double outlier_f = 0;                 // #(predicted and DCRE >= 0.5) / N
};
// N = frames.size(). With N = 0 every fraction is 0 and the medians are nullopt.
SummaryMetrics Summarize(std::span<const FrameScore> frames);

// Fraction of the N frames whose value is below x (strictly, so the DCRE curve at 0.05 is
// e_f(0.05)), at `samples` evenly spaced x in [0, x_max]; missing predictions never count.
struct Curve {
  std::vector<double> x;
  std::vector<double> y;
};
enum class CurveQuantity { kDtM, kDrDeg, kDcre };
Curve CumulativeCurve(std::span<const FrameScore> frames, CurveQuantity quantity, double x_max,
                      int samples);
// docs/METRICS.md ranges: dt on [0, 0.5] m, dr on [0, 20] deg, DCRE on [0, 0.25].
inline constexpr double kCurveMaxDtM = 0.5;
inline constexpr double kCurveMaxDrDeg = 20.0;
inline constexpr double kCurveMaxDcre = 0.25;

// Precision/recall by confidence, as the Map-free benchmark computes it (Arnold et al., ECCV
// 2022, benchmark/utils precision_recall): predictions sorted by confidence descending; at
// each threshold, precision = correct / accepted and recall = accepted / N (N ground-truth
// frames, so missing predictions lower recall). A prediction is correct when dt < 0.05 m and
// dr < 5 deg (the pose criterion of Map-free, with RIO10's e_a thresholds).
// Points are in increasing recall and start at (recall 0, precision 1); auc is the step area
// sum (recall_i - recall_{i-1}) * precision_i. nullopt when no predicted frame has a confidence.
// With min_frames_per_step = 1 there is one point per distinct confidence. A larger value
// buckets the curve for publication: a point only after the last of equal confidences and
// once at least that many frames were accepted since the previous point; a last bucket
// smaller than that joins the one before. So each step between points spans >= that many
// frames whenever that many frames have a confidence (fewer: a single step over all of them).
struct PrecisionRecall {
  std::vector<double> precision;
  std::vector<double> recall;
  std::vector<std::size_t> accepted;  // frames accepted at each point (0 at the start)
  double auc = 0;
};
std::optional<PrecisionRecall> PrecisionRecallByConfidence(std::span<const FrameScore> frames,
                                                           std::size_t min_frames_per_step = 1);

}  // namespace rio10
