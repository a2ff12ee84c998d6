// Tests only (header-only, not part of rio10_server): a tiny RIO10 dataset on disk for the
// server tests. One scene: seq01_01 train, seq01_02 val (4 frames unless told, pose.txt
// public), seq01_03 test (as many, no pose.txt; its ground truth only in HIDDEN/test_gt.txt). Depth
// maps are 54 x 96 (a tenth of 540 x 960) at a constant 2 m. The test camera centres use
// distinctive digits (3.14159..., 2.71828..., 1.61803...) so a probe can prove they are never
// served.
#pragma once

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "eval/dataset/dataset.h"
#include "metrics/base/image.h"
#include "tests/testing/fixture_files.h"

namespace rio10::testing {

struct TestWorld {
  std::filesystem::path data;
  std::filesystem::path hidden;
  std::vector<std::string> val_frames;
  std::vector<std::string> test_frames;
  // Camera centres of the test frames (hidden).
  std::vector<std::array<double, 3>> test_centres;
};

inline std::string PoseLine(const std::string& frame, double tx, double ty, double tz) {
  char line[200];
  std::snprintf(line, sizeof(line), "%s 1 0 0 0 %.9f %.9f %.9f\n", frame.c_str(), tx, ty, tz);
  return line;
}

inline TestWorld WriteTestWorld(const std::filesystem::path& root, int frames_per_sequence = 4) {
  TestWorld world;
  world.data = root / "data";
  world.hidden = root / "hidden";
  WriteTextFile(world.data / "metadata.json",
                R"([{"train": "seq01_01", "val": "seq01_02", "test": ["seq01_03"]}])");
  WriteTextFile(world.data / "intrinsics.txt",
                "seq01_01 500 500 270 480\nseq01_02 500 500 270 480\nseq01_03 500 500 270 480\n");
  const DepthImage depth(54, 96, 2000);
  std::string test_gt = "# hidden test ground truth\n";
  for (int i = 0; i < frames_per_sequence; ++i) {
    char stem[32];
    std::snprintf(stem, sizeof(stem), "frame-%06d", i);
    for (const char* seq : {"seq01_01", "seq01_02", "seq01_03"}) {
      const std::filesystem::path dir = world.data / "seq01" / seq;
      WriteDepthPngFixture(dir / (std::string(stem) + ".rendered.depth.png"), depth);
      const std::string frame = std::string(seq) + "/" + stem;
      if (std::string(seq) == "seq01_03") {
        const std::array<double, 3> centre = {3.14159265 + i, 2.71828182, 1.61803398};
        world.test_centres.push_back(centre);
        world.test_frames.push_back(frame);
        test_gt += PoseLine(frame, centre[0], centre[1], centre[2]);
      } else {
        Pose pose;
        pose.translation = Eigen::Vector3d(0.5 * i, 0.25, 1.0);
        (void)WritePoseMatrixFile(dir / (std::string(stem) + ".pose.txt"), pose);
        if (std::string(seq) == "seq01_02") world.val_frames.push_back(frame);
      }
    }
  }
  WriteTextFile(world.hidden / "test_gt.txt", test_gt);
  return world;
}

// A val prediction file: the ground truth shifted by `offset_m` along x.
inline std::string ValPrediction(const TestWorld& world, double offset_m) {
  std::string text;
  for (std::size_t i = 0; i < world.val_frames.size(); ++i) {
    text += PoseLine(world.val_frames[i], 0.5 * static_cast<double>(i) + offset_m, 0.25, 1.0);
  }
  return text;
}

// Ground truth (identity rotations, these centres) written with a convention mistake: the
// quaternion columns as `qx qy qz qw` (scipy's as_quat order), or every pose world-to-camera.
enum class PoseMistake { kXyzwQuaternion, kWorldToCamera };
inline std::string WithMistake(const std::vector<std::string>& frames,
                               const std::vector<std::array<double, 3>>& centres,
                               PoseMistake mistake) {
  std::string text;
  char line[200];
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto& c = centres[i];
    if (mistake == PoseMistake::kWorldToCamera) {
      text += PoseLine(frames[i], -c[0], -c[1], -c[2]);  // identity rotation: t' = -t
      continue;
    }
    std::snprintf(line, sizeof(line), "%s 0 0 0 1 %.9f %.9f %.9f\n", frames[i].c_str(), c[0], c[1],
                  c[2]);
    text += line;
  }
  return text;
}
inline std::vector<std::array<double, 3>> ValCentres(const TestWorld& world) {
  std::vector<std::array<double, 3>> centres;
  for (std::size_t i = 0; i < world.val_frames.size(); ++i) {
    centres.push_back({0.5 * static_cast<double>(i), 0.25, 1.0});
  }
  return centres;
}
inline std::string ValGroundTruthWith(const TestWorld& world, PoseMistake mistake) {
  return WithMistake(world.val_frames, ValCentres(world), mistake);
}
inline std::string TestGroundTruthWith(const TestWorld& world, PoseMistake mistake) {
  return WithMistake(world.test_frames, world.test_centres, mistake);
}

// A test prediction file with poses unrelated to the hidden ground truth.
inline std::string TestPrediction(const TestWorld& world) {
  std::string text;
  for (std::size_t i = 0; i < world.test_frames.size(); ++i) {
    text += PoseLine(world.test_frames[i], 0.1 * static_cast<double>(i), 0.0, 0.0);
  }
  return text;
}

}  // namespace rio10::testing
