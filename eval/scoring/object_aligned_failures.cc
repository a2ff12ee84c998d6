#include "eval/scoring/object_aligned_failures.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <system_error>

#include "eval/formats/object_annotations_io.h"
#include "metrics/base/progress.h"
#include "metrics/dcre.h"

namespace rio10 {
namespace fs = std::filesystem;

namespace object_aligned_internal {

std::optional<std::int64_t> ValidPixelsInProjectedBox(const DepthImage& depth, const Intrinsics& k,
                                                      const Pose& world_from_cam,
                                                      const Eigen::AlignedBox3d& box) {
  const Eigen::Isometry3d cam_from_world = world_from_cam.WorldFromCam().inverse();
  double min_u = std::numeric_limits<double>::infinity(), max_u = -min_u;
  double min_v = min_u, max_v = -min_u;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d x =
        cam_from_world * box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
    if (!(x.z() > 1e-6)) return std::nullopt;
    const Eigen::Vector2d uv = k.Project(x);
    min_u = std::min(min_u, uv.x());
    max_u = std::max(max_u, uv.x());
    min_v = std::min(min_v, uv.y());
    max_v = std::max(max_v, uv.y());
  }
  const double w = depth.width, h = depth.height;
  const int col_begin = static_cast<int>(std::clamp(std::floor(min_u) - 1, 0.0, w));
  const int col_end = static_cast<int>(std::clamp(std::ceil(max_u) + 2, 0.0, w));
  const int row_begin = static_cast<int>(std::clamp(std::floor(min_v) - 1, 0.0, h));
  const int row_end = static_cast<int>(std::clamp(std::ceil(max_v) + 2, 0.0, h));
  std::int64_t valid = 0;
  for (int row = row_begin; row < row_end; ++row) {
    for (int col = col_begin; col < col_end; ++col) valid += depth.at(col, row) != 0;
  }
  return valid;
}

}  // namespace object_aligned_internal

