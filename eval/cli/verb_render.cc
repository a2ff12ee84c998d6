// `rio10 render`: depth, colour, instance and visibility views of a scan mesh for a list of
// poses (SPEC section 6; render/render_frames.h names the outputs).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "eval/cli/verbs.h"
#include "eval/dataset/benchmark.h"
#include "eval/dataset/dataset.h"
#include "eval/formats/frame_id.h"
#include "eval/formats/pose_file.h"
#include "eval/formats/pose_file_problems.h"
#include "metrics/base/progress.h"
#include "render/mesh_io.h"
#include "render/render_frames.h"
#include "render/render_scene.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

std::optional<Intrinsics> ParseIntrinsicsOption(const std::string& text, int width_px,
                                                int height_px) {
  double v[4];
  std::size_t pos = 0;
  for (int i = 0; i < 4; ++i) {
    std::size_t used = 0;
    try {
      v[i] = std::stod(text.substr(pos), &used);
    } catch (const std::exception&) {
      return std::nullopt;
    }
    pos += used;
    if (i < 3) {
      if (pos >= text.size() || text[pos] != ',') return std::nullopt;
      ++pos;
    }
  }
  if (pos != text.size() || !(v[0] > 0) || !(v[1] > 0)) return std::nullopt;
  return Intrinsics{v[0], v[1], v[2], v[3], width_px, height_px};
}

}  // namespace

