#include "eval/scoring/render_jobs.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "eval/dataset/dataset.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;

Pose Identity() {
  Pose pose;
  pose.rotation = Eigen::Quaterniond::Identity();
  pose.translation = {1, 2, 3};
  return pose;
}

TEST(RenderJobs, SequenceOfFolderReadsTheFolderOrItsParent) {
  EXPECT_EQ(SequenceOfFolder("/data/seq01/seq01_02")->ToString(), "seq01_02");
  EXPECT_EQ(SequenceOfFolder("/data/seq01_03/poses")->ToString(), "seq01_03");
  EXPECT_FALSE(SequenceOfFolder("/data/poses/all").has_value());
}

TEST(RenderJobs, SequenceFolderFramesInIndexOrderWithOfficialIntrinsics) {
  testing::TempDir dir;
  const auto seq = dir / "seq01_01";
  ASSERT_TRUE(WritePoseMatrixFile(seq / "frame-000004.pose.txt", Identity()).ok());
  ASSERT_TRUE(WritePoseMatrixFile(seq / "frame-000001.pose.txt", Identity()).ok());
  RenderJob job;
  job.sequence_dir = seq;
  job.width_px = 54;
  job.height_px = 96;
  Expected<std::vector<FrameToRender>> frames = FramesFromSequenceFolder(job);
  ASSERT_TRUE(frames.ok()) << frames.message();
  ASSERT_EQ(frames->size(), 2u);
  EXPECT_EQ((*frames)[0].name, "seq01_01/frame-000001");
  EXPECT_EQ((*frames)[1].name, "seq01_01/frame-000004");
  EXPECT_EQ((*frames)[0].intrinsics.width_px, 54);
  EXPECT_NEAR((*frames)[1].world_from_cam.translation.z(), 3.0, 1e-12);
}

TEST(RenderJobs, UnnamedFolderWithFixedIntrinsicsNamesFramesByIndex) {
  testing::TempDir dir;
  ASSERT_TRUE(WritePoseMatrixFile(dir / "poses" / "frame-000002.pose.txt", Identity()).ok());
  RenderJob job;
  job.sequence_dir = dir / "poses";
  EXPECT_THAT(FramesFromSequenceFolder(job).message(), HasSubstr("is not named seqXX_YY"));
  job.intrinsics = Intrinsics{100, 100, 50, 40, 100, 80};
  Expected<std::vector<FrameToRender>> frames = FramesFromSequenceFolder(job);
  ASSERT_TRUE(frames.ok()) << frames.message();
  EXPECT_EQ(frames->at(0).name, "frame-000002");
  EXPECT_EQ(frames->at(0).intrinsics.fx, 100);
}

TEST(RenderJobs, InputErrorsNameTheFileAndLine) {
  testing::TempDir dir;
  RenderJob job;
  job.sequence_dir = dir / "missing";
  EXPECT_THAT(FramesFromSequenceFolder(job).message(), HasSubstr("missing: not a folder"));
  std::ofstream(dir / "poses.txt") << "seq99_01/frame-000000 1 0 0 0 0 0 0\n";
  job.poses_path = dir / "poses.txt";
  const std::string message = FramesFromPoseFile(job).message();
  EXPECT_THAT(message, HasSubstr("poses.txt:1: "));
  EXPECT_THAT(message, HasSubstr("(pass --intrinsics)"));
}

TEST(RenderJobs, PoseFileFramesKeepTheirIds) {
  testing::TempDir dir;
  std::ofstream(dir / "poses.txt") << "seq01_02/frame-000007 1 0 0 0 0 0 1\n";
  RenderJob job;
  job.poses_path = dir / "poses.txt";
  Expected<std::vector<FrameToRender>> frames = FramesFromPoseFile(job);
  ASSERT_TRUE(frames.ok()) << frames.message();
  ASSERT_EQ(frames->size(), 1u);
  EXPECT_EQ(frames->at(0).name, "seq01_02/frame-000007");
  EXPECT_EQ(frames->at(0).intrinsics.width_px, kRio10ImageWidthPx);
}

}  // namespace
}  // namespace rio10