namespace {

using object_aligned_internal::ValidPixelsInProjectedBox;

// Paths in messages relative to the dataset root when inside it (the leaderboard's summary
// names no server folder).
std::string Shown(const Dataset& dataset, const fs::path& path) {
  const fs::path relative = path.lexically_relative(dataset.root());
  if (!relative.empty() && *relative.begin() != "..") return relative.generic_string();
  return path.string();
}

bool Exists(const fs::path& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

// Whether some moved instance may reach the minimum share in a render (else no render needed).
bool SomeMovedObjectMayBeLargeEnough(const DepthImage& depth, const Intrinsics& k,
                                     const Pose& world_from_cam, const RescanAnnotation& rescan,
                                     const SequenceInstanceRenderer& renderer,
                                     double min_object_share) {
  std::int64_t valid = 0;
  for (const std::uint16_t d : depth.pixels) valid += d != 0;
  for (const RigidChange& change : rescan.rigid) {
    const auto it = renderer.InstanceBoxes().find(change.instance_rescan);
    if (it == renderer.InstanceBoxes().end()) continue;  // not in the mesh: never rendered
    const auto bound = ValidPixelsInProjectedBox(depth, k, world_from_cam, it->second);
    if (!bound || static_cast<double>(*bound) >= min_object_share * static_cast<double>(valid)) {
      return true;
    }
  }
  return false;
}

// The instance id of each depth pixel: the image itself at the depth map's size, else its
// nearest pixel (col * W_i / W_d, row * H_i / H_d).
InstanceImage AtDepthSize(InstanceImage image, int width, int height) {
  if (image.width == width && image.height == height) return image;
  InstanceImage out(width, height);
  for (int row = 0; row < height; ++row) {
    const int r = static_cast<int>(static_cast<long long>(row) * image.height / height);
    for (int col = 0; col < width; ++col) {
      out.at(col, row) =
          image.at(static_cast<int>(static_cast<long long>(col) * image.width / width), r);
    }
  }
  return out;
}

// Why the frames of `sequence` without instance image cannot be rendered; nullopt: they can.
std::optional<std::string> WhyNoRenderer(const Dataset& dataset, SequenceId sequence,
                                         const FrameId& missing, Intrinsics intrinsics,
                                         const ReadFrameDepth& read_depth,
                                         const ObjectAlignedOptions& options) {
  const std::string png = Shown(dataset, dataset.InstancesPath(missing));
  if (!options.instance_renderer) {
    // At the depth map's size: the very images the evaluation would render.
    DepthImage depth;
    if (read_depth(missing, &depth)) {
      intrinsics = IntrinsicsForDepth(intrinsics, depth.width, depth.height);
    }
    return "no instance image " + png + "; render them with `" +
           RenderInstancesCommand(dataset, sequence, intrinsics, options.ground_truth_file) + "`";
  }
  const fs::path labels = dataset.ModelDir(sequence) / "labels.ply";
  if (Exists(labels)) return std::nullopt;
  return "no instance images in " + Shown(dataset, dataset.InstancesPath(missing).parent_path()) +
         " and no " + Shown(dataset, labels) + " to render them from (" + sequence.ToString() + ")";
}

struct FrameOutcome {
  std::optional<ObjectAlignedFrame> detected;
  bool rendered = false;
  bool ruled_out = false;  // no moved object could reach the minimum share: not rendered
};

// The decision for one globally failed frame of a re-scan with moved instances.
Expected<FrameOutcome> DecideFrame(const Dataset& dataset, const PoseRecord& truth,
                                   const PoseRecord& prediction, double dcre,
                                   const Intrinsics& intrinsics, const RescanAnnotation& rescan,
                                   const SequenceInstanceRenderer* renderer,
                                   const ReadFrameDepth& read_depth,
                                   const ObjectAlignedOptions& options) {
  DepthImage depth;
  if (auto s = read_depth(truth.frame, &depth); !s) return s.error();
  FrameOutcome outcome;
  InstanceImage instances;
  const fs::path png = dataset.InstancesPath(truth.frame);
  if (Exists(png)) {
    auto read = ReadInstancePng(png);
    if (!read) return read.error();
    instances = AtDepthSize(std::move(*read), depth.width, depth.height);
  } else if (!renderer) {
    return Error{png.string() + ": the instance image has disappeared during the evaluation"};
  } else {
    const Intrinsics k = IntrinsicsForDepth(intrinsics, depth.width, depth.height);
    if (!SomeMovedObjectMayBeLargeEnough(depth, k, truth.world_from_cam, rescan, *renderer,
                                         options.min_object_share)) {
      outcome.ruled_out = true;
      return outcome;
    }
    instances = renderer->Render(k, truth.world_from_cam);
    outcome.rendered = true;
  }
  if (instances.pixels.size() != depth.pixels.size()) {
    return Error{truth.frame.ToString() + ": no instance image of the depth map's size (" +
                 std::to_string(instances.width) + " x " + std::to_string(instances.height) + ")"};
  }
  std::int64_t valid = 0;
  std::map<int, std::int64_t> pixels_of;
  for (std::size_t p = 0; p < depth.pixels.size(); ++p) {
    if (depth.pixels[p] == 0) continue;
    ++valid;
    if (instances.pixels[p] != 0) ++pixels_of[instances.pixels[p]];
  }
  if (valid == 0) return outcome;
  const DcreOptions dcre_options{options.behind_camera_counts_as_failure};
  for (const RigidChange& change : rescan.rigid) {
    const auto it = pixels_of.find(change.instance_rescan);
    if (it == pixels_of.end()) continue;
    const double share = static_cast<double>(it->second) / static_cast<double>(valid);
    if (share < options.min_object_share) continue;
    Image<std::uint8_t> mask(depth.width, depth.height, 0);
    for (std::size_t p = 0; p < mask.pixels.size(); ++p) {
      mask.pixels[p] = instances.pixels[p] == change.instance_rescan ? 1 : 0;
    }
    const Pose aligned = ObjectAlignedPose(truth.world_from_cam, change.rescan_from_reference);
    auto object_dcre =
        MaskedDcre(depth, mask, intrinsics, aligned, prediction.world_from_cam, dcre_options);
    if (!object_dcre) {
      return Error{truth.frame.ToString() + ", instance " + std::to_string(change.instance_rescan) +
                   ": " + object_dcre.message()};
    }
    if (!(*object_dcre < options.dcre_threshold)) continue;
    // Of several objects that fit, the one that fits best.
    if (!outcome.detected || *object_dcre < outcome.detected->object_dcre) {
      outcome.detected =
          ObjectAlignedFrame{truth.frame, change.instance_rescan, share, dcre, *object_dcre};
    }
  }
  return outcome;
}

}  // namespace

std::string RenderInstancesCommand(const Dataset& dataset, SequenceId sequence,
                                   const Intrinsics& intrinsics,
                                   const std::optional<fs::path>& ground_truth_file) {
  const fs::path models = fs::absolute(dataset.ModelDir(sequence));
  char k[192];
  std::snprintf(k, sizeof k, "%.17g,%.17g,%.17g,%.17g --width %d --height %d", intrinsics.fx,
                intrinsics.fy, intrinsics.cx, intrinsics.cy, intrinsics.width_px,
                intrinsics.height_px);
  std::string poses = " --sequence " + fs::absolute(dataset.SequenceDir(sequence)).string();
  std::string before;
  if (ground_truth_file) {  // a pose file of many sequences: this one's lines
    const std::string file = sequence.ToString() + ".poses.txt";
    before = "grep '^" + sequence.ToString() + "/' " + fs::absolute(*ground_truth_file).string() +
             " > " + file + " && ";
    poses = " --poses " + file;
  }
  return before + "rio10 render --mesh " + (models / "mesh.obj").string() + " --labels " +
         (models / "labels.ply").string() + poses + " --intrinsics " + k +
         " --what instances --semantics-names --out " +
         fs::absolute(dataset.root() / "semantics").string();
}

Pose ObjectAlignedPose(const Pose& world_from_cam, const Eigen::Matrix4d& rescan_from_reference) {
  Eigen::Isometry3d moved = Eigen::Isometry3d::Identity();
  moved.linear() = rescan_from_reference.topLeftCorner<3, 3>();
  moved.translation() = rescan_from_reference.topRightCorner<3, 1>();
  return Pose::FromMatrix((moved.inverse() * world_from_cam.WorldFromCam()).matrix());
}

Expected<ObjectAlignedResult> FindObjectAlignedFailures(
    const Dataset& dataset, const std::vector<PoseRecord>& truth,
    const std::vector<const PoseRecord*>& prediction_of, const std::vector<FrameScore>& scores,
    const std::map<SequenceId, Intrinsics>& intrinsics, const ReadFrameDepth& read_depth,
    const ObjectAlignedOptions& options) {
  ObjectAlignedResult result;
  result.frames = truth.size();
  std::map<int, ObjectAlignedScene> scenes;
  for (const PoseRecord& g : truth) {
    ObjectAlignedScene& scene = scenes[g.frame.sequence.scene];
    scene.scene = g.frame.sequence.scene;
    ++scene.frames;
  }
  auto finish = [&] {
    for (auto& [id, scene] : scenes) {
      result.per_scene.push_back(scene);
      if (scene.not_available && !result.not_available) {
        result.not_available = *scene.not_available;
      }
    }
    for (const ObjectAlignedScene& scene : result.per_scene) {
      if (!scene.not_available) result.count += scene.count;
    }
    return result;
  };
  if (!Exists(options.annotations)) {
    const std::string why = "no 3RScan.json (" + Shown(dataset, options.annotations) +
                            "): the moved objects are unknown";
    for (auto& [id, scene] : scenes) scene.not_available = why;
    return finish();
  }
  auto annotations = ReadObjectAnnotations(options.annotations);
  if (!annotations) return annotations.error();
  std::map<std::string, const RescanAnnotation*> rescan_of;
  for (const SceneAnnotation& scene : annotations->scenes) {
    for (const RescanAnnotation& rescan : scene.rescans) rescan_of[rescan.id] = &rescan;
  }

  // The globally failed predicted frames, by sequence (benchmark order).
  std::map<SequenceId, std::vector<std::size_t>> failed;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (prediction_of[i] && scores[i].predicted && !(scores[i].dcre < options.dcre_threshold)) {
      failed[truth[i].frame.sequence].push_back(i);
    }
  }
  std::size_t work = 0;
  for (const auto& [sequence, frames] : failed) {
    const auto it = rescan_of.find(sequence.ToString());
    if (it != rescan_of.end() && !it->second->rigid.empty()) work += frames.size();
  }
  Progress progress("object-aligned", work, options.quiet);
  for (const auto& entry : failed) {
    // Named references, not a structured binding: clang 14 (the fuzz build) cannot capture one.
    const SequenceId& sequence = entry.first;
    const auto& frames = entry.second;
    ObjectAlignedScene& scene = scenes[sequence.scene];
    const auto it = rescan_of.find(sequence.ToString());
    if (it == rescan_of.end()) {
      if (!scene.not_available) {  // the scene's first sequence names the reason
        scene.not_available = Shown(dataset, options.annotations) + " does not list the re-scan " +
                              sequence.ToString() + ": its moved objects are unknown";
      }
      continue;
    }
    const RescanAnnotation& rescan = *it->second;
    if (rescan.rigid.empty()) continue;  // nothing moved: no frame can fit a moved object
    result.candidates += frames.size();
    const bool every_image_on_disk = std::all_of(frames.begin(), frames.end(), [&](std::size_t i) {
      return Exists(dataset.InstancesPath(truth[i].frame));
    });
    std::unique_ptr<SequenceInstanceRenderer> renderer;
    if (!every_image_on_disk) {
      const std::size_t first_missing = *std::find_if(frames.begin(), frames.end(), [&](auto i) {
        return !Exists(dataset.InstancesPath(truth[i].frame));
      });
      auto why = WhyNoRenderer(dataset, sequence, truth[first_missing].frame,
                               intrinsics.at(sequence), read_depth, options);
      if (why) {
        progress.Advance(frames.size());
        if (!scene.not_available) scene.not_available = std::move(*why);
        continue;
      }
      auto made = options.instance_renderer(dataset, sequence);
      if (!made) return made.error();
      renderer = std::move(*made);
    }
    const Intrinsics& k = intrinsics.at(sequence);
    std::vector<std::optional<Expected<FrameOutcome>>> outcomes(frames.size());
    std::atomic<bool> stop{false};
    tbb::parallel_for(std::size_t{0}, frames.size(), [&](std::size_t n) {
      if (stop.load(std::memory_order_relaxed)) return;
      const std::size_t i = frames[n];
      outcomes[n] = DecideFrame(dataset, truth[i], *prediction_of[i], scores[i].dcre, k, rescan,
                                renderer.get(), read_depth, options);
      if (!*outcomes[n]) stop = true;
      progress.Advance();
    });
    for (const auto& outcome : outcomes) {
      if (!outcome) continue;
      if (!*outcome) return outcome->error();
      if ((*outcome)->ruled_out) {
        ++result.images_ruled_out;
      } else if ((*outcome)->rendered) {
        ++result.images_rendered;
      } else {
        ++result.images_read;
      }
      if ((*outcome)->detected) {
        result.detected.push_back(*(*outcome)->detected);
        ++scene.count;
      }
    }
  }
  progress.Finish();
  return finish();
}

}  // namespace rio10
