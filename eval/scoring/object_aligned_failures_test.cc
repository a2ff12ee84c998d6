// Object-aligned failures on a synthetic world (docs/METRICS.md, "Object-aligned failures"):
// a prediction built on purpose as the ground truth with a moved object's motion undone is
// found (from the instance images of the validation split, and rendered from labels.ply for the
// test split); a plain wrong one, a correct one and one aligned to an object below the minimum
// share are not; without 3RScan.json or anything to get instance images from, the figure is
// not available (null), never 0.
#include "eval/scoring/object_aligned_failures.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>

#include "eval/dataset/dataset.h"
#include "eval/dataset/ground_truth.h"
#include "eval/formats/object_annotations_io.h"
#include "eval/scoring/evaluate.h"
#include "eval/scoring/evaluation_report.h"
#include "eval/scoring/object_aligned_labels_render.h"
#include "eval/scoring/object_aligned_summary.h"
#include "eval/synth/synth_dataset.h"
#include "metrics/dcre.h"
#include "render/mesh_io.h"
#include "render/render_scene.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/json_schema_check.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const SequenceId kValidation{1, 2}, kTest{1, 3};

class ObjectAlignedFailures : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir("rio10-object-aligned");
    SynthOptions options;
    options.root = dir_->path() / "world";
    options.scenes = 1;
    options.rescans = 3;
    options.frames = 40;
    // Seed 8: a lamp fills 8% of a validation frame, a door 7% of a test frame (the moved
    // objects of most seeds stay below 5% in 40 frames).
    options.seed = 8;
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
  static fs::path Root() { return dir_->path() / "world"; }
  static fs::path Hidden() { return dir_->path() / "world.hidden"; }
  static testing::TempDir* dir_;
};
testing::TempDir* ObjectAlignedFailures::dir_ = nullptr;

// One moved instance seen in one frame: its share of the valid depth pixels, its motion, and
// the global DCRE of the object-aligned pose.
struct Sighting {
  PoseRecord truth;
  int instance = 0;
  double share = 0;
  Eigen::Matrix4d motion;
  double aligned_dcre = 0;  // DCRE(P, inv(T) P)
  int moved_objects_over_5_percent = 0;
};

// The ground truth with the motion undone, written out here (not ObjectAlignedPose): inv(T) P.
Pose Undone(const Pose& world_from_cam, const Eigen::Matrix4d& motion) {
  return Pose::FromMatrix(motion.inverse() * world_from_cam.Matrix());
}

std::vector<PoseRecord> Truth(const Dataset& dataset, Split split,
                              const std::optional<fs::path>& gt) {
  auto truth = LoadGroundTruth(dataset, split, gt);
  EXPECT_TRUE(truth) << truth.message();
  return truth ? std::move(*truth) : std::vector<PoseRecord>();
}

const RescanAnnotation& RescanOf(const ObjectAnnotations& annotations, SequenceId sequence) {
  for (const SceneAnnotation& scene : annotations.scenes) {
    for (const RescanAnnotation& rescan : scene.rescans) {
      if (rescan.id == sequence.ToString()) return rescan;
    }
  }
  ADD_FAILURE() << sequence.ToString() << " not in 3RScan.json";
  static const RescanAnnotation kNone;
  return kNone;
}

