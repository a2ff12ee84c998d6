#include "eval/synth/synth_dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "eval/dataset/benchmark.h"
#include "eval/dataset/dataset.h"
#include "eval/formats/pose_file.h"
#include "metrics/dcre.h"
#include "render/mesh_io.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

constexpr int kFrames = 8;

SynthOptions TinyOptions(const fs::path& root, std::uint64_t seed = 7) {
  SynthOptions o;
  o.root = root;
  o.scenes = 1;
  o.rescans = 2;
  o.frames = kFrames;
  o.seed = seed;
  o.width_px = 90;
  o.height_px = 160;
  o.quiet = true;
  return o;
}

// Relative path -> contents of every file under dir.
std::map<std::string, std::string> Tree(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = testing::ReadTextFile(e.path());
  }
  return files;
}

nlohmann::json ReadJson(const fs::path& path) { return nlohmann::json::parse(testing::ReadTextFile(path)); }

// One tiny world shared by the tests of this file (generating it is the slow part).
class SynthDatasetTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("rio10-synth");
    const auto summary = GenerateSynthDataset(TinyOptions(root()));
    ASSERT_TRUE(summary) << summary.message();
    EXPECT_EQ(summary->sequences, 3);
    EXPECT_EQ(summary->frames, 3u * kFrames);
    EXPECT_EQ(summary->hidden_gt_dir, hidden());
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path root() { return dir_->path() / "world"; }
  static fs::path hidden() { return dir_->path() / "world.hidden"; }
  static TempDir* dir_;
};
TempDir* SynthDatasetTest::dir_ = nullptr;

TEST_F(SynthDatasetTest, SameSeedGivesIdenticalBytesOtherSeedDiffers) {
  TempDir other;
  ASSERT_TRUE(GenerateSynthDataset(TinyOptions(other / "world")));
  const auto a = Tree(root()), b = Tree(other / "world");
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, contents] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(b.at(name) == contents) << name << " differs between two runs with one seed";
  }
  EXPECT_EQ(testing::ReadTextFile(hidden() / "test_gt.txt"), testing::ReadTextFile(other / "world.hidden" / "test_gt.txt"));

  TempDir third;
  ASSERT_TRUE(GenerateSynthDataset(TinyOptions(third / "world", 8)));
  EXPECT_NE(testing::ReadTextFile(root() / "seq01/seq01_01/frame-000000.color.jpg"),
            testing::ReadTextFile(third / "world/seq01/seq01_01/frame-000000.color.jpg"));
}

TEST_F(SynthDatasetTest, RefusesToOverwriteWithoutForce) {
  auto again = GenerateSynthDataset(TinyOptions(root()));
  ASSERT_FALSE(again);
  EXPECT_NE(again.message().find("--force"), std::string::npos) << again.message();
  TempDir foreign;
  std::ofstream(foreign / "notes.txt") << "user data";
  SynthOptions o = TinyOptions(foreign.path());
  o.overwrite = true;
  auto refused = GenerateSynthDataset(o);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.message().find("not a synthetic world"), std::string::npos);
  EXPECT_TRUE(fs::exists(foreign / "notes.txt"));
}

