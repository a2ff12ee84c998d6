#include "metrics/recall_summary.h"

#include <algorithm>
#include <numeric>

namespace rio10 {
namespace {

bool PoseCorrect(const FrameScore& f) { return f.dt_m < kSuccessDtM && f.dr_deg < kSuccessDrDeg; }

double Value(const FrameScore& f, CurveQuantity quantity) {
  switch (quantity) {
    case CurveQuantity::kDtM:
      return f.dt_m;
    case CurveQuantity::kDrDeg:
      return f.dr_deg;
    case CurveQuantity::kDcre:
      return f.dcre;
  }
  return f.dcre;
}

}  // namespace

std::optional<double> Median(std::vector<double> values) {
  if (values.empty()) return std::nullopt;
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  const double lower = *std::max_element(values.begin(), values.begin() + mid);
  return 0.5 * (lower + upper);
}

SummaryMetrics Summarize(std::span<const FrameScore> frames) {
  SummaryMetrics m;
  m.frames = frames.size();
  std::size_t pose_ok = 0, fine = 0, coarse = 0, out_a = 0, out_f = 0;
  std::vector<double> dt, dr;
  for (const FrameScore& f : frames) {
    if (!f.predicted) continue;
    ++m.predicted;
    dt.push_back(f.dt_m);
    dr.push_back(f.dr_deg);
    pose_ok += PoseCorrect(f);
    fine += f.dcre < kDcreFine;
    coarse += f.dcre < kDcreCoarse;
    out_a += f.dt_m >= kOutlierDtM || f.dr_deg >= kOutlierDrDeg;
    out_f += f.dcre >= kDcreOutlier;
  }
  m.median_dt_m = Median(std::move(dt));
  m.median_dr_deg = Median(std::move(dr));
  if (m.frames == 0) return m;
  const double n = static_cast<double>(m.frames);
  m.e_a_5cm_5deg = pose_ok / n;
  m.e_f_005 = fine / n;
  m.e_f_015 = coarse / n;
  m.not_available = 1.0 - static_cast<double>(m.predicted) / n;
  m.outlier_a = out_a / n;
  m.outlier_f = out_f / n;
  return m;
}

Curve CumulativeCurve(std::span<const FrameScore> frames, CurveQuantity quantity, double x_max,
                      int samples) {
  std::vector<double> values;
  for (const FrameScore& f : frames) {
    if (f.predicted) values.push_back(Value(f, quantity));
  }
  std::sort(values.begin(), values.end());
  Curve curve;
  const int count = std::max(samples, 2);
  const double n = frames.empty() ? 1.0 : static_cast<double>(frames.size());
  for (int i = 0; i < count; ++i) {
    const double x = x_max * i / (count - 1);
    const auto below = std::lower_bound(values.begin(), values.end(), x) - values.begin();
    curve.x.push_back(x);
    curve.y.push_back(static_cast<double>(below) / n);
  }
  return curve;
}

std::optional<PrecisionRecall> PrecisionRecallByConfidence(std::span<const FrameScore> frames,
                                                           std::size_t min_frames_per_step) {
  std::vector<const FrameScore*> scored;
  for (const FrameScore& f : frames) {
    if (f.predicted && f.confidence) scored.push_back(&f);
  }
  if (scored.empty()) return std::nullopt;
  std::stable_sort(scored.begin(), scored.end(), [](const FrameScore* a, const FrameScore* b) {
    return *a->confidence > *b->confidence;
  });
  // The accepted counts of the points: ties share one threshold, so a point comes only after
  // the last of equal confidences, and only once the bucket since the previous one is full.
  const std::size_t bucket = std::max<std::size_t>(min_frames_per_step, 1);
  std::vector<std::size_t> cuts;
  for (std::size_t i = 0; i < scored.size(); ++i) {
    if (i + 1 < scored.size() && *scored[i + 1]->confidence == *scored[i]->confidence) continue;
    if (i + 1 - (cuts.empty() ? 0 : cuts.back()) >= bucket) cuts.push_back(i + 1);
  }
  if (cuts.empty()) {
    cuts.push_back(scored.size());
  } else {
    cuts.back() = scored.size();  // a short last bucket joins the one before
  }
  PrecisionRecall pr;
  pr.precision.push_back(1.0);
  pr.recall.push_back(0.0);
  pr.accepted.push_back(0);
  const double n = static_cast<double>(frames.size());
  std::size_t correct = 0, counted = 0;
  for (const std::size_t cut : cuts) {
    for (; counted < cut; ++counted) correct += PoseCorrect(*scored[counted]);
    const double accepted = static_cast<double>(cut);
    const double precision = correct / accepted;
    const double recall = accepted / n;
    pr.auc += (recall - pr.recall.back()) * precision;
    pr.precision.push_back(precision);
    pr.recall.push_back(recall);
    pr.accepted.push_back(cut);
  }
  return pr;
}

}  // namespace rio10
