#include "metrics/recall_summary.h"

#include <gtest/gtest.h>

#include <vector>

namespace rio10 {
namespace {

FrameScore Predicted(double dt_m, double dr_deg, double dcre) {
  FrameScore f;
  f.predicted = true;
  f.dt_m = dt_m;
  f.dr_deg = dr_deg;
  f.dcre = dcre;
  return f;
}

// Ten ground-truth frames, two not predicted; hand-computed table below.
std::vector<FrameScore> HandBuiltErrors() {
  return {
      Predicted(0.01, 1.0, 0.01),   // pose ok, dcre < 0.05
      Predicted(0.04, 4.9, 0.049),  // pose ok, dcre < 0.05
      Predicted(0.05, 1.0, 0.05),   // dt exactly 0.05: not ok; dcre exactly 0.05: not fine
      Predicted(0.02, 5.0, 0.149),  // dr exactly 5: not ok; coarse
      Predicted(0.5, 1.0, 0.15),    // dt exactly 0.5: outlier; dcre 0.15 not coarse
      Predicted(0.1, 25.0, 0.5),    // dr exactly 25: outlier; dcre exactly 0.5: outlier
      Predicted(2.0, 90.0, 1.0),    // outlier both
      Predicted(0.3, 10.0, 0.3),    // neither
      FrameScore{},                 // not predicted
      FrameScore{},                 // not predicted
  };
}

TEST(Summarize, HandBuiltErrorsList) {
  const auto frames = HandBuiltErrors();
  const SummaryMetrics m = Summarize(frames);
  EXPECT_EQ(m.frames, 10u);
  EXPECT_EQ(m.predicted, 8u);
  EXPECT_DOUBLE_EQ(m.e_a_5cm_5deg, 2.0 / 10);
  EXPECT_DOUBLE_EQ(m.e_f_005, 2.0 / 10);
  EXPECT_DOUBLE_EQ(m.e_f_015, 4.0 / 10);
  EXPECT_DOUBLE_EQ(m.not_available, 0.2);
  EXPECT_DOUBLE_EQ(m.outlier_a, 3.0 / 10);  // over N, not over predicted
  EXPECT_DOUBLE_EQ(m.outlier_f, 2.0 / 10);
  // Medians over the 8 predicted frames only (even count: mean of the middle two).
  // dt sorted: 0.01 0.02 0.04 0.05 | 0.1 0.3 0.5 2.0 -> (0.05 + 0.1) / 2
  ASSERT_TRUE(m.median_dt_m);
  EXPECT_DOUBLE_EQ(*m.median_dt_m, 0.075);
  // dr sorted: 1 1 1 4.9 | 5 10 25 90 -> 4.95
  EXPECT_DOUBLE_EQ(*m.median_dr_deg, 4.95);
}

TEST(Summarize, OddCountMedianAndNothingPredicted) {
  const std::vector<FrameScore> odd = {Predicted(3, 30, 0.1), Predicted(1, 10, 0.1),
                                       Predicted(2, 20, 0.1)};
  EXPECT_DOUBLE_EQ(*Summarize(odd).median_dt_m, 2.0);
  const std::vector<FrameScore> none(4);
  const SummaryMetrics m = Summarize(none);
  EXPECT_FALSE(m.median_dt_m);
  EXPECT_DOUBLE_EQ(m.not_available, 1.0);
  EXPECT_DOUBLE_EQ(m.e_f_015, 0.0);
  EXPECT_EQ(Summarize({}).frames, 0u);
}

TEST(CumulativeCurve, FractionOfAllFramesStrictlyBelow) {
  const auto frames = HandBuiltErrors();
  const Curve curve = CumulativeCurve(frames, CurveQuantity::kDcre, 0.25, 6);  // step 0.05
  ASSERT_EQ(curve.x.size(), 6u);
  EXPECT_DOUBLE_EQ(curve.x[1], 0.05);
  EXPECT_DOUBLE_EQ(curve.y[0], 0.0);
  EXPECT_DOUBLE_EQ(curve.y[1], 0.2);  // = e_f(0.05)
  EXPECT_DOUBLE_EQ(curve.y[5], 0.5);  // 0.01 0.049 0.05 0.149 0.15 below 0.25
  const Curve dr = CumulativeCurve(frames, CurveQuantity::kDrDeg, 20, 3);  // 0, 10, 20
  EXPECT_DOUBLE_EQ(dr.y[1], 0.5);                                          // 1 1 1 4.9 5
  EXPECT_DOUBLE_EQ(dr.y[2], 0.6);                                          // + 10
}

TEST(PrecisionRecall, TinyHandExample) {
  // Five ground-truth frames, four predicted with confidences 0.9 (correct), 0.8 (wrong),
  // 0.8 (correct), 0.1 (correct); one missing.
  std::vector<FrameScore> frames = {Predicted(0.01, 1, 0.01), Predicted(1.0, 1, 0.5),
                                    Predicted(0.01, 1, 0.01), Predicted(0.01, 1, 0.01),
                                    FrameScore{}};
  frames[0].confidence = 0.9;
  frames[1].confidence = 0.8;
  frames[2].confidence = 0.8;
  frames[3].confidence = 0.1;
  const auto pr = PrecisionRecallByConfidence(frames);
  ASSERT_TRUE(pr);
  // Thresholds 0.9 / 0.8 (ties together) / 0.1.
  const std::vector<double> recall = {0.0, 0.2, 0.6, 0.8};
  const std::vector<double> precision = {1.0, 1.0, 2.0 / 3, 3.0 / 4};
  ASSERT_EQ(pr->recall.size(), recall.size());
  for (std::size_t i = 0; i < recall.size(); ++i) {
    EXPECT_DOUBLE_EQ(pr->recall[i], recall[i]);
    EXPECT_DOUBLE_EQ(pr->precision[i], precision[i]);
  }
  EXPECT_NEAR(pr->auc, 0.2 * 1.0 + 0.4 * (2.0 / 3) + 0.2 * 0.75, 1e-15);
}

// `count` predicted frames with confidences count, count - 1, ..., 1; frame i correct when
// i % 3 != 0.
std::vector<FrameScore> RankedFrames(std::size_t count) {
  std::vector<FrameScore> frames;
  for (std::size_t i = 0; i < count; ++i) {
    frames.push_back(i % 3 != 0 ? Predicted(0.01, 1, 0.01) : Predicted(1.0, 1, 0.5));
    frames.back().confidence = static_cast<double>(count - i);
  }
  return frames;
}

TEST(PrecisionRecall, OneFramePerStepByDefault) {
  const std::vector<FrameScore> frames = RankedFrames(250);
  const auto pr = PrecisionRecallByConfidence(frames);
  ASSERT_TRUE(pr);
  ASSERT_EQ(pr->accepted.size(), 251u);
  for (std::size_t k = 0; k < pr->accepted.size(); ++k) EXPECT_EQ(pr->accepted[k], k);
  const auto same = PrecisionRecallByConfidence(frames, 1);
  EXPECT_EQ(same->precision, pr->precision);
  EXPECT_EQ(same->auc, pr->auc);
}

TEST(PrecisionRecall, BucketsSpanAtLeastTheMinimumAndTheShortLastOneJoins) {
  const std::vector<FrameScore> frames = RankedFrames(250);
  const auto pr = PrecisionRecallByConfidence(frames, 100);
  ASSERT_TRUE(pr);
  // Cuts at 100 and 200; the last 50 frames join the second bucket.
  EXPECT_EQ(pr->accepted, (std::vector<std::size_t>{0, 100, 250}));
  // Frames 0..99 hold 66 correct ones (i % 3 != 0), all 250 hold 166.
  EXPECT_DOUBLE_EQ(pr->precision[1], 66.0 / 100);
  EXPECT_DOUBLE_EQ(pr->recall[1], 0.4);
  EXPECT_DOUBLE_EQ(pr->precision[2], 166.0 / 250);
  EXPECT_DOUBLE_EQ(pr->recall[2], 1.0);
  EXPECT_NEAR(pr->auc, 0.4 * 0.66 + 0.6 * (166.0 / 250), 1e-15);
}

TEST(PrecisionRecall, BucketsNeverSplitTiedConfidences) {
  // 90 frames at confidence 3, 30 at 2 (a run that crosses 100), 150 at 1.
  std::vector<FrameScore> frames;
  for (std::size_t i = 0; i < 270; ++i) {
    frames.push_back(Predicted(0.01, 1, 0.01));
    frames.back().confidence = i < 90 ? 3.0 : i < 120 ? 2.0 : 1.0;
  }
  const auto pr = PrecisionRecallByConfidence(frames, 100);
  ASSERT_TRUE(pr);
  EXPECT_EQ(pr->accepted, (std::vector<std::size_t>{0, 120, 270}));
}

TEST(PrecisionRecall, FewerScoredFramesThanTheMinimumGiveOneStep) {
  const std::vector<FrameScore> frames = RankedFrames(40);
  const auto pr = PrecisionRecallByConfidence(frames, 100);
  ASSERT_TRUE(pr);
  EXPECT_EQ(pr->accepted, (std::vector<std::size_t>{0, 40}));
}

TEST(PrecisionRecall, NoConfidenceGivesNothing) {
  const std::vector<FrameScore> frames = {Predicted(0.01, 1, 0.01)};
  EXPECT_FALSE(PrecisionRecallByConfidence(frames));
}

}  // namespace
}  // namespace rio10
