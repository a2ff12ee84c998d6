// End-to-end `rio10 render` on files written by our own writers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "eval/dataset.h"
#include "eval/verbs.h"
#include "render/mesh_io.h"
#include "render/render_scene.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

int RunVerb(std::vector<std::string> args) {
  args.insert(args.begin(), "render");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  return RunRender(static_cast<int>(argv.size()), argv.data());
}

// A textured back wall at y = 4 (world, +Z up) with instance 3 on its left half.
Mesh Wall() {
  Mesh mesh;
  mesh.vertices = {{-4, 4, -3}, {0, 4, -3}, {0, 4, 5}, {-4, 4, 5}, {4, 4, -3}, {4, 4, 5}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}, {1, 4, 5}, {1, 5, 2}};
  mesh.corner_uvs.assign(12, Eigen::Vector2f(0.5f, 0.5f));
  mesh.texture = ColorImage(2, 2, Rgb8{10, 200, 30});
  return mesh;
}

// Camera at (0, 0, 1) looking along world +y (camera y down = world -z).
Pose LookAlongY() {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  Pose pose;
  pose.rotation = Eigen::Quaterniond(r);
  pose.translation = {0, 0, 1};
  return pose;
}

TEST(VerbRender, PoseFileWithLabelsAndIntrinsics) {
  testing::TempDir dir;
  Mesh wall = Wall();
  ASSERT_TRUE(WriteObj(wall, dir / "model", "mesh").ok());
  Mesh labelled = wall;
  labelled.vertex_instance_ids = {3, 0, 0, 3, 0, 0};
  labelled.vertex_class_ids = {8, 0, 0, 8, 0, 0};
  ASSERT_TRUE(WritePly(labelled, dir / "model" / "labels.ply", true).ok());
  const Pose pose = LookAlongY();
  std::ofstream(dir / "poses.txt")
      << "# test\nseq01_02/frame-000007 " << pose.rotation.w() << " " << pose.rotation.x() << " "
      << pose.rotation.y() << " " << pose.rotation.z() << " 0 0 1\n";
  const std::string out = (dir / "out").string();
  ASSERT_EQ(
      RunVerb({"--mesh", (dir / "model" / "mesh.obj").string(), "--labels",
               (dir / "model" / "labels.ply").string(), "--poses", (dir / "poses.txt").string(),
               "--intrinsics", "100,100,50,60", "--width", "100", "--height", "120", "--out", out,
               "--what", "depth,color,instances,visibility", "--quiet"}),
      0);
  Expected<DepthImage> depth =
      ReadDepthPng(dir / "out" / "seq01_02" / "frame-000007.rendered.depth.png");
  ASSERT_TRUE(depth.ok()) << depth.message();
  ASSERT_EQ(depth->width, 100);
  EXPECT_EQ(depth->at(50, 60), 4000);
  Expected<ColorImage> color =
      ReadColorImage(dir / "out" / "seq01_02" / "frame-000007.rendered.color.jpg");
  ASSERT_TRUE(color.ok()) << color.message();
  EXPECT_NEAR(color->at(50, 60).g, 200, 4);
  Expected<InstanceImage> ids =
      ReadInstancePng(dir / "out" / "seq01_02" / "frame-000007.rendered.instances.png");
  ASSERT_TRUE(ids.ok()) << ids.message();
  EXPECT_EQ(ids->at(5, 110), 3);  // low left: nearest vertex is (-4, 4, -3), id 3
  EXPECT_EQ(ids->at(95, 60), 0);  // right half: no instance
  EXPECT_TRUE(
      std::filesystem::exists(dir / "out" / "seq01_02" / "frame-000007.rendered.visibility.txt"));
}

TEST(VerbRender, SequenceFolderWithOfficialIntrinsics) {
  testing::TempDir dir;
  ASSERT_TRUE(WritePly(Wall(), dir / "wall.ply", false).ok());
  const auto seq = dir / "seq01_01";
  ASSERT_TRUE(WritePoseMatrixFile(seq / "frame-000000.pose.txt", LookAlongY()).ok());
  ASSERT_TRUE(WritePoseMatrixFile(seq / "frame-000003.pose.txt", LookAlongY()).ok());
  ASSERT_EQ(RunVerb({"--mesh", (dir / "wall.ply").string(), "--sequence", seq.string(), "--width",
                     "54", "--height", "96", "--out", (dir / "out").string(), "--quiet"}),
            0);
  Expected<DepthImage> depth =
      ReadDepthPng(dir / "out" / "seq01_01" / "frame-000003.rendered.depth.png");
  ASSERT_TRUE(depth.ok()) << depth.message();
  EXPECT_EQ(depth->width, 54);
  EXPECT_EQ(depth->at(27, 48), 4000);
  EXPECT_TRUE(
      std::filesystem::exists(dir / "out" / "seq01_01" / "frame-000000.rendered.depth.png"));
}

TEST(VerbRender, BadArgumentsAndInputs) {
  testing::TempDir dir;
  ASSERT_TRUE(WritePly(Wall(), dir / "wall.ply", true).ok());
  std::ofstream(dir / "poses.txt") << "seq01_02/frame-000007 1 0 0 0 0 0 1\n";
  const std::string mesh = (dir / "wall.ply").string(), poses = (dir / "poses.txt").string();
  const std::string out = (dir / "out").string();
  EXPECT_EQ(RunVerb({"--mesh", mesh, "--out", out}), 2);  // neither --poses nor --sequence
  EXPECT_EQ(RunVerb({"--mesh", mesh, "--poses", poses, "--intrinsics", "1,2,3", "--out", out}), 2);
  EXPECT_EQ(RunVerb({"--mesh", mesh, "--poses", poses, "--what", "depth,x", "--out", out}), 2);
  EXPECT_EQ(
      RunVerb({"--mesh", (dir / "none.obj").string(), "--poses", poses, "--out", out, "--quiet"}),
      1);
  std::ofstream(dir / "bad.txt") << "seq01_02/frame-000007 1 0 0\n";
  EXPECT_EQ(
      RunVerb({"--mesh", mesh, "--poses", (dir / "bad.txt").string(), "--out", out, "--quiet"}), 1);
  EXPECT_EQ(RunVerb({"--mesh", mesh, "--poses", poses, "--out", out, "--quiet"}), 0);
  EXPECT_TRUE(
      std::filesystem::exists(dir / "out" / "seq01_02" / "frame-000007.rendered.depth.png"));
}

}  // namespace
}  // namespace rio10
