// A RIO10 dataset unpacked on disk (docs/FORMATS.md#dataset-layout):
//   ROOT/seqXX/seqXX_YY/frame-NNNNNN.{color.jpg,pose.txt,rendered.depth.png}
//   ROOT/semantics/seqXX_YY/frame-NNNNNN.instances.png, ROOT/semantics/seqXX_YY/instances.txt
//   ROOT/models/seqXX_YY/{mesh.obj,mesh.refined.mtl,mesh.refined_0.png,labels.ply}
// plus optionally ROOT/metadata.json and ROOT/intrinsics.txt (else the official ones apply).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "eval/dataset/benchmark.h"
#include "eval/formats/frame_id.h"
#include "metrics/base/expected.h"
#include "metrics/base/image.h"
#include "metrics/camera.h"

namespace rio10 {

class Dataset {
 public:
  // Fails when ROOT is not a folder or its metadata.json / intrinsics.txt do not parse.
  static Expected<Dataset> Open(const std::filesystem::path& root);

  const std::filesystem::path& root() const { return root_; }
  const Benchmark& benchmark() const { return benchmark_; }

  std::filesystem::path SequenceDir(SequenceId sequence) const;  // ROOT/seqXX/seqXX_YY
  std::filesystem::path ColorPath(const FrameId& frame) const;
  std::filesystem::path PosePath(const FrameId& frame) const;
  std::filesystem::path DepthPath(const FrameId& frame) const;
  std::filesystem::path InstancesPath(const FrameId& frame) const;
  std::filesystem::path InstanceLabelsPath(SequenceId sequence) const;
  std::filesystem::path ModelDir(SequenceId sequence) const;  // ROOT/models/seqXX_YY

  // Frames of a sequence, sorted: every index with a color.jpg, pose.txt or
  // rendered.depth.png file. Error if the sequence folder is missing or holds no frame.
  Expected<std::vector<FrameId>> ListFrames(SequenceId sequence) const;
  // Frames of every sequence of a split, in benchmark order.
  Expected<std::vector<FrameId>> ListFrames(Split split) const;
  // Intrinsics of the sequence, for the full 540 x 960 image.
  Expected<Intrinsics> IntrinsicsOf(SequenceId sequence) const {
    return benchmark_.IntrinsicsOf(sequence);
  }

 private:
  std::filesystem::path root_;
  Benchmark benchmark_;
};

// Per-frame `frame-NNNNNN.pose.txt`: 4 rows of 4 numbers, camera-to-world, metres. The last
// row must be 0 0 0 1 and the rotation orthonormal (to 1e-3); errors name the path.
Expected<Pose> ReadPoseMatrixFile(const std::filesystem::path& path);
Status WritePoseMatrixFile(const std::filesystem::path& path, const Pose& world_from_cam);

// 16-bit single-channel PNG, depth in millimetres (0 = no surface).
Expected<DepthImage> ReadDepthPng(const std::filesystem::path& path);
// ReadDepthPng into `depth_mm` with the file read into `file_bytes`, both buffers reused across
// calls (eval/dataset/depth_png.h keeps one a thread): the same checks and messages.
Status ReadDepthPngInto(const std::filesystem::path& path, std::string& file_bytes,
                        DepthImage& depth_mm);
// 8-bit colour image (JPG or PNG), returned as RGB.
Expected<ColorImage> ReadColorImage(const std::filesystem::path& path);
// Instance ids per pixel: 16-bit or 8-bit single-channel PNG (0 = none).
Expected<InstanceImage> ReadInstancePng(const std::filesystem::path& path);
// instances.txt: one `id label` line per instance (the label may contain spaces).
Expected<std::map<int, std::string>> ReadInstanceLabels(const std::filesystem::path& path);

}  // namespace rio10