// Every (frame, moved instance) of a sequence with at least one pixel, instance ids from
// semantics/ or, for the test split, rendered from labels.ply here.
std::vector<Sighting> Sightings(const Dataset& dataset, Split split, SequenceId sequence,
                                const std::optional<fs::path>& gt) {
  const auto annotations = ReadObjectAnnotations(dataset.root() / "3RScan.json").value();
  const RescanAnnotation& rescan = RescanOf(annotations, sequence);
  const Intrinsics k = dataset.IntrinsicsOf(sequence).value();
  std::optional<RenderScene> scene;
  if (split == Split::kTest) {
    Mesh mesh = ReadPlyMesh(dataset.ModelDir(sequence) / "labels.ply").value();
    scene.emplace(RenderScene::Create(std::move(mesh)).value());
  }
  std::vector<Sighting> out;
  for (const PoseRecord& g : Truth(dataset, split, gt)) {
    if (g.frame.sequence != sequence) continue;
    const DepthImage depth = ReadDepthPng(dataset.DepthPath(g.frame)).value();
    InstanceImage ids;
    if (scene) {
      RenderOptions render;
      render.instances = true;
      ids =
          scene->Render(IntrinsicsForDepth(k, depth.width, depth.height), g.world_from_cam, render)
              .instance_ids;
    } else {
      ids = ReadInstancePng(dataset.InstancesPath(g.frame)).value();
    }
    EXPECT_EQ(ids.width, depth.width);
    double valid = 0;
    for (const auto d : depth.pixels) valid += d != 0;
    std::vector<Sighting> frame;
    for (const RigidChange& change : rescan.rigid) {
      double pixels = 0;
      for (std::size_t p = 0; p < depth.pixels.size(); ++p) {
        pixels += depth.pixels[p] != 0 && ids.pixels[p] == change.instance_rescan;
      }
      if (pixels == 0) continue;
      const Pose aligned = Undone(g.world_from_cam, change.rescan_from_reference);
      frame.push_back({g, change.instance_rescan, pixels / valid, change.rescan_from_reference,
                       Dcre(depth, k, g.world_from_cam, aligned).value()});
    }
    int large = 0;
    for (const Sighting& s : frame) large += s.share >= kObjectAlignedMinObjectShare;
    for (Sighting& s : frame) {
      s.moved_objects_over_5_percent = large;
      out.push_back(s);
    }
  }
  return out;
}

// The sighting of the largest share whose object-aligned pose fails globally (and no other
// moved object in view reaches 5%), and one whose object is below 5% (alone in view).
struct Picked {
  std::optional<Sighting> large, small;
};
Picked Pick(const std::vector<Sighting>& sightings) {
  Picked picked;
  for (const Sighting& s : sightings) {
    if (!(s.aligned_dcre >= 0.15)) continue;
    if (s.share >= kObjectAlignedMinObjectShare && s.moved_objects_over_5_percent == 1 &&
        (!picked.large || s.share > picked.large->share)) {
      picked.large = s;
    }
    if (s.share < kObjectAlignedMinObjectShare && s.share > 0.01 &&
        s.moved_objects_over_5_percent == 0 && !picked.small) {
      picked.small = s;
    }
  }
  return picked;
}

std::string Line(const FrameId& frame, const Pose& pose) {
  char line[256];
  const Eigen::Quaterniond& q = pose.rotation;
  std::snprintf(line, sizeof line, "%s %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                frame.ToString().c_str(), q.w(), q.x(), q.y(), q.z(), pose.translation.x(),
                pose.translation.y(), pose.translation.z());
  return line;
}

Pose Shifted(Pose pose, double dx_m) {
  pose.translation.x() += dx_m;
  return pose;
}

json Evaluated(const Dataset& dataset, const std::string& predictions, Split split,
               const std::optional<fs::path>& gt,
               const std::optional<fs::path>& annotations = std::nullopt,
               std::size_t* failed = nullptr,
               InstanceImageRenderer renderer = RenderInstancesFromLabelsPly) {
  EvaluateOptions options;
  options.instance_renderer = std::move(renderer);
  options.split = split;
  options.ground_truth_file = gt;
  options.annotations_file = annotations;
  auto result = Evaluate(dataset, ParsePoseFile(predictions, "pred.txt"), options);
  EXPECT_TRUE(result) << result.message();
  if (!result) return json();
  for (const FrameErrors& e : result->errors) {
    if (failed && e.dcre >= 0.15) ++*failed;
  }
  return result->summary;
}

std::string SchemaProblems(const json& summary) {
  testing::JsonSchemaChecker checker;
  return testing::JsonSchemaChecker::Join(
      checker.Check(summary, testing::SourceDir() / "schemas" / "summary.schema.json"));
}

