// The pose-file side of the sequence refinement: frames in frame order within each sequence
// (whatever the file order), windows that never cross into another sequence, the counts.
#include "eval/scoring/sequence_predictions.h"

#include <gtest/gtest.h>

namespace rio10 {
namespace {

PoseRecord Record(const std::string& frame, double x) {
  PoseRecord r;
  r.frame = *ParseFrameId(frame);
  r.world_from_cam.translation = {x, 0, 0};
  return r;
}

TEST(SequencePredictions, WindowsFollowFrameOrderWithinEachSequence) {
  // Identity tracking (a still camera): a refined pose is the mean of its window's cluster.
  std::vector<PoseRecord> tracking;
  for (const char* seq : {"seq01_02", "seq02_02"}) {
    for (int i = 0; i < 3; ++i) {
      tracking.push_back(Record(std::string(seq) + "/frame-00000" + std::to_string(i), 0));
    }
  }
  // Out of order, interleaved: seq02_02's frames follow seq01_02's in the benchmark order,
  // but the windows of seq02_02 must not see seq01_02's poses.
  const std::vector<PoseRecord> predictions = {
      Record("seq02_02/frame-000001", 5.02), Record("seq01_02/frame-000002", 0.04),
      Record("seq02_02/frame-000000", 5.00), Record("seq01_02/frame-000000", 0.00),
      Record("seq01_02/frame-000001", 0.02)};
  const RefinedPredictions refined = RefinePredictions(predictions, tracking, 3);
  ASSERT_EQ(refined.records.size(), 6u);
  const std::vector<std::pair<std::string, double>> expected = {
      {"seq01_02/frame-000000", 0.00}, {"seq01_02/frame-000001", 0.01},
      {"seq01_02/frame-000002", 0.02}, {"seq02_02/frame-000000", 5.00},
      {"seq02_02/frame-000001", 5.01}, {"seq02_02/frame-000002", 5.01}};
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(refined.records[k].frame.ToString(), expected[k].first);
    EXPECT_NEAR(refined.records[k].world_from_cam.translation.x(), expected[k].second, 1e-12) << k;
    EXPECT_FALSE(refined.records[k].confidence.has_value());
  }
  EXPECT_EQ(refined.blended, 6u);
  EXPECT_EQ(refined.filled, 1u);  // seq02_02/frame-000002 had no prediction
  EXPECT_EQ(refined.kept, 0u);
}

TEST(SequencePredictions, APredictionWithoutTrackingIsKept) {
  const RefinedPredictions refined =
      RefinePredictions({Record("seq01_02/frame-000000", 1), Record("seq03_02/frame-000004", 2)},
                        {Record("seq01_02/frame-000000", 0)}, 10);
  ASSERT_EQ(refined.records.size(), 2u);
  EXPECT_EQ(refined.records[1].frame.ToString(), "seq03_02/frame-000004");
  EXPECT_EQ(refined.records[1].world_from_cam.translation.x(), 2);
  EXPECT_EQ(refined.kept, 1u);
  EXPECT_EQ(refined.untracked, 1u);
}

}  // namespace
}  // namespace rio10
