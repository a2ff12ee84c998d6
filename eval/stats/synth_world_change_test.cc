// SemanticChange of the stats pipeline on a synthetic world, against the world itself: the
// meshes the generator built in memory (ids on their own triangles, no file in between) give
// the same value on every validation frame, and a re-scan in which nothing changed (the
// reference scan written again with its vertices in another order) gives 0 on every frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "eval/dataset/dataset.h"
#include "eval/formats/pose_file.h"
#include "eval/stats/stats_pipeline.h"
#include "eval/synth/synth_dataset.h"
#include "eval/synth/synth_rescan.h"
#include "eval/synth/synth_room.h"
#include "metrics/change_measures.h"
#include "metrics/dcre.h"
#include "render/mesh_io.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 40;
constexpr std::uint64_t kSeed = 1;
const SequenceId kReference{1, 1}, kValidation{1, 2};

class SynthWorldChange : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir("rio10-synth-change");
    SynthOptions options;
    options.root = root();
    options.scenes = 1;
    options.rescans = 2;
    options.frames = kFrames;
    options.seed = kSeed;
    options.width_px = 270;
    options.height_px = 480;
    options.quiet = true;
    const auto world = GenerateSynthDataset(options);
    ASSERT_TRUE(world) << world.message();
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path root() { return dir_->path() / "world"; }
  static testing::TempDir* dir_;
};
testing::TempDir* SynthWorldChange::dir_ = nullptr;

RenderScene LoadedScene(const Dataset& dataset, SequenceId sequence) {
  auto mesh = LoadSequenceMesh(dataset, sequence);
  EXPECT_TRUE(mesh) << mesh.message();
  return RenderScene::Create(std::move(*mesh)).value();
}

// The statistics of one validation frame with the given scan and reference scenes.
ChangeStats FrameStats(const Dataset& dataset, const RenderScene& scan,
                       const RenderScene& reference, int index) {
  const FrameId frame{kValidation, index};
  StatsFrameInputs in;
  in.world_from_cam = ReadPoseMatrixFile(dataset.PosePath(frame)).value();
  in.depth_mm = ReadDepthPng(dataset.DepthPath(frame)).value();
  in.color = ReadColorImage(dataset.ColorPath(frame)).value();
  const StatsSceneInputs scene{&scan, &reference, SynthIntrinsics(), {in.world_from_cam}};
  return ComputeFrameStats(scene, in).value();
}

TEST_F(SynthWorldChange, StatsEqualTheGeneratorsOwnMeshesOnEveryFrame) {
  const Dataset dataset = Dataset::Open(root()).value();
  const RenderScene scan = LoadedScene(dataset, kValidation);
  const RenderScene reference = LoadedScene(dataset, kReference);
  // Independent of the files: the generator's meshes, rendered as they are.
  const SynthRoom room = MakeSynthRoom(1, kSeed);
  const RenderScene own_scan =
      RenderScene::Create(BuildScanMesh(room, MakeSynthScan(room, 2, kSeed))).value();
  const RenderScene own_reference =
      RenderScene::Create(BuildScanMesh(room, MakeSynthScan(room, 1, kSeed))).value();
  RenderOptions ids;
  ids.depth = false;
  ids.instances = true;
  int differ = 0, changed = 0;
  for (int index = 0; index < kFrames; ++index) {
    const ChangeStats stats = FrameStats(dataset, scan, reference, index);
    const FrameId frame{kValidation, index};
    const Pose pose = ReadPoseMatrixFile(dataset.PosePath(frame)).value();
    const DepthImage depth = ReadDepthPng(dataset.DepthPath(frame)).value();
    const Intrinsics k = IntrinsicsForDepth(SynthIntrinsics(), depth.width, depth.height);
    const double expected = SemanticChange(own_scan.Render(k, pose, ids).instance_ids,
                                           own_reference.Render(k, pose, ids).instance_ids);
    EXPECT_EQ(stats.semantic_change, expected) << frame.ToString();
    differ += stats.semantic_change != expected;
    changed += expected > 0;
  }
  EXPECT_EQ(differ, 0);
  EXPECT_GT(changed, 0) << "the re-scan should change some frames";
}

// Writes the model of `from` into `to` with its vertices shuffled (the same surface, the same
// texture and ids, another vertex order: what another export of an unchanged scan may give).
void WriteShuffledCopy(const fs::path& from, const fs::path& to) {
  Mesh obj = ReadObjMesh(from / "mesh.obj").value();
  Mesh labels = ReadPlyMesh(from / "labels.ply").value();
  ASSERT_EQ(obj.vertices.size(), labels.vertices.size());
  std::vector<int> order(obj.vertices.size());  // order[new] = old
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937(5));
  std::vector<int> new_of(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) new_of[order[i]] = static_cast<int>(i);
  auto shuffle = [&](Mesh& mesh) {
    Mesh out = mesh;
    for (std::size_t i = 0; i < order.size(); ++i) {
      out.vertices[i] = mesh.vertices[order[i]];
      if (!mesh.vertex_colors.empty()) out.vertex_colors[i] = mesh.vertex_colors[order[i]];
      if (!mesh.vertex_instance_ids.empty()) {
        out.vertex_instance_ids[i] = mesh.vertex_instance_ids[order[i]];
        out.vertex_class_ids[i] = mesh.vertex_class_ids[order[i]];
      }
    }
    for (Eigen::Vector3i& t : out.triangles) t = {new_of[t[0]], new_of[t[1]], new_of[t[2]]};
    mesh = std::move(out);
  };
  shuffle(obj);
  shuffle(labels);
  ASSERT_TRUE(WriteObj(obj, to, "mesh"));
  ASSERT_TRUE(WritePly(labels, to / "labels.ply"));
}

TEST_F(SynthWorldChange, AnUnchangedRescanShowsNoSemanticChangeOnAnyFrame) {
  testing::TempDir copy("rio10-synth-unchanged");
  const fs::path world = copy.path() / "world";
  fs::copy(root(), world, fs::copy_options::recursive);
  const fs::path validation_model = world / "models" / kValidation.ToString();
  fs::remove_all(validation_model);
  WriteShuffledCopy(world / "models" / kReference.ToString(), validation_model);
  const Dataset dataset = Dataset::Open(world).value();
  const RenderScene scan = LoadedScene(dataset, kValidation);
  const RenderScene reference = LoadedScene(dataset, kReference);
  for (int index = 0; index < kFrames; ++index) {
    const ChangeStats stats = FrameStats(dataset, scan, reference, index);
    EXPECT_EQ(stats.semantic_change, 0.0) << "frame " << index;
    EXPECT_EQ(stats.geometric_change, 0.0) << "frame " << index;
  }
}

}  // namespace
}  // namespace rio10