TEST_F(ObjectAlignedFailures, TheObjectAlignedPoseSeesTheObjectOfTheReferenceAsTheRescan) {
  // The direction of T: rendered from the reference scan at P_obj = inv(T) P, the moved object
  // covers the pixels it covers in the re-scan's instance image at P; at T P it does not.
  const Dataset dataset = Dataset::Open(Root()).value();
  const Picked picked = Pick(Sightings(dataset, Split::kVal, kValidation, std::nullopt));
  ASSERT_TRUE(picked.large) << "no frame of seq01_02 shows a moved object over 5%";
  const Sighting& s = *picked.large;
  const InstanceImage rescan = ReadInstancePng(dataset.InstancesPath(s.truth.frame)).value();
  Mesh reference_mesh = ReadPlyMesh(dataset.ModelDir({1, 1}) / "labels.ply").value();
  const RenderScene reference = RenderScene::Create(std::move(reference_mesh)).value();
  const Intrinsics k =
      IntrinsicsForDepth(dataset.IntrinsicsOf(kValidation).value(), rescan.width, rescan.height);
  RenderOptions render;
  render.instances = true;
  auto overlap = [&](const Pose& pose) {
    const InstanceImage seen = reference.Render(k, pose, render).instance_ids;
    double both = 0, either = 0;
    for (std::size_t p = 0; p < seen.pixels.size(); ++p) {
      const bool a = rescan.pixels[p] == s.instance, b = seen.pixels[p] == s.instance;
      both += a && b;
      either += a || b;
    }
    return both / either;
  };
  const Pose aligned = Undone(s.truth.world_from_cam, s.motion);
  Pose wrong_way = Pose::FromMatrix(s.motion * s.truth.world_from_cam.Matrix());
  // Not 1: around the object the two scans differ (what occludes it, what it stands on).
  EXPECT_GT(overlap(aligned), 0.6);
  EXPECT_LT(overlap(wrong_way), 0.1);
}

TEST_F(ObjectAlignedFailures, FoundForAnObjectAlignedPredictionOnly) {
  const Dataset dataset = Dataset::Open(Root()).value();
  const Picked picked = Pick(Sightings(dataset, Split::kVal, kValidation, std::nullopt));
  ASSERT_TRUE(picked.large) << "no frame of seq01_02 shows a moved object over 5%";
  ASSERT_TRUE(picked.small) << "no frame of seq01_02 shows a moved object below 5% alone";
  const Sighting& large = *picked.large;
  const Sighting& small = *picked.small;
  ASSERT_NE(large.truth.frame.index, small.truth.frame.index);
  std::string predictions;
  std::vector<FrameId> wrong, correct;
  for (const PoseRecord& g : Truth(dataset, Split::kVal, std::nullopt)) {
    if (g.frame == large.truth.frame) {
      predictions += Line(g.frame, Undone(g.world_from_cam, large.motion));
    } else if (g.frame == small.truth.frame) {
      predictions += Line(g.frame, Undone(g.world_from_cam, small.motion));
    } else if (g.frame.index % 2 == 0) {
      predictions += Line(g.frame, Shifted(g.world_from_cam, 1.0));  // plain wrong: 1 m off
      wrong.push_back(g.frame);
    } else {
      predictions += Line(g.frame, g.world_from_cam);
      correct.push_back(g.frame);
    }
  }
  ASSERT_GT(wrong.size(), 5u);
  ASSERT_GT(correct.size(), 5u);
  std::size_t failed = 0;
  const json summary =
      Evaluated(dataset, predictions, Split::kVal, std::nullopt, std::nullopt, &failed);
  EXPECT_EQ(SchemaProblems(summary), "");
  const json& block = summary["object_aligned"];
  ASSERT_TRUE(block.is_object()) << summary.dump(1);
  EXPECT_TRUE(block["not_available"].is_null()) << block.dump(1);
  ASSERT_EQ(block["count"], 1) << block.dump(1);
  const std::size_t frames = summary["frames"]["ground_truth"].get<std::size_t>();
  EXPECT_EQ(block["frames"], frames);
  EXPECT_DOUBLE_EQ(block["fraction"].get<double>(), 1.0 / static_cast<double>(frames));
  EXPECT_EQ(summary["metrics"][kObjectAlignedMetricKey], block["fraction"]);
  ASSERT_EQ(block["detected"].size(), 1u);
  const json& found = block["detected"][0];
  EXPECT_EQ(found["frame"], large.truth.frame.ToString());
  EXPECT_EQ(found["instance"], large.instance);
  EXPECT_NEAR(found["object_share"].get<double>(), large.share, 1e-12);
  EXPECT_NEAR(found["object_dcre"].get<double>(), 0.0, 1e-9);
  EXPECT_GE(found["dcre"].get<double>(), 0.15);
  // The globally failed frames (most 1 m shifts, both aligned ones) were looked at; their
  // instance images came from disk.
  EXPECT_GT(failed, wrong.size() / 2 + 2);
  EXPECT_EQ(block["candidates"].get<std::size_t>(), failed);
  EXPECT_EQ(block["instance_images"]["rendered"], 0);
  EXPECT_EQ(block["instance_images"]["ruled_out"], 0);  // only frames without an image
  EXPECT_EQ(block["per_scene"].size(), 1u);
  EXPECT_EQ(block["per_scene"][0]["count"], 1);
  // The report shows the figure and the frame.
  const std::string report = EvaluationReportDocument(summary).dump();
  EXPECT_NE(report.find("Object-aligned failures (thesis Tbl. 8.2)"), std::string::npos);
  EXPECT_NE(report.find(large.truth.frame.ToString()), std::string::npos);
}

