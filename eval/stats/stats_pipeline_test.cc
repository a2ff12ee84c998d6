#include "eval/stats/stats_pipeline.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "eval/formats/pose_file.h"
#include "eval/formats/stats_table.h"
#include "eval/formats/stats_writer.h"
#include "render/mesh_io.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

// An axis-aligned quad facing the camera (normal -z) at depth z_m.
void AddQuad(Mesh& mesh, double x0, double x1, double y0, double y1, double z_m,
             std::uint16_t instance, Rgb8 a, Rgb8 b) {
  const int base = static_cast<int>(mesh.vertices.size());
  mesh.vertices.push_back(Eigen::Vector3f(x0, y0, z_m));
  mesh.vertices.push_back(Eigen::Vector3f(x1, y0, z_m));
  mesh.vertices.push_back(Eigen::Vector3f(x1, y1, z_m));
  mesh.vertices.push_back(Eigen::Vector3f(x0, y1, z_m));
  mesh.triangles.push_back({base, base + 2, base + 1});
  mesh.triangles.push_back({base, base + 3, base + 2});
  for (int k = 0; k < 4; ++k) {
    mesh.vertex_colors.push_back(k % 2 ? a : b);
    mesh.vertex_instance_ids.push_back(instance);
    mesh.vertex_class_ids.push_back(instance);
  }
}

// A wall at 3 m (instance 1) and a box face at 2 m (instance 2) whose x extent starts at
// box_x0_m, 0.7 m wide, y in [-0.25, 0.35].
Mesh WallAndBox(double box_x0_m) {
  Mesh mesh;
  AddQuad(mesh, -10, 10, -10, 10, 3.0, 1, {200, 180, 40}, {30, 90, 160});
  AddQuad(mesh, box_x0_m, box_x0_m + 0.7, -0.25, 0.35, 2.0, 2, {250, 10, 10}, {120, 0, 60});
  return mesh;
}

// 40 x 30 depth maps; the benchmark intrinsics are for 540-wide images and scale by 40/540:
// fx = fy = 20, cx = 20, cy = 15. At 2 m, column c sees x = (c - 20) / 10: the box
// [-0.45, 0.25] covers columns 16..22, shifted by +0.3 m columns 19..25; rows 13..18.
constexpr int kW = 40, kH = 30;
const Intrinsics kFull{270, 270, 270, 202.5, 540, 960};

TEST(StatsPipeline, IdenticalMeshesShowNoChange) {
  const RenderScene scene = RenderScene::Create(WallAndBox(-0.45)).value();
  const Intrinsics k = kFull.ScaledTo(kW, kH);
  const Pose pose;
  const RenderedFrame rendered = scene.Render(k, pose, {});
  StatsSceneInputs inputs{&scene, &scene, kFull, {pose}};
  StatsFrameInputs frame{pose, rendered.depth_mm, ColorImage(kW, kH, Rgb8{9, 9, 9})};
  const ChangeStats stats = ComputeFrameStats(inputs, frame).value();
  EXPECT_EQ(stats.nssd, 0.0);
  EXPECT_NEAR(stats.nccoeff, 1.0, 1e-12);
  EXPECT_EQ(stats.semantic_change, 0.0);
  EXPECT_EQ(stats.geometric_change, 0.0);
  EXPECT_EQ(stats.vol, 0.0);  // constant real image
  EXPECT_NEAR(stats.pose_novelty, 0.0, 1e-9);
  EXPECT_GT(stats.context, 0.0);
}

TEST(StatsPipeline, AMovedBoxChangesExactlyItsRegion) {
  const RenderScene moved = RenderScene::Create(WallAndBox(-0.15)).value();
  const RenderScene reference = RenderScene::Create(WallAndBox(-0.45)).value();
  const Intrinsics k = kFull.ScaledTo(kW, kH);
  const Pose pose;
  StatsSceneInputs inputs{&moved, &reference, kFull, {pose}};
  StatsFrameInputs frame{pose, moved.Render(k, pose, {}).depth_mm, ColorImage(kW, kH)};
  const ChangeStats stats = ComputeFrameStats(inputs, frame).value();
  // Box pixels: 7 columns x 6 rows = 42 in each render, 4 x 6 = 24 in both: 36 pixels differ
  // (box id 2 against wall id 1, 2000 mm against 3000 mm) out of 1200, all labelled in both.
  EXPECT_DOUBLE_EQ(stats.semantic_change, 36.0 / 1200);
  EXPECT_DOUBLE_EQ(stats.geometric_change, 36.0 * 1000 / 1200);
  EXPECT_GT(stats.nssd, 0.0);
  EXPECT_LT(stats.nccoeff, 1.0);
}

// A dataset on disk: scene 1 with training scan seq01_01 (box at -0.45) and validation scan
// seq01_02 (box moved to -0.15); frames rendered from each scan's own mesh.
struct TinyDataset {
  testing::TempDir dir;
  fs::path root() const { return dir.path() / "data"; }