TEST_F(SynthDatasetTest, EveryFileTheReaderExpectsExistsAndParses) {
  const auto benchmark = Benchmark::ForDataset(root());
  ASSERT_TRUE(benchmark) << benchmark.message();
  ASSERT_EQ(benchmark->scenes().size(), 1u);
  EXPECT_EQ(benchmark->scenes()[0].train.ToString(), "seq01_01");
  EXPECT_EQ(benchmark->scenes()[0].val.ToString(), "seq01_02");
  ASSERT_EQ(benchmark->scenes()[0].test.size(), 1u);
  EXPECT_EQ(benchmark->scenes()[0].test[0].ToString(), "seq01_03");
  const auto intrinsics = benchmark->IntrinsicsOf(SequenceId{1, 3});
  ASSERT_TRUE(intrinsics);
  EXPECT_EQ(*intrinsics, SynthIntrinsics());

  const auto dataset = Dataset::Open(root());
  ASSERT_TRUE(dataset) << dataset.message();
  for (const Split split : {Split::kTrain, Split::kVal, Split::kTest}) {
    const auto frames = dataset->ListFrames(split);
    ASSERT_TRUE(frames) << frames.message();
    ASSERT_EQ(frames->size(), static_cast<std::size_t>(kFrames));
    for (const FrameId& frame : *frames) {
      const auto color = ReadColorImage(dataset->ColorPath(frame));
      ASSERT_TRUE(color) << color.message();
      EXPECT_EQ(color->width, 90);
      EXPECT_EQ(color->height, 160);
      const auto depth = ReadDepthPng(dataset->DepthPath(frame));
      ASSERT_TRUE(depth) << depth.message();
      EXPECT_EQ(depth->width, 90);
      const bool public_gt = split != Split::kTest;
      EXPECT_EQ(fs::exists(dataset->PosePath(frame)), public_gt) << frame.ToString();
      EXPECT_EQ(fs::exists(dataset->InstancesPath(frame)), public_gt) << frame.ToString();
      if (public_gt) {
        ASSERT_TRUE(ReadPoseMatrixFile(dataset->PosePath(frame)));
        const auto ids = ReadInstancePng(dataset->InstancesPath(frame));
        ASSERT_TRUE(ids) << ids.message();
        EXPECT_EQ(ids->width, 90);
      }
    }
  }
  for (int scan = 1; scan <= 3; ++scan) {
    const SequenceId sequence{1, scan};
    const auto labels = ReadInstanceLabels(dataset->InstanceLabelsPath(sequence));
    ASSERT_TRUE(labels) << labels.message();
    EXPECT_EQ(labels->at(1), "floor");
    const auto mesh = ReadObjMesh(dataset->ModelDir(sequence) / "mesh.obj");
    ASSERT_TRUE(mesh) << mesh.message();
    EXPECT_FALSE(mesh->texture.empty());
    const auto ply = ReadPlyLabels(dataset->ModelDir(sequence) / "labels.ply");
    ASSERT_TRUE(ply) << ply.message();
    EXPECT_EQ(ply->positions.size(), mesh->vertices.size());
    const auto nyu =
        ReadPlyLabels(dataset->ModelDir(sequence) / "labels.ply", {"objectId", "NYU40"});
    ASSERT_TRUE(nyu) << nyu.message();
  }
  // The hidden ground truth: the test poses, none of them in ROOT.
  const auto test_gt = ReadPoseFile(hidden() / "test_gt.txt");
  ASSERT_TRUE(test_gt) << test_gt.message();
  ASSERT_TRUE(test_gt->usable());
  EXPECT_EQ(test_gt->records.size(), static_cast<std::size_t>(kFrames));
  EXPECT_EQ(test_gt->records[0].frame.ToString(), "seq01_03/frame-000000");
  const auto val_gt = ReadPoseFile(hidden() / "val_gt.txt");
  ASSERT_TRUE(val_gt && val_gt->usable());
  const auto val_pose = ReadPoseMatrixFile(dataset->PosePath(val_gt->records[3].frame));
  ASSERT_TRUE(val_pose);
  EXPECT_NEAR((val_pose->translation - val_gt->records[3].world_from_cam.translation).norm(), 0,
              1e-6);
}

