#include "render/render_frames.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;

// Back wall (instance 1, class 4) at z = 4 and a red quad (instance 2, class 9) at z = 2.
Mesh TwoQuads() {
  Mesh mesh;
  auto quad = [&](float x0, float x1, float y0, float y1, float z, std::uint16_t id,
                  std::uint16_t cls, Rgb8 color) {
    const int b = static_cast<int>(mesh.vertices.size());
    for (const Eigen::Vector3f& p : {Eigen::Vector3f(x0, y0, z), Eigen::Vector3f(x1, y0, z),
                                     Eigen::Vector3f(x1, y1, z), Eigen::Vector3f(x0, y1, z)}) {
      mesh.vertices.push_back(p);
      mesh.vertex_instance_ids.push_back(id);
      mesh.vertex_class_ids.push_back(cls);
      mesh.vertex_colors.push_back(color);
    }
    mesh.triangles.emplace_back(b, b + 1, b + 2);
    mesh.triangles.emplace_back(b, b + 2, b + 3);
  };
  quad(-10, 10, -10, 10, 4.0f, 1, 4, {0, 0, 200});
  quad(-0.505f, 0.495f, -0.505f, 0.495f, 2.0f, 2, 9, {200, 0, 0});
  return mesh;
}

TEST(RenderFrames, ParsesOutputLists) {
  Expected<RenderOutputs> all = ParseRenderOutputs("visibility,depth,color,instances");
  ASSERT_TRUE(all.ok());
  EXPECT_TRUE(all->depth && all->color && all->instances && all->visibility);
  Expected<RenderOutputs> color = ParseRenderOutputs("color");
  ASSERT_TRUE(color.ok());
  EXPECT_FALSE(color->depth);
  EXPECT_THAT(ParseRenderOutputs("depth,normals").message(), HasSubstr("unknown output 'normals'"));
  EXPECT_FALSE(ParseRenderOutputs("").ok());
}

TEST(RenderFrames, WritesEveryKindUnderTheFrameIdPath) {
  auto scene = RenderScene::Create(TwoQuads());
  ASSERT_TRUE(scene.ok()) << scene.message();
  testing::TempDir dir;
  const Intrinsics k{100, 100, 50, 50, 100, 100};
  Pose moved;
  moved.translation = {0.2, 0, 0};
  const std::vector<FrameToRender> frames = {{"seq01_02/frame-000007", k, Pose{}},
                                             {"seq01_02/frame-000008", k, moved}};
  RenderOutputs outputs = *ParseRenderOutputs("depth,color,instances,visibility");
  outputs.color_extension = ".png";
  int done = 0;
  Expected<RenderJobSummary> summary =
      RenderFramesToFolder(*scene, frames, outputs, {}, dir.path(), [&] { ++done; });
  ASSERT_TRUE(summary.ok()) << summary.message();
  EXPECT_EQ(summary->frames, 2u);
  EXPECT_EQ(summary->files, 10u);
  EXPECT_EQ(done, 2);
  const auto base = dir.path() / "seq01_02";
  const cv::Mat depth =
      cv::imread((base / "frame-000007.rendered.depth.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_16UC1);
  EXPECT_EQ(depth.at<std::uint16_t>(50, 50), 2000);  // (row, col)
  EXPECT_EQ(depth.at<std::uint16_t>(5, 5), 4000);
  const cv::Mat ids =
      cv::imread((base / "frame-000007.rendered.instances.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(ids.at<std::uint16_t>(50, 50), 2);
  EXPECT_EQ(ids.at<std::uint16_t>(5, 5), 1);
  const cv::Mat classes =
      cv::imread((base / "frame-000007.rendered.classes.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(classes.at<std::uint16_t>(50, 50), 9);
  const cv::Mat color = cv::imread((base / "frame-000007.rendered.color.png").string());
  EXPECT_EQ(color.at<cv::Vec3b>(50, 50), cv::Vec3b(0, 0, 200));  // BGR: red
  std::ifstream vis(base / "frame-000007.rendered.visibility.txt");
  std::string header, wall, quad;
  std::getline(vis, header);
  std::getline(vis, wall);
  std::getline(vis, quad);
  EXPECT_THAT(header, HasSubstr("# instance_id class_id visible_px"));
  // The quad covers cols/rows 25..74 (x = -0.505..0.495 at z = 2, col = 50 + 50 x).
  EXPECT_EQ(quad, "2 9 2500 25 25 74 74 2500 1.000000 2500 1.000000");
  EXPECT_THAT(wall, HasSubstr("1 4 7500 0 0 99 99 "));
  EXPECT_TRUE(std::filesystem::exists(base / "frame-000008.rendered.depth.png"));
}

TEST(RenderFrames, ReportsAnUnwritableFolder) {
  auto scene = RenderScene::Create(TwoQuads());
  ASSERT_TRUE(scene.ok());
  testing::TempDir dir;
  std::ofstream(dir / "blocker") << "a file where a folder should be";
  const Intrinsics k{100, 100, 50, 50, 100, 100};
  Expected<RenderJobSummary> summary = RenderFramesToFolder(
      *scene, {{"blocker/frame-000001", k, Pose{}}}, RenderOutputs{}, {}, dir.path());
  ASSERT_FALSE(summary.ok());
  EXPECT_THAT(summary.message(), HasSubstr("blocker"));
}

}  // namespace
}  // namespace rio10