TEST_F(ObjectAlignedFailures, AMinimumShareAboveTheObjectsShareDropsIt) {
  const Dataset dataset = Dataset::Open(Root()).value();
  const Picked picked = Pick(Sightings(dataset, Split::kVal, kValidation, std::nullopt));
  ASSERT_TRUE(picked.large);
  const Sighting& s = *picked.large;
  const std::vector<PoseRecord> truth = Truth(dataset, Split::kVal, std::nullopt);
  PoseRecord prediction = s.truth;
  prediction.world_from_cam = Undone(s.truth.world_from_cam, s.motion);
  std::vector<const PoseRecord*> prediction_of(truth.size(), nullptr);
  std::vector<FrameScore> scores(truth.size());
  std::map<SequenceId, Intrinsics> intrinsics;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    intrinsics[truth[i].frame.sequence] = dataset.IntrinsicsOf(truth[i].frame.sequence).value();
    if (truth[i].frame != s.truth.frame) continue;
    prediction_of[i] = &prediction;
    scores[i].predicted = true;
    scores[i].dcre = s.aligned_dcre;
  }
  const ReadFrameDepth read = [&](const FrameId& f, DepthImage* d) {
    *d = ReadDepthPng(dataset.DepthPath(f)).value();
    return OkStatus();
  };
  ObjectAlignedOptions options;
  options.annotations = Root() / "3RScan.json";
  EXPECT_EQ(
      FindObjectAlignedFailures(dataset, truth, prediction_of, scores, intrinsics, read, options)
          ->count,
      1u);
  options.min_object_share = s.share * 1.01;
  EXPECT_EQ(
      FindObjectAlignedFailures(dataset, truth, prediction_of, scores, intrinsics, read, options)
          ->count,
      0u);
}