TEST_F(SynthDatasetTest, RenderedDepthAgreesWithThePoses) {
  const auto dataset = Dataset::Open(root());
  ASSERT_TRUE(dataset);
  const auto room_height = ReadJson(root() / "3RScan.json");  // only to check the file parses
  ASSERT_TRUE(room_height.is_array());
  int floor_pixels = 0;
  for (int index = 0; index < kFrames; ++index) {
    const FrameId frame{SequenceId{1, 1}, index};
    const auto depth = ReadDepthPng(dataset->DepthPath(frame));
    const auto ids = ReadInstancePng(dataset->InstancesPath(frame));
    const auto pose = ReadPoseMatrixFile(dataset->PosePath(frame));
    ASSERT_TRUE(depth && ids && pose);
    const Intrinsics k = SynthIntrinsics().ScaledTo(depth->width, depth->height);
    // Ground truth against itself scores 0; a 5 cm shift does not.
    const auto self = Dcre(*depth, SynthIntrinsics(), *pose, *pose);
    ASSERT_TRUE(self) << self.message();
    EXPECT_EQ(*self, 0.0);
    Pose shifted = *pose;
    shifted.translation.x() += 0.05;
    EXPECT_GT(*Dcre(*depth, SynthIntrinsics(), *pose, shifted), 0.001);
    // Every floor pixel (instance 1) back-projects onto the plane z = 0 (depth is rounded to
    // whole millimetres, so allow 3 mm).
    for (int row = 0; row < depth->height; ++row) {
      for (int col = 0; col < depth->width; ++col) {
        if (ids->at(col, row) != 1 || depth->at(col, row) == 0) continue;
        const Eigen::Vector3d world =
            pose->WorldFromCam() * k.BackProject(col, row, depth->at(col, row) / 1000.0);
        ASSERT_NEAR(world.z(), 0.0, 0.003) << frame.ToString() << " col " << col << " row " << row;
        ++floor_pixels;
      }
    }
  }
  EXPECT_GT(floor_pixels, 1000);
}

// Instance vertices of a labels.ply, in file order.
std::map<int, std::vector<Eigen::Vector3d>> VerticesByInstance(const fs::path& ply) {
  std::map<int, std::vector<Eigen::Vector3d>> out;
  const auto labels = ReadPlyLabels(ply);
  if (!labels) return out;
  for (std::size_t i = 0; i < labels->positions.size(); ++i) {
    out[labels->instance_ids[i]].push_back(labels->positions[i].cast<double>());
  }
  return out;
}

Eigen::Matrix4d FromColumnMajor(const nlohmann::json& sixteen) {
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i)
    m(i % 4, i / 4) = sixteen.at(static_cast<std::size_t>(i)).get<double>();
  return m;
}

TEST_F(SynthDatasetTest, RigidTransformsMapReferenceInstancesOntoRescans) {
  const nlohmann::json scenes = ReadJson(root() / "3RScan.json");
  ASSERT_EQ(scenes.size(), 1u);
  EXPECT_EQ(scenes[0]["reference"], "seq01_01");
  const auto reference = VerticesByInstance(root() / "models/seq01_01/labels.ply");
  ASSERT_FALSE(reference.empty());
  int checked = 0, nonrigid = 0;
  for (const nlohmann::json& scan : scenes[0]["scans"]) {
    const auto rescan =
        VerticesByInstance(root() / "models" / scan["reference"].get<std::string>() / "labels.ply");
    EXPECT_EQ(FromColumnMajor(scan["transform"]), Eigen::Matrix4d::Identity());
    for (const nlohmann::json& rigid : scan["rigid"]) {
      const int ref_id = rigid["instance_reference"], scan_id = rigid["instance_rescan"];
      const int symmetry = rigid["symmetry"];
      EXPECT_TRUE(symmetry >= 0 && symmetry <= 3);
      const Eigen::Matrix4d t = FromColumnMajor(rigid["transform"]);
      EXPECT_NEAR(t.row(3).norm(), 1.0, 1e-12);
      const auto& a = reference.at(ref_id);
      const auto& b = rescan.at(scan_id);
      ASSERT_EQ(a.size(), b.size());
      double worst = 0;
      for (std::size_t v = 0; v < a.size(); ++v) {
        worst = std::max(worst, ((t * a[v].homogeneous()).head<3>() - b[v]).norm());
      }
      EXPECT_LT(worst, 1e-4) << "instance " << ref_id << " in " << scan["reference"];
      // A recorded change really moves the object.
      EXPECT_GT((a.front() - b.front()).norm() +
                    (t.topLeftCorner<3, 3>() - Eigen::Matrix3d::Identity()).norm(),
                1e-6);
      ++checked;
    }
    for (const nlohmann::json& removed : scan["removed"]) {
      EXPECT_TRUE(reference.count(removed.get<int>()));
      EXPECT_FALSE(rescan.count(removed.get<int>()));
    }
    for (const nlohmann::json& deformed : scan["nonrigid"]) {
      const auto& a = reference.at(deformed.get<int>());
      const auto& b = rescan.at(deformed.get<int>());
      ASSERT_EQ(a.size(), b.size());
      double largest = 0;
      for (std::size_t v = 0; v < a.size(); ++v) largest = std::max(largest, (a[v] - b[v]).norm());
      EXPECT_GT(largest, 0.005);
      ++nonrigid;
    }
  }
  EXPECT_GT(checked, 0) << "the tiny world should move at least one object";
  EXPECT_EQ(nonrigid, 2) << "the blanket deforms in both re-scans";
  // Look-alikes: the transform maps one identical instance onto the other in the reference.
  ASSERT_FALSE(scenes[0]["ambiguity"].empty());
  for (const nlohmann::json& group : scenes[0]["ambiguity"]) {
    for (const nlohmann::json& pair : group) {
      const auto& a = reference.at(pair["instance_source"].get<int>());
      const auto& b = reference.at(pair["instance_target"].get<int>());
      const Eigen::Matrix4d t = FromColumnMajor(pair["transform"]);
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t v = 0; v < a.size(); ++v) {
        ASSERT_LT(((t * a[v].homogeneous()).head<3>() - b[v]).norm(), 1e-4);
      }
    }
  }
}

