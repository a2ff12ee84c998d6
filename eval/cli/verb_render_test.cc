// End-to-end `rio10 render` on files written by our own writers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "eval/cli/verbs.h"
#include "eval/dataset/dataset.h"
#include "eval/dataset/ground_truth.h"
#include "eval/synth/synth_dataset.h"
#include "render/mesh_io.h"
#include "render/render_scene.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;

int RunVerb(std::vector<std::string> args) {
  args.insert(args.begin(), "render");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  return RunRender(static_cast<int>(argv.size()), argv.data());
}

// Exit code and stderr of one run.
std::pair<int, std::string> RunVerbCapturing(std::vector<std::string> args) {
  ::testing::internal::CaptureStderr();
  const int code = RunVerb(std::move(args));
  return {code, ::testing::internal::GetCapturedStderr()};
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
  EXPECT_EQ(ids->at(5, 110), 3);  // low left: the heaviest corner is (-4, 4, -3), id 3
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

TEST(VerbRender, BrokenInputsNameFileLineAndValue) {
  testing::TempDir dir;
  ASSERT_TRUE(WriteObj(Wall(), dir / "model", "mesh").ok());
  Mesh labelled = Wall();
  labelled.vertex_instance_ids = {3, 0, 0, 3, 0, 0};
  labelled.vertex_class_ids = {8, 0, 0, 8, 0, 0};
  ASSERT_TRUE(WritePly(labelled, dir / "model" / "labels.ply", true).ok());
  std::ofstream(dir / "poses.txt") << "seq01_02/frame-000007 1 0 0 0 0 0 1\n";
  const std::string obj = (dir / "model" / "mesh.obj").string();
  const std::string poses = (dir / "poses.txt").string();
  const std::string out = (dir / "out").string();
  const std::vector<std::string> common = {"--poses", poses, "--intrinsics", "100,100,50,60",
                                           "--out",   out,   "--quiet"};
  auto run = [&](std::vector<std::string> args) {
    args.insert(args.end(), common.begin(), common.end());
    return RunVerbCapturing(std::move(args));
  };

  // OBJ cut inside its last face line.
  const std::string text = testing::ReadTextFile(obj);
  std::ofstream(dir / "model" / "cut.obj", std::ios::binary)
      << text.substr(0, text.rfind("\nf ") + 6);
  auto [cut_code, cut_err] = run({"--mesh", (dir / "model" / "cut.obj").string()});
  EXPECT_EQ(cut_code, 1);
  EXPECT_THAT(cut_err, HasSubstr("cut.obj: line "));
  EXPECT_THAT(cut_err, HasSubstr("a face needs at least 3 corners, found 1 (truncated file?)"));

  // A face index past the last vertex.
  std::string bad_index = text;
  bad_index.replace(bad_index.rfind("\nf ") + 3, 1, "99");
  std::ofstream(dir / "model" / "index.obj", std::ios::binary) << bad_index;
  auto [index_code, index_err] = run({"--mesh", (dir / "model" / "index.obj").string()});
  EXPECT_EQ(index_code, 1);
  EXPECT_THAT(index_err, HasSubstr("index.obj: line "));
  EXPECT_THAT(index_err, HasSubstr("vertex index 99"));
  EXPECT_THAT(index_err, HasSubstr("out of range (6 v lines)"));

  // labels.ply cut short, and one without the instance property asked for.
  const std::string ply = testing::ReadTextFile(dir / "model" / "labels.ply");
  std::ofstream(dir / "model" / "cut.ply", std::ios::binary) << ply.substr(0, ply.size() - 3);
  auto [ply_code, ply_err] =
      run({"--mesh", obj, "--labels", (dir / "model" / "cut.ply").string(), "--what", "instances"});
  EXPECT_EQ(ply_code, 1);
  EXPECT_THAT(ply_err, HasSubstr("cut.ply: truncated binary body: face 3 of 4"));
  auto [prop_code, prop_err] =
      run({"--mesh", obj, "--labels", (dir / "model" / "labels.ply").string(),
           "--instance-property", "instanceId"});
  EXPECT_EQ(prop_code, 1);
  EXPECT_THAT(prop_err, HasSubstr("labels.ply: element vertex has no property 'instanceId'"));

  // Missing texture.
  std::filesystem::remove(dir / "model" / "mesh.refined_0.png");
  auto [tex_code, tex_err] = run({"--mesh", obj});
  EXPECT_EQ(tex_code, 1);
  EXPECT_THAT(tex_err, HasSubstr("mesh.obj: missing texture"));
  EXPECT_THAT(tex_err, HasSubstr("mesh.refined_0.png"));

  // A bad pose line: file, line, column and value.
  std::ofstream(dir / "bad.txt") << "seq01_02/frame-000007 1 0 0 0 0 x 1\n";
  auto [pose_code, pose_err] = RunVerbCapturing(
      {"--mesh", (dir / "model" / "labels.ply").string(), "--poses", (dir / "bad.txt").string(),
       "--intrinsics", "100,100,50,60", "--out", out, "--quiet"});
  EXPECT_EQ(pose_code, 1);
  EXPECT_THAT(pose_err, HasSubstr("bad.txt:1: error: column 7 (ty) \"x\" is not a number"));
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(VerbRender, LabelsWithoutFacesAreNotedAndGoByNearestVertex) {
  testing::TempDir dir;
  ASSERT_TRUE(WriteObj(Wall(), dir / "model", "mesh").ok());
  Mesh points = Wall();  // the wall's vertices as a point list, instance 3 on the left
  points.triangles.clear();
  points.vertex_instance_ids = {3, 0, 0, 3, 0, 0};
  points.vertex_class_ids = {8, 0, 0, 8, 0, 0};
  ASSERT_TRUE(WritePly(points, dir / "model" / "points.ply", true).ok());
  const Pose pose = LookAlongY();
  std::ofstream(dir / "poses.txt")
      << "seq01_02/frame-000007 " << pose.rotation.w() << " " << pose.rotation.x() << " "
      << pose.rotation.y() << " " << pose.rotation.z() << " 0 0 1\n";
  auto [code, err] = RunVerbCapturing(
      {"--mesh", (dir / "model" / "mesh.obj").string(), "--labels",
       (dir / "model" / "points.ply").string(), "--poses", (dir / "poses.txt").string(),
       "--intrinsics", "100,100,50,60", "--width", "100", "--height", "120", "--out",
       (dir / "out").string(), "--what", "instances", "--quiet"});
  EXPECT_EQ(code, 0) << err;
  EXPECT_THAT(err, HasSubstr("points.ply has no faces: each mesh vertex takes the ids of the "
                             "nearest labels vertex (ties: the smallest vertex index)"));
  Expected<InstanceImage> ids =
      ReadInstancePng(dir / "out" / "seq01_02" / "frame-000007.rendered.instances.png");
  ASSERT_TRUE(ids.ok()) << ids.message();
  EXPECT_EQ(ids->at(5, 110), 3);
  EXPECT_EQ(ids->at(95, 60), 0);
}

// The synthetic world's own instance images are renders of the triangles of the labels.ply it
// writes (ids by the corner with the largest barycentric weight); `rio10 render` of the same
// poses from mesh.obj and labels.ply must give them pixel for pixel. The surfaces are the same,
// so render traces one scene built from the same vertices and triangles: not even a tie on an
// exact triangle edge can come out differently (measured: 0 pixels differ, so the bound is 0).
// The nearest-vertex transfer this replaced differed wherever a wall meets the floor.
TEST(VerbRender, SynthWorldInstancesEqualItsOwnImages) {
  testing::TempDir dir;
  SynthOptions synth;
  synth.root = dir / "world";
  synth.scenes = 1;
  synth.rescans = 2;
  synth.frames = 12;
  synth.width_px = 270;
  synth.height_px = 480;
  synth.quiet = true;
  ASSERT_TRUE(GenerateSynthDataset(synth));
  const Intrinsics k = SynthIntrinsics().ScaledTo(synth.width_px, synth.height_px);
  char intrinsics[128];
  std::snprintf(intrinsics, sizeof(intrinsics), "%.17g,%.17g,%.17g,%.17g", k.fx, k.fy, k.cx, k.cy);
  const auto dataset = Dataset::Open(synth.root);
  ASSERT_TRUE(dataset) << dataset.message();
  std::size_t pixels = 0, differ = 0, labelled = 0;
  for (const char* sequence : {"seq01_01", "seq01_02"}) {
    const auto model = synth.root / "models" / sequence;
    ASSERT_EQ(RunVerb({"--mesh", (model / "mesh.obj").string(), "--labels",
                       (model / "labels.ply").string(), "--sequence",
                       (synth.root / "seq01" / sequence).string(), "--intrinsics", intrinsics,
                       "--width", "270", "--height", "480", "--what", "instances", "--out",
                       (dir / "out").string(), "--quiet"}),
              0);
    const auto frames = dataset->ListFrames(*ParseSequenceId(sequence));
    ASSERT_TRUE(frames) << frames.message();
    ASSERT_EQ(frames->size(), 12u);
    for (const FrameId& frame : *frames) {
      const auto own = ReadInstancePng(dataset->InstancesPath(frame));
      const auto rendered =
          ReadInstancePng(dir / "out" / (frame.ToString() + ".rendered.instances.png"));
      ASSERT_TRUE(own && rendered) << frame.ToString();
      ASSERT_EQ(own->pixels.size(), rendered->pixels.size());
      for (std::size_t p = 0; p < own->pixels.size(); ++p) {
        differ += own->pixels[p] != rendered->pixels[p];
        labelled += own->pixels[p] != 0;
      }
      pixels += own->pixels.size();
    }
  }
  EXPECT_GT(labelled, pixels / 2);
  EXPECT_EQ(differ, 0u) << "of " << pixels << " pixels";
}

// summary.json's object_aligned block of `rio10 eval` on the validation split of `root`.
nlohmann::json ObjectAligned(const std::filesystem::path& root, const std::filesystem::path& pred,
                             const std::filesystem::path& out) {
  std::vector<std::string> args = {"eval",  pred.string(), "--data", root.string(),
                                   "--out", out.string(),  "--quiet"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  EXPECT_EQ(RunEval(static_cast<int>(argv.size()), argv.data()), 0);
  std::ifstream in(out / "summary.json");
  return nlohmann::json::parse(in, nullptr, false)["object_aligned"];
}

TEST(VerbRender, SemanticsNamesWriteTheInstanceImagesEvalAsksFor) {
  // `rio10 eval` renders nothing: without semantics/ its object-aligned figure is not available
  // and the reason is a command; run as given, it writes the images the world came with.
  testing::TempDir dir;
  SynthOptions synth;
  synth.root = dir / "world";
  synth.scenes = 1;
  synth.rescans = 2;
  synth.frames = 12;
  synth.seed = 8;
  synth.width_px = 270;
  synth.height_px = 480;
  synth.quiet = true;
  ASSERT_TRUE(GenerateSynthDataset(synth));
  const auto dataset = Dataset::Open(synth.root);
  ASSERT_TRUE(dataset) << dataset.message();
  const SequenceId sequence{1, 2};
  const auto truth = LoadGroundTruth(*dataset, Split::kVal, std::nullopt);
  ASSERT_TRUE(truth) << truth.message();
  std::ofstream pred(dir / "pred.txt");
  for (const PoseRecord& g : *truth) {  // 1 m off: every frame fails globally
    const Eigen::Quaterniond& q = g.world_from_cam.rotation;
    const Eigen::Vector3d& t = g.world_from_cam.translation;
    pred.precision(17);
    pred << g.frame.ToString() << " " << q.w() << " " << q.x() << " " << q.y() << " " << q.z()
         << " " << t.x() + 1.0 << " " << t.y() << " " << t.z() << "\n";
  }
  pred.close();
  const auto semantics = synth.root / "semantics" / sequence.ToString();
  std::filesystem::rename(semantics, dir / "own");
  std::filesystem::create_directories(semantics);

  const nlohmann::json missing = ObjectAligned(synth.root, dir / "pred.txt", dir / "out1");
  ASSERT_TRUE(missing["not_available"].is_string()) << missing.dump(1);
  const std::string why = missing["not_available"];
  const std::size_t begin = why.find("`rio10 render "), end = why.rfind('`');
  ASSERT_NE(begin, std::string::npos) << why;
  std::istringstream command(why.substr(begin + 14, end - begin - 14));
  std::vector<std::string> args{std::istream_iterator<std::string>(command), {}};
  args.push_back("--quiet");
  ASSERT_EQ(RunVerb(args), 0) << why;

  std::size_t frames = 0, differ = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "own")) {
    if (entry.path().extension() != ".png") continue;
    const auto own = ReadInstancePng(entry.path());
    const auto rendered = ReadInstancePng(semantics / entry.path().filename());
    ASSERT_TRUE(own && rendered) << entry.path();
    ASSERT_EQ(own->pixels.size(), rendered->pixels.size());
    for (std::size_t p = 0; p < own->pixels.size(); ++p) {
      differ += own->pixels[p] != rendered->pixels[p];
    }
    ++frames;
  }
  EXPECT_EQ(frames, 12u);
  EXPECT_EQ(differ, 0u);
  EXPECT_FALSE(std::filesystem::exists(semantics / "frame-000000.rendered.classes.png"));
  const nlohmann::json found = ObjectAligned(synth.root, dir / "pred.txt", dir / "out2");
  EXPECT_TRUE(found["not_available"].is_null()) << found.dump(1);
  EXPECT_EQ(found["instance_images"]["read"], found["candidates"]);
}

}  // namespace
}  // namespace rio10