TEST_F(ObjectAlignedFailures, TestSplitRendersTheInstanceImagesFromLabelsPly) {
  const Dataset dataset = Dataset::Open(Root()).value();
  const fs::path gt = Hidden() / "test_gt.txt";
  std::optional<Sighting> chosen;
  for (const SequenceId sequence : {kTest, SequenceId{1, 4}}) {
    if (!chosen) chosen = Pick(Sightings(dataset, Split::kTest, sequence, gt)).large;
  }
  ASSERT_TRUE(chosen) << "no test frame shows a moved object over 5%";
  ASSERT_FALSE(fs::exists(dataset.InstancesPath(chosen->truth.frame)));
  std::string predictions;
  for (const PoseRecord& g : Truth(dataset, Split::kTest, gt)) {
    predictions += g.frame == chosen->truth.frame
                       ? Line(g.frame, Undone(g.world_from_cam, chosen->motion))
                       : Line(g.frame, Shifted(g.world_from_cam, 1.0));
  }
  const json summary = Evaluated(dataset, predictions, Split::kTest, gt);
  const json& block = summary["object_aligned"];
  ASSERT_EQ(block["count"], 1) << block.dump(1);
  EXPECT_EQ(block["detected"][0]["frame"], chosen->truth.frame.ToString());
  EXPECT_GT(block["instance_images"]["rendered"].get<int>(), 0);
  EXPECT_EQ(block["instance_images"]["read"], 0);
  EXPECT_EQ(block["instance_images"]["rendered"].get<std::size_t>() +
                block["instance_images"]["ruled_out"].get<std::size_t>(),
            block["candidates"].get<std::size_t>());

  // Without labels.ply the failed frames of that sequence cannot be decided: not available.
  const fs::path labels = dataset.ModelDir(chosen->truth.frame.sequence) / "labels.ply";
  fs::rename(labels, labels.string() + ".away");
  const json without = Evaluated(dataset, predictions, Split::kTest, gt);
  fs::rename(labels.string() + ".away", labels);
  const json& missing = without["object_aligned"];
  EXPECT_TRUE(missing["count"].is_null()) << missing.dump(1);
  EXPECT_TRUE(missing["fraction"].is_null());
  EXPECT_TRUE(without["metrics"][kObjectAlignedMetricKey].is_null());
  const std::string sequence = chosen->truth.frame.sequence.ToString();
  EXPECT_EQ(missing["not_available"], "no instance images in semantics/" + sequence +
                                          " and no models/" + sequence +
                                          "/labels.ply to render them from (" + sequence + ")");
  EXPECT_EQ(SchemaProblems(without), "");
}

TEST_F(ObjectAlignedFailures, WithoutRendererAFrameLackingItsInstanceImageNamesTheRenderCommand) {
  // `rio10 eval` injects no renderer: the test split's figure is not available, and the reason
  // is a command that writes the missing images where the evaluation reads them.
  const Dataset dataset = Dataset::Open(Root()).value();
  const fs::path gt = Hidden() / "test_gt.txt";
  std::string predictions;
  for (const PoseRecord& g : Truth(dataset, Split::kTest, gt)) {
    predictions += Line(g.frame, Shifted(g.world_from_cam, 1.0));
  }
  const json summary = Evaluated(dataset, predictions, Split::kTest, gt, std::nullopt, nullptr, {});
  const json& block = summary["object_aligned"];
  EXPECT_TRUE(block["count"].is_null()) << block.dump(1);
  EXPECT_EQ(block["instance_images"]["rendered"], 0);
  EXPECT_EQ(SchemaProblems(summary), "");
  const std::string why = block["not_available"].get<std::string>();
  const std::string prefix = "no instance image semantics/seq01_03/frame-";
  EXPECT_EQ(why.substr(0, prefix.size()), prefix) << why;
  const std::string command = RenderInstancesCommand(
      dataset, kTest, dataset.IntrinsicsOf(kTest).value().ScaledTo(270, 480), gt);
  EXPECT_NE(why.find("; render them with `" + command + "`"), std::string::npos) << why;
  EXPECT_NE(command.find("--semantics-names"), std::string::npos);
}