TEST_F(SynthDatasetTest, SceneGraphsUseTheInstancesOfEachScan) {
  const nlohmann::json objects = ReadJson(root() / "objects.json");
  const nlohmann::json relationships = ReadJson(root() / "relationships.json");
  ASSERT_EQ(objects["scans"].size(), 3u);
  ASSERT_EQ(relationships["scans"].size(), 3u);
  for (std::size_t s = 0; s < 3; ++s) {
    const nlohmann::json& scan = objects["scans"][s];
    EXPECT_EQ(scan["scan"], relationships["scans"][s]["scan"]);
    std::map<int, std::string> label_of;
    for (const nlohmann::json& o : scan["objects"]) {
      ASSERT_TRUE(o["id"].is_string());
      ASSERT_TRUE(o["global_id"].is_string());
      label_of[std::stoi(o["id"].get<std::string>())] = o["label"];
    }
    // instances.txt lists the same instances.
    const auto labels = ReadInstanceLabels(root() / "semantics" / scan["scan"].get<std::string>() /
                                           "instances.txt");
    ASSERT_TRUE(labels);
    EXPECT_EQ(*labels, label_of);
    std::set<std::string> predicates;
    for (const nlohmann::json& r : relationships["scans"][s]["relationships"]) {
      ASSERT_EQ(r.size(), 4u);
      const int subject = r[0], object = r[1];
      EXPECT_TRUE(label_of.count(subject) && label_of.count(object)) << r.dump();
      predicates.insert(r[3].get<std::string>());
      if (r[3] == "standing on" && label_of[subject] == "chair") {
        EXPECT_EQ(label_of[object], "floor");
      }
      if (r[3] == "hanging on") {
        EXPECT_EQ(label_of[object], "wall");
      }
    }
    for (const char* p : {"standing on", "lying on", "hanging on", "same as"}) {
      EXPECT_TRUE(predicates.count(p)) << p << " in " << scan["scan"];
    }
    EXPECT_TRUE(predicates.count("left") || predicates.count("right"));
    EXPECT_TRUE(predicates.count("bigger than") && predicates.count("smaller than"));
  }
}

TEST(SynthOptions, CheckRejectsBadNumbers) {
  SynthOptions o = TinyOptions("/tmp/x");
  EXPECT_TRUE(o.Check());
  o.rescans = 1;
  EXPECT_FALSE(o.Check());
  o = TinyOptions("/tmp/x");
  o.frames = 0;
  EXPECT_FALSE(o.Check());
  o = TinyOptions("");
  EXPECT_FALSE(o.Check());
}

TEST(SynthOptions, HiddenFolderDefaultsNextToRoot) {
  SynthOptions o;
  o.root = "/data/world/";
  EXPECT_EQ(SynthHiddenGtDir(o), fs::path("/data/world.hidden"));
  o.hidden_gt_dir = "/secret";
  EXPECT_EQ(SynthHiddenGtDir(o), fs::path("/secret"));
}

}  // namespace
}  // namespace rio10