int RunRender(int argc, char** argv) {
  CLI::App app{
      "Render depth (16-bit PNG, mm), colour, instance/class ids and per-instance visibility "
      "of a scan mesh for the poses of a pose file or a sequence folder (SPEC section 6). "
      "Output: OUT/<frame id>.rendered.{depth.png,color.jpg,instances.png,classes.png,"
      "visibility.txt}.",
      "rio10 render"};
  std::string mesh_path, labels_path, poses_path, sequence_dir, intrinsics_text, sequence_text;
  std::string out_dir, what = "depth", color_format = "jpg";
  PlyLabelNames label_names;
  int width_px = kRio10ImageWidthPx, height_px = kRio10ImageHeightPx;
  double near_m = 0.1, far_m = 10.0, max_label_distance_m = 0.02;
  bool quiet = false;
  app.add_option("--mesh", mesh_path, "mesh.obj (with its MTL and texture) or a .ply")->required();
  app.add_option("--labels", labels_path,
                 "labels.ply whose per-vertex ids are transferred to the mesh by nearest vertex");
  app.add_option("--instance-property", label_names.instance,
                 "labels.ply vertex property holding the instance id")
      ->capture_default_str();
  app.add_option("--class-property", label_names.class_id,
                 "labels.ply vertex property holding the class id (globalId, NYU40, Eigen13, "
                 "RIO27)")
      ->capture_default_str();
  app.add_option("--max-label-distance", max_label_distance_m,
                 "metres: mesh vertices farther from every labels.ply vertex get id 0")
      ->capture_default_str();
  auto* poses_opt = app.add_option("--poses", poses_path,
                                   "pose file (frame_id qw qx qy qz tx ty tz, camera-to-world)");
  auto* sequence_opt =
      app.add_option("--sequence", sequence_dir,
                     "sequence folder with frame-NNNNNN.pose.txt files (4x4 matrices)");
  poses_opt->excludes(sequence_opt);
  app.add_option("--intrinsics", intrinsics_text,
                 "fx,fy,cx,cy in pixels for the --width x --height image");
  app.add_option(
      "--sequence-id", sequence_text,
      "seqXX_YY: official intrinsics of that sequence (scaled to --width); also names the "
      "frames of --sequence. Without --intrinsics and --sequence-id each pose-file frame uses "
      "its own sequence's official intrinsics");
  app.add_option("--width", width_px, "image width in pixels")->capture_default_str();
  app.add_option("--height", height_px, "image height in pixels")->capture_default_str();
  app.add_option("--out", out_dir, "output folder (created)")->required();
  app.add_option("--what", what, "comma-separated outputs: depth,color,instances,visibility")
      ->capture_default_str();
  app.add_option("--color-format", color_format, "jpg or png")->capture_default_str();
  app.add_option("--near", near_m, "metres: closer surfaces are ignored")->capture_default_str();
  app.add_option("--far", far_m, "metres: farther surfaces are no surface (depth 0)")
      ->capture_default_str();
  app.add_flag("--quiet", quiet, "no progress line");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  auto usage_error = [](const std::string& message) {
    std::fprintf(stderr, "rio10 render: %s\n", message.c_str());
    return 2;
  };
  auto input_error = [](const std::string& message) {
    std::fprintf(stderr, "rio10 render: %s\n", message.c_str());
    return 1;
  };
  if (poses_path.empty() == sequence_dir.empty()) {
    return usage_error("give exactly one of --poses FILE and --sequence DIR");
  }
  if (!intrinsics_text.empty() && !sequence_text.empty()) {
    return usage_error("give --intrinsics or --sequence-id, not both");
  }
  if (width_px <= 0 || height_px <= 0 || width_px > 16384 || height_px > 16384) {
    return usage_error("--width and --height must be in 1..16384");
  }
  if (!(near_m >= 0) || !(far_m > near_m)) return usage_error("need 0 <= --near < --far");
  Expected<RenderOutputs> outputs = ParseRenderOutputs(what);
  if (!outputs.ok()) return usage_error("--what: " + outputs.message());
  if (color_format != "jpg" && color_format != "png") {
    return usage_error("--color-format must be jpg or png, not '" + color_format + "'");
  }
  outputs->color_extension = "." + color_format;

  std::optional<Intrinsics> fixed_intrinsics;
  std::optional<SequenceId> sequence;
  if (!intrinsics_text.empty()) {
    fixed_intrinsics = ParseIntrinsicsOption(intrinsics_text, width_px, height_px);
    if (!fixed_intrinsics) {
      return usage_error("--intrinsics: expected fx,fy,cx,cy (fx, fy > 0), got '" +
                         intrinsics_text + "'");
    }
  }
  if (!sequence_text.empty()) {
    std::string why;
    sequence = ParseSequenceId(sequence_text, &why);
    if (!sequence) return usage_error("--sequence-id '" + sequence_text + "': " + why);
  }
  auto official_intrinsics = [&](SequenceId id) -> Expected<Intrinsics> {
    Expected<Intrinsics> k = Benchmark::Official().IntrinsicsOf(id);
    if (!k.ok()) return k.error();
    return k->ScaledTo(width_px, height_px);
  };

  // Frames and poses.
  std::vector<FrameToRender> frames;
  if (!poses_path.empty()) {
    Expected<PoseFile> file = ReadPoseFile(poses_path);
    if (!file.ok()) return input_error(file.message());
    file->name = poses_path;
    std::fputs(FormatPoseFileProblems(*file).c_str(), stderr);
    if (!file->usable()) {
      return input_error(poses_path + ": " + std::to_string(file->error_count()) + " error(s), " +
                         std::to_string(file->records.size()) + " usable poses: nothing rendered");
    }
    if (!file->non_finite.empty()) {
      std::fprintf(stderr, "rio10 render: %s: %zu frames with NaN/Inf poses skipped\n",
                   poses_path.c_str(), file->non_finite.size());
    }
    for (const PoseRecord& r : file->records) {
      FrameToRender job;
      job.name = r.frame.ToString();
      job.world_from_cam = r.world_from_cam;
      if (fixed_intrinsics) {
        job.intrinsics = *fixed_intrinsics;
      } else {
        Expected<Intrinsics> k = official_intrinsics(sequence ? *sequence : r.frame.sequence);
        if (!k.ok()) {
          return input_error(poses_path + ":" + std::to_string(r.line) + ": " + k.message() +
                             " (pass --intrinsics)");
        }
        job.intrinsics = *k;
      }
      frames.push_back(std::move(job));
    }
  } else {
    std::error_code ec;
    if (!fs::is_directory(sequence_dir, ec)) {
      return input_error(sequence_dir + ": not a folder");
    }
    if (!sequence) {
      sequence = ParseSequenceId(fs::path(sequence_dir).lexically_normal().filename().string());
      if (!sequence) {
        sequence = ParseSequenceId(
            fs::path(sequence_dir).lexically_normal().parent_path().filename().string());
      }
    }
    if (!fixed_intrinsics && !sequence) {
      return usage_error(sequence_dir +
                         " is not named seqXX_YY: pass --sequence-id or --intrinsics");
    }
    std::vector<std::pair<int, fs::path>> pose_files;
    for (const auto& entry : fs::directory_iterator(sequence_dir, ec)) {
      const std::string name = entry.path().filename().string();
      if (!name.ends_with(".pose.txt")) continue;
      if (std::optional<int> index = FrameIndexOfFileName(name)) {
        pose_files.emplace_back(*index, entry.path());
      }
    }
    if (ec) return input_error(sequence_dir + ": cannot list: " + ec.message());
    std::sort(pose_files.begin(), pose_files.end());
    if (pose_files.empty()) return input_error(sequence_dir + ": no frame-NNNNNN.pose.txt files");
    Intrinsics k;
    if (fixed_intrinsics) {
      k = *fixed_intrinsics;
    } else {
      Expected<Intrinsics> official = official_intrinsics(*sequence);
      if (!official.ok()) return input_error(official.message() + " (pass --intrinsics)");
      k = *official;
    }
    for (const auto& [index, path] : pose_files) {
      Expected<Pose> pose = ReadPoseMatrixFile(path);
      if (!pose.ok()) return input_error(pose.message());
      FrameToRender job;
      job.name = sequence ? FrameId{*sequence, index}.ToString() : FrameId{{}, index}.FileStem();
      job.intrinsics = k;
      job.world_from_cam = *pose;
      frames.push_back(std::move(job));
    }
  }

  // Mesh (and labels).
  const auto start = std::chrono::steady_clock::now();
  Expected<Mesh> mesh = ReadMesh(mesh_path, label_names);
  if (!mesh.ok()) return input_error(mesh.message());
  if (!labels_path.empty()) {
    Expected<VertexLabels> labels = ReadPlyLabels(labels_path, label_names);
    if (!labels.ok()) return input_error(labels.message());
    Expected<std::size_t> unmatched = AttachLabels(*mesh, *labels, max_label_distance_m);
    if (!unmatched.ok()) return input_error(labels_path + ": " + unmatched.message());
    if (*unmatched > 0) {
      std::fprintf(stderr,
                   "rio10 render: %zu of %zu mesh vertices are farther than %g m from every "
                   "vertex of %s: they get id 0\n",
                   *unmatched, mesh->vertices.size(), max_label_distance_m, labels_path.c_str());
    }
  }
  if ((outputs->instances || outputs->visibility) && mesh->vertex_instance_ids.empty()) {
    std::fprintf(stderr,
                 "rio10 render: %s has no instance ids (pass --labels labels.ply): instance "
                 "images are all 0 and visibility tables empty\n",
                 mesh_path.c_str());
  }
  const std::size_t triangles = mesh->triangles.size();
  Expected<RenderScene> scene = RenderScene::Create(std::move(mesh.value()));
  if (!scene.ok()) return input_error(mesh_path + ": " + scene.message());

  RenderOptions options;
  options.near_m = near_m;
  options.far_m = far_m;
  Progress progress("render", frames.size(), quiet);
  Expected<RenderJobSummary> summary = RenderFramesToFolder(
      *scene, frames, *outputs, options, out_dir, [&progress] { progress.Advance(); });
  progress.Finish();
  if (!summary.ok()) return input_error(summary.message());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!quiet) {
    std::printf("rendered %zu frames (%zu files) of %s (%zu triangles) to %s in %.1f s\n",
                summary->frames, summary->files, mesh_path.c_str(), triangles, out_dir.c_str(),
                seconds);
  }
  return 0;
}

}  // namespace rio10