TEST_F(ObjectAlignedFailures, TheProjectedBoxBoundsTheRenderedPixelsOfEveryMovedObject) {
  // What lets a frame without instance image go unrendered: the bound is never below the
  // rendered count (every test frame, every moved instance), and it is tight enough to rule
  // some frames out.
  const Dataset dataset = Dataset::Open(Root()).value();
  const auto annotations = ReadObjectAnnotations(Root() / "3RScan.json").value();
  const RescanAnnotation& rescan = RescanOf(annotations, kTest);
  Mesh mesh = ReadPlyMesh(dataset.ModelDir(kTest) / "labels.ply").value();
  const auto boxes = object_aligned_internal::InstanceBoxes(mesh);
  const RenderScene scene = RenderScene::Create(std::move(mesh)).value();
  const Intrinsics k540 = dataset.IntrinsicsOf(kTest).value();
  int checked = 0, unbounded = 0, below_share = 0;
  for (const PoseRecord& g : Truth(dataset, Split::kTest, Hidden() / "test_gt.txt")) {
    if (g.frame.sequence != kTest) continue;
    const DepthImage depth = ReadDepthPng(dataset.DepthPath(g.frame)).value();
    const Intrinsics k = IntrinsicsForDepth(k540, depth.width, depth.height);
    RenderOptions render;
    render.instances = true;
    const InstanceImage ids = scene.Render(k, g.world_from_cam, render).instance_ids;
    double valid = 0;
    for (const auto d : depth.pixels) valid += d != 0;
    for (const RigidChange& change : rescan.rigid) {
      std::int64_t pixels = 0;
      for (std::size_t p = 0; p < ids.pixels.size(); ++p) {
        pixels += depth.pixels[p] != 0 && ids.pixels[p] == change.instance_rescan;
      }
      ASSERT_TRUE(boxes.contains(change.instance_rescan));
      const auto bound = object_aligned_internal::ValidPixelsInProjectedBox(
          depth, k, g.world_from_cam, boxes.at(change.instance_rescan));
      ++checked;
      if (!bound) {
        ++unbounded;
        continue;
      }
      EXPECT_GE(*bound, pixels) << g.frame.ToString() << " instance " << change.instance_rescan;
      below_share += static_cast<double>(*bound) < kObjectAlignedMinObjectShare * valid;
    }
  }
  EXPECT_GT(checked, 40);
  EXPECT_LT(unbounded, checked);
  EXPECT_GT(below_share, 0);
}

TEST_F(ObjectAlignedFailures, NoAnnotationsIsNotAvailableNeverZero) {
  const Dataset dataset = Dataset::Open(Root()).value();
  std::string predictions;
  for (const PoseRecord& g : Truth(dataset, Split::kVal, std::nullopt)) {
    predictions += Line(g.frame, Shifted(g.world_from_cam, 1.0));
  }
  const json summary =
      Evaluated(dataset, predictions, Split::kVal, std::nullopt, dir_->path() / "none.json");
  EXPECT_EQ(SchemaProblems(summary), "");
  const json& block = summary["object_aligned"];
  EXPECT_TRUE(block["count"].is_null());
  EXPECT_TRUE(block["fraction"].is_null());
  EXPECT_TRUE(summary["metrics"][kObjectAlignedMetricKey].is_null());
  EXPECT_NE(block["not_available"].get<std::string>().find("no 3RScan.json ("), std::string::npos);
  EXPECT_TRUE(block["per_scene"][0]["fraction"].is_null());
  // The default is ROOT/3RScan.json: with it the same file has a figure (the shifts fit no object).
  const json found = Evaluated(dataset, predictions, Split::kVal, std::nullopt);
  EXPECT_EQ(found["object_aligned"]["count"], 0);
  EXPECT_EQ(found["metrics"][kObjectAlignedMetricKey], 0.0);
}

TEST_F(ObjectAlignedFailures, APublicReleaseListsNoFrame) {
  const Dataset dataset = Dataset::Open(Root()).value();
  const Picked picked = Pick(Sightings(dataset, Split::kVal, kValidation, std::nullopt));
  ASSERT_TRUE(picked.large);
  ObjectAlignedResult result;
  result.frames = 200;
  result.count = 1;
  result.candidates = 3;
  result.detected.push_back({picked.large->truth.frame, picked.large->instance, 0.2, 0.3, 0.01});
  result.per_scene = {{1, 150, 1, std::nullopt}, {2, 50, 0, std::nullopt}};
  json summary = {{"metrics", json::object()}};
  std::string text;
  AddObjectAlignedSummary(result, ObjectAlignedOptions{}, PublicRelease{100}, summary, text);
  const json& block = summary["object_aligned"];
  EXPECT_TRUE(block["detected"].empty());
  EXPECT_FALSE(block.contains("candidates"));
  EXPECT_EQ(block["fraction"], 0.005);
  // Scene 2 has fewer than 100 frames, and scene 1 would be the total minus it.
  EXPECT_TRUE(block["per_scene"][1]["fraction"].is_null());
  EXPECT_TRUE(block["per_scene"][0]["fraction"].is_null());
  EXPECT_NE(text.find("Object-aligned failures (thesis Tbl. 8.2, docs/METRICS.md): 0.0050 (1 of "
                      "200 frames)"),
            std::string::npos)
      << text;
}

}  // namespace
}  // namespace rio10
