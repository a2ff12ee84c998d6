#include "eval/scoring/render_jobs.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <utility>

#include "eval/dataset/benchmark.h"
#include "eval/dataset/dataset.h"
#include "eval/formats/pose_file.h"
#include "eval/formats/pose_file_problems.h"
#include "metrics/base/progress.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

Expected<Intrinsics> OfficialIntrinsics(SequenceId sequence, int width_px, int height_px) {
  Expected<Intrinsics> k = Benchmark::Official().IntrinsicsOf(sequence);
  if (!k.ok()) return k.error();
  return k->ScaledTo(width_px, height_px);
}

// frame-NNNNNN.pose.txt files of `dir` by frame index.
Expected<std::vector<std::pair<int, fs::path>>> PoseMatrixFiles(const fs::path& dir) {
  std::error_code ec;
  std::vector<std::pair<int, fs::path>> files;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!name.ends_with(".pose.txt")) continue;
    if (std::optional<int> index = FrameIndexOfFileName(name)) {
      files.emplace_back(*index, entry.path());
    }
  }
  if (ec) return Error{dir.string() + ": cannot list: " + ec.message()};
  std::sort(files.begin(), files.end());
  if (files.empty()) return Error{dir.string() + ": no frame-NNNNNN.pose.txt files"};
  return files;
}

}  // namespace

std::optional<SequenceId> SequenceOfFolder(const fs::path& dir) {
  const fs::path normal = dir.lexically_normal();
  if (std::optional<SequenceId> id = ParseSequenceId(normal.filename().string())) return id;
  return ParseSequenceId(normal.parent_path().filename().string());
}

Expected<std::vector<FrameToRender>> FramesFromPoseFile(const RenderJob& job) {
  const std::string path = job.poses_path.string();
  Expected<PoseFile> file = ReadPoseFile(path);
  if (!file.ok()) return file.error();
  file->name = path;
  std::fputs(FormatPoseFileProblems(*file).c_str(), stderr);
  if (!file->usable()) {
    return Error{path + ": " + std::to_string(file->error_count()) + " error(s), " +
                 std::to_string(file->records.size()) + " usable poses: nothing rendered"};
  }
  if (!file->non_finite.empty()) {
    std::fprintf(stderr, "rio10 render: %s: %zu frames with NaN/Inf poses skipped\n", path.c_str(),
                 file->non_finite.size());
  }
  std::vector<FrameToRender> frames;
  for (const PoseRecord& r : file->records) {
    FrameToRender frame{r.frame.ToString(), {}, r.world_from_cam};
    if (job.intrinsics) {
      frame.intrinsics = *job.intrinsics;
    } else {
      Expected<Intrinsics> k = OfficialIntrinsics(job.sequence ? *job.sequence : r.frame.sequence,
                                                  job.width_px, job.height_px);
      if (!k.ok()) {
        return Error{path + ":" + std::to_string(r.line) + ": " + k.message() +
                     " (pass --intrinsics)"};
      }
      frame.intrinsics = *k;
    }
    frames.push_back(std::move(frame));
  }
  return frames;
}

Expected<std::vector<FrameToRender>> FramesFromSequenceFolder(const RenderJob& job) {
  const fs::path& dir = job.sequence_dir;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Error{dir.string() + ": not a folder"};
  const std::optional<SequenceId> sequence = job.sequence ? job.sequence : SequenceOfFolder(dir);
  if (!job.intrinsics && !sequence) {
    return Error{dir.string() + " is not named seqXX_YY: pass --sequence-id or --intrinsics"};
  }
  Expected<std::vector<std::pair<int, fs::path>>> pose_files = PoseMatrixFiles(dir);
  if (!pose_files.ok()) return pose_files.error();
  Intrinsics k;
  if (job.intrinsics) {
    k = *job.intrinsics;
  } else {
    Expected<Intrinsics> official = OfficialIntrinsics(*sequence, job.width_px, job.height_px);
    if (!official.ok()) return Error{official.message() + " (pass --intrinsics)"};
    k = *official;
  }
  std::vector<FrameToRender> frames;
  for (const auto& [index, path] : *pose_files) {
    Expected<Pose> pose = ReadPoseMatrixFile(path);
    if (!pose.ok()) return pose.error();
    const std::string name =
        sequence ? FrameId{*sequence, index}.ToString() : FrameId{{}, index}.FileStem();
    frames.push_back(FrameToRender{name, k, *pose});
  }
  return frames;
}

Expected<RenderScene> LoadLabelledScene(const RenderJob& job) {
  Expected<Mesh> mesh = ReadMesh(job.mesh_path, job.label_names);
  if (!mesh.ok()) return mesh.error();
  if (!job.labels_path.empty()) {
    Expected<VertexLabels> labels = ReadPlyLabels(job.labels_path, job.label_names);
    if (!labels.ok()) return labels.error();
    Expected<std::size_t> unmatched = AttachLabels(*mesh, *labels, job.max_label_distance_m);
    if (!unmatched.ok()) return Error{job.labels_path.string() + ": " + unmatched.message()};
    if (*unmatched > 0) {
      std::fprintf(stderr,
                   "rio10 render: %zu of %zu mesh vertices are farther than %g m from every "
                   "vertex of %s: they get id 0\n",
                   *unmatched, mesh->vertices.size(), job.max_label_distance_m,
                   job.labels_path.c_str());
    }
  }
  if ((job.outputs.instances || job.outputs.visibility) && mesh->vertex_instance_ids.empty() &&
      mesh->labels_mesh == nullptr) {
    std::fprintf(stderr,
                 "rio10 render: %s has no instance ids (pass --labels labels.ply): instance "
                 "images are all 0 and visibility tables empty\n",
                 job.mesh_path.c_str());
  }
  Expected<RenderScene> scene = RenderScene::Create(std::move(mesh.value()));
  if (!scene.ok()) return Error{job.mesh_path.string() + ": " + scene.message()};
  return scene;
}

Expected<RenderJobReport> RunRenderJob(const RenderJob& job) {
  Expected<std::vector<FrameToRender>> frames =
      job.poses_path.empty() ? FramesFromSequenceFolder(job) : FramesFromPoseFile(job);
  if (!frames.ok()) return frames.error();
  const auto start = std::chrono::steady_clock::now();
  Expected<RenderScene> scene = LoadLabelledScene(job);
  if (!scene.ok()) return scene.error();
  RenderJobReport report;
  report.triangles = scene->mesh().triangles.size();
  Progress progress("render", frames->size(), job.quiet);
  Expected<RenderJobSummary> summary = RenderFramesToFolder(
      *scene, *frames, job.outputs, job.options, job.out_dir, [&progress] { progress.Advance(); });
  progress.Finish();
  if (!summary.ok()) return summary.error();
  report.summary = *summary;
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace rio10