  TinyDataset() {
    const fs::path r = root();
    testing::WriteTextFile(r / "metadata.json",
                           R"([{"train": "seq01_01", "val": "seq01_02", "test": ["seq01_03"]}])");
    testing::WriteTextFile(r / "intrinsics.txt",
                           "seq01_01 270 270 270 202.5\nseq01_02 270 270 270 202.5\n"
                           "seq01_03 270 270 270 202.5\n");
    WriteScan("seq01_01", WallAndBox(-0.45), 5);
    WriteScan("seq01_02", WallAndBox(-0.15), 3);
  }
  static Pose FramePose(int index) {
    Pose pose;
    pose.translation = {0.05 * index, -0.02 * index, 0.0};
    pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.03 * index, Eigen::Vector3d::UnitY()));
    return pose;
  }
  void WriteScan(const std::string& name, const Mesh& mesh, int frames) {
    const fs::path r = root();
    EXPECT_TRUE(WriteObj(mesh, r / "models" / name, "mesh").ok());
    EXPECT_TRUE(WritePly(mesh, r / "models" / name / "labels.ply").ok());
    const RenderScene scene = RenderScene::Create(mesh).value();
    const Intrinsics k = kFull.ScaledTo(kW, kH);
    RenderOptions options;
    options.color = true;
    for (int i = 0; i < frames; ++i) {
      const std::string stem = "frame-" + std::string(5, '0') + std::to_string(i);
      const fs::path seq_dir = r / name.substr(0, 5) / name;
      const RenderedFrame f = scene.Render(k, FramePose(i), options);
      testing::WriteDepthPngFixture(seq_dir / (stem + ".rendered.depth.png"), f.depth_mm);
      testing::WriteColorFixture(seq_dir / (stem + ".color.jpg"), f.color);
      EXPECT_TRUE(WritePoseMatrixFile(seq_dir / (stem + ".pose.txt"), FramePose(i)).ok());
    }
  }
};

TEST(StatsPipeline, WritesStatsForTheValidationSplitAndResumes) {
  TinyDataset data;
  StatsOptions options;
  options.data_root = data.root();
  options.selection = {"val"};
  options.out_path = data.dir.path() / "stats.txt";
  options.quiet = true;
  options.jobs = 2;
  options.batch_frames = 2;
  const StatsSummary first = ComputeStatsFile(options).value();
  EXPECT_EQ(first.frames, 3u);
  EXPECT_EQ(first.computed, 3u);
  const std::string text = testing::ReadTextFile(options.out_path);
  const StatsTable table = ReadStatsTable(options.out_path).value();
  ASSERT_EQ(table.rows.size(), 3u);
  // Frame 0 is seen from the identity pose, which is also training frame 0.
  const ChangeStats* s0 = table.Find({{1, 2}, 0});
  ASSERT_NE(s0, nullptr);
  EXPECT_EQ(s0->semantic_change, 0.03);
  EXPECT_EQ(s0->geometric_change, 30.0);
  EXPECT_EQ(s0->pose_novelty, 0.0);
  EXPECT_NE(text.find("seq01_02/frame-000000\t"), std::string::npos);
  EXPECT_EQ(text.substr(0, StatsHeaderLine().size()), StatsHeaderLine());

  // A rerun does nothing and leaves the same bytes.
  const StatsSummary second = ComputeStatsFile(options).value();
  EXPECT_EQ(second.computed, 0u);
  EXPECT_EQ(second.skipped, 3u);
  EXPECT_EQ(testing::ReadTextFile(options.out_path), text);

  // A crash after two rows, with a torn third: the rerun completes to the same file.
  fs::remove(options.out_path);
  std::istringstream lines(text);
  std::string header, row1, row2, row3;
  std::getline(lines, header);
  std::getline(lines, row1);
  std::getline(lines, row2);
  std::getline(lines, row3);
  testing::WriteTextFile(fs::path(options.out_path.string() + ".partial"),
                         header + "\n" + row1 + "\n" + row2 + "\n" + row3.substr(0, 10));
  const StatsSummary third = ComputeStatsFile(options).value();
  EXPECT_TRUE(third.repaired_torn_line);
  EXPECT_EQ(third.computed, 1u);
  EXPECT_EQ(testing::ReadTextFile(options.out_path), text);
  EXPECT_FALSE(fs::exists(options.out_path.string() + ".partial"));
}

TEST(StatsPipeline, HiddenPosesComeFromAGroundTruthFile) {
  TinyDataset data;
  // Hide the validation poses, as for a test split.
  std::vector<PoseRecord> records;
  for (int i = 0; i < 3; ++i) {
    const FrameId frame{{1, 2}, i};
    fs::remove(data.root() / "seq01" / "seq01_02" / (frame.FileStem() + ".pose.txt"));
    records.push_back({frame, TinyDataset::FramePose(i), std::nullopt, 0});
  }
  StatsOptions options;
  options.data_root = data.root();
  options.selection = {"seq01_02"};
  options.out_path = data.dir.path() / "stats.txt";
  options.quiet = true;
  const auto without = ComputeStatsFile(options);
  ASSERT_FALSE(without.ok());
  EXPECT_NE(without.message().find("--ground-truth"), std::string::npos) << without.message();
  const fs::path gt = data.dir.path() / "gt.txt";
  ASSERT_TRUE(WritePoseFile(gt, records).ok());
  options.ground_truth = gt;
  const StatsSummary summary = ComputeStatsFile(options).value();
  EXPECT_EQ(summary.computed, 3u);
  EXPECT_EQ(ReadStatsTable(options.out_path).value().Find({{1, 2}, 0})->semantic_change, 0.03);
}

TEST(StatsPipeline, BadSelectionsAreNamed) {
  TinyDataset data;
  const Dataset dataset = Dataset::Open(data.root()).value();
  EXPECT_FALSE(ResolveStatsSelection(dataset, {"validation"}).ok());
  EXPECT_FALSE(ResolveStatsSelection(dataset, {"seq07_02"}).ok());
  const auto both = ResolveStatsSelection(dataset, {"val", "seq01_02"}).value();
  EXPECT_EQ(both.size(), 1u);
}

}  // namespace
}  // namespace rio10
