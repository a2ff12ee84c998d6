#include "eval/synth/synth_dataset.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "eval/dataset/benchmark.h"
#include "eval/dataset/dataset.h"
#include "eval/formats/frame_id.h"
#include "eval/formats/pose_file.h"
#include "eval/synth/synth_annotations.h"
#include "eval/synth/synth_rescan.h"
#include "eval/synth/synth_room.h"
#include "eval/synth/synth_trajectory.h"
#include "metrics/base/file_io.h"
#include "metrics/base/progress.h"
#include "render/image_writers.h"
#include "render/mesh_io.h"
#include "render/render_scene.h"

namespace rio10 {
namespace fs = std::filesystem;
namespace {

constexpr const char* kMarkerFile = "synth.json";

Split SplitOfScan(int scan) {
  return scan == 1 ? Split::kTrain : (scan == 2 ? Split::kVal : Split::kTest);
}

// Lighting gain and motion blur on the rendered colour. The blur is a normalised line kernel
// (OpenCV filter2D); its length scales with the image width (SynthFrame gives it at 540 px).
ColorImage FinishColor(const ColorImage& rendered, const SynthScan& scan, const SynthFrame& frame) {
  ColorImage out = rendered;
  for (Rgb8& p : out.pixels) {
    p.r = static_cast<std::uint8_t>(std::clamp(std::lround(p.r * scan.color_gain[0]), 0L, 255L));
    p.g = static_cast<std::uint8_t>(std::clamp(std::lround(p.g * scan.color_gain[1]), 0L, 255L));
    p.b = static_cast<std::uint8_t>(std::clamp(std::lround(p.b * scan.color_gain[2]), 0L, 255L));
  }
  const double length_px =
      frame.blur_length_px * out.width / static_cast<double>(kRio10ImageWidthPx);
  if (length_px < 1.5) return out;
  const int size = 2 * static_cast<int>(std::ceil(length_px / 2)) + 1;
  cv::Mat kernel = cv::Mat::zeros(size, size, CV_32F);
  const double c = (size - 1) / 2.0;
  const double dx = std::cos(frame.blur_angle_rad) * length_px / 2;
  const double dy = std::sin(frame.blur_angle_rad) * length_px / 2;
  cv::line(kernel,
           cv::Point(static_cast<int>(std::lround(c - dx)), static_cast<int>(std::lround(c - dy))),
           cv::Point(static_cast<int>(std::lround(c + dx)), static_cast<int>(std::lround(c + dy))),
           cv::Scalar(1.0), 1, cv::LINE_8);
  kernel /= cv::sum(kernel)[0];
  cv::Mat image(out.height, out.width, CV_8UC3, out.pixels.data());
  cv::Mat blurred;
  cv::filter2D(image, blurred, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  blurred.copyTo(image);
  return out;
}

std::string Fixed(double v, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, v);
  return buffer;
}

Status WriteJson(const fs::path& path, const nlohmann::json& json) {
  return WriteFileAtomically(path, json.dump(2) + "\n");
}

// Refuses to write into a folder that holds anything but an earlier synthetic world.
Status PrepareRoot(const SynthOptions& options) {
  std::error_code ec;
  if (fs::exists(options.root, ec) && !fs::is_directory(options.root, ec)) {
    return Error{options.root.string() + ": exists and is not a folder"};
  }
  if (!fs::exists(options.root, ec) || fs::is_empty(options.root, ec)) {
    fs::create_directories(options.root, ec);
    if (ec) return Error{options.root.string() + ": cannot create folder: " + ec.message()};
    return OkStatus();
  }
  if (!fs::exists(options.root / kMarkerFile, ec)) {
    return Error{options.root.string() + ": folder is not empty and holds no " + kMarkerFile +
                 " (not a synthetic world); choose an empty or new folder"};
  }
  if (!options.overwrite) {
    return Error{options.root.string() +
                 ": holds a synthetic world already; pass --force to replace it"};
  }
  for (const auto& entry : fs::directory_iterator(options.root, ec)) {
    const std::string name = entry.path().filename().string();
    const bool ours = name == "semantics" || name == "models" ||
                      (name.size() == 5 && name.starts_with("seq")) || name == "metadata.json" ||
                      name == "intrinsics.txt" || name == "3RScan.json" || name == "objects.json" ||
                      name == "relationships.json" || name == kMarkerFile;
    if (ours) fs::remove_all(entry.path(), ec);
    if (ec) return Error{entry.path().string() + ": cannot remove: " + ec.message()};
  }
  return OkStatus();
}

nlohmann::json OptionsJson(const SynthOptions& o, bool complete) {
  return {{"generator", "rio10 synth"},
          {"scenes", o.scenes},
          {"rescans", o.rescans},
          {"frames", o.frames},
          {"seed", o.seed},
          {"width", o.width_px},
          {"height", o.height_px},
          {"jpeg_quality", o.jpeg_quality},
          {"complete", complete}};
}

// Models: textured OBJ and labels.ply with the RIO10 properties.
Status WriteScanModel(const Mesh& mesh, const std::map<int, std::string>& label_of,
                      const fs::path& model_dir) {
  if (Status s = WriteObj(mesh, model_dir, "mesh"); !s) return s;
  PlyWriteOptions ply;
  std::vector<std::uint16_t>& nyu40 = ply.extra_labels["NYU40"];
  std::vector<std::uint16_t>& eigen13 = ply.extra_labels["Eigen13"];
  std::vector<std::uint16_t>& rio27 = ply.extra_labels["RIO27"];
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const auto label = label_of.find(mesh.vertex_instance_ids[v]);
    nyu40.push_back(mesh.vertex_class_ids[v]);
    eigen13.push_back(static_cast<std::uint16_t>(Eigen13OfNyu40(mesh.vertex_class_ids[v])));
    rio27.push_back(static_cast<std::uint16_t>(
        Rio27OfLabel(label == label_of.end() ? std::string() : label->second)));
  }
  return WritePly(mesh, model_dir / "labels.ply", ply);
}

// instances.txt: the instances present in this scan.
Status WriteInstancesTxt(const SynthRoom& room, const SynthScan& state,
                         const fs::path& semantics_dir) {
  std::string instances_txt;
  for (std::size_t i = 0; i < room.objects.size(); ++i) {
    if (state.objects[i].present) {
      instances_txt +=
          std::to_string(room.objects[i].instance_id) + " " + room.objects[i].label + "\n";
    }
  }
  return WriteFileAtomically(semantics_dir / "instances.txt", instances_txt);
}

// Where and how one scan's frames are written.
struct ScanFrameOutput {
  SequenceId sequence;
  fs::path sequence_dir, semantics_dir;
  bool public_poses = true;  // pose.txt and instances.png (not for test scans)
};

// Frames, rendered in parallel; the first error wins. The instance images are the label rule
// of render/mesh_io.h AttachLabels on the surface written as both mesh.obj and labels.ply.
Status WriteScanFrames(const RenderScene& render_scene, const SynthScan& state,
                       const std::vector<SynthFrame>& trajectory, const ScanFrameOutput& out,
                       const Intrinsics& camera, int jpeg_quality, Progress& progress) {
  std::vector<std::string> errors(trajectory.size());
  RenderOptions render_options;
  render_options.color = true;
  render_options.instances = out.public_poses;
  render_options.far_m = 20.0;
  tbb::parallel_for(std::size_t{0}, trajectory.size(), [&](std::size_t k) {
    const FrameId frame{out.sequence, static_cast<int>(k)};
    const SynthFrame& f = trajectory[k];
    const RenderedFrame rendered = render_scene.Render(camera, f.world_from_cam, render_options);
    const std::string stem = frame.FileStem();
    Status s = WriteColorImage(out.sequence_dir / (stem + ".color.jpg"),
                               FinishColor(rendered.color, state, f), jpeg_quality);
    if (s) s = WritePng16(out.sequence_dir / (stem + ".rendered.depth.png"), rendered.depth_mm);
    if (s && out.public_poses)
      s = WritePoseMatrixFile(out.sequence_dir / (stem + ".pose.txt"), f.world_from_cam);
    if (s && out.public_poses)
      s = WritePng16(out.semantics_dir / (stem + ".instances.png"), rendered.instance_ids);
    if (!s) errors[k] = s.message();
    progress.Advance();
  });
  for (const std::string& e : errors) {
    if (!e.empty()) return Error{e};
  }
  return OkStatus();
}

// The files written once for the whole dataset, gathered scan by scan.
struct DatasetWideFiles {
  std::vector<SynthSceneScans> annotations;
  nlohmann::json metadata = nlohmann::json::array();
  std::string intrinsics_txt;
  std::vector<PoseRecord> val_gt, test_gt;
};

struct GeneratedScan {
  SynthScan state;
  std::vector<SynthFrame> trajectory;
};

// One scan of a room: its state and path, the model, instances.txt and every frame.
Expected<GeneratedScan> GenerateScan(const SynthOptions& options, const SynthRoom& room,
                                     const std::map<int, std::string>& label_of,
                                     SequenceId sequence, Progress& progress) {
  const int scan = sequence.scan;
  GeneratedScan out{MakeSynthScan(room, scan, options.seed),
                    MakeSynthTrajectory(room, scan, options.frames, options.seed)};
  const Mesh mesh = BuildScanMesh(room, out.state);
  auto render_scene = RenderScene::Create(mesh);
  if (!render_scene) return Error{sequence.ToString() + ": " + render_scene.message()};
  const fs::path model_dir = options.root / "models" / sequence.ToString();
  if (Status s = WriteScanModel(mesh, label_of, model_dir); !s) return s.error();
  ScanFrameOutput frames;
  frames.sequence = sequence;
  frames.semantics_dir = options.root / "semantics" / sequence.ToString();
  if (Status s = WriteInstancesTxt(room, out.state, frames.semantics_dir); !s) return s.error();
  frames.sequence_dir =
      options.root / ("seq" + sequence.ToString().substr(3, 2)) / sequence.ToString();
  frames.public_poses = SplitOfScan(scan) != Split::kTest;
  const Intrinsics camera = SynthIntrinsics().ScaledTo(options.width_px, options.height_px);
  if (Status s = WriteScanFrames(*render_scene, out.state, out.trajectory, frames, camera,
                                 options.jpeg_quality, progress);
      !s) {
    return s.error();
  }
  return out;
}

// Adds a written scan to the ground truth, intrinsics.txt and the scene's split entry.
void RecordScan(SequenceId sequence, const std::vector<SynthFrame>& trajectory,
                nlohmann::json& scene_split, DatasetWideFiles& files) {
  const Split split_kind = SplitOfScan(sequence.scan);
  for (std::size_t k = 0; k < trajectory.size(); ++k) {
    PoseRecord r;
    r.frame = FrameId{sequence, static_cast<int>(k)};
    r.world_from_cam = trajectory[k].world_from_cam;
    if (split_kind == Split::kVal) files.val_gt.push_back(r);
    if (split_kind == Split::kTest) files.test_gt.push_back(r);
  }
  const Intrinsics full = SynthIntrinsics();
  files.intrinsics_txt += sequence.ToString() + " " + Fixed(full.fx, 3) + " " + Fixed(full.fy, 3) +
                          " " + Fixed(full.cx, 3) + " " + Fixed(full.cy, 3) + "\n";
  if (split_kind == Split::kTrain) scene_split["train"] = sequence.ToString();
  if (split_kind == Split::kVal) scene_split["val"] = sequence.ToString();
  if (split_kind == Split::kTest) scene_split["test"].push_back(sequence.ToString());
}

Status WriteDatasetWideFiles(const SynthOptions& options, const DatasetWideFiles& files,
                             const fs::path& hidden_gt_dir) {
  for (const auto& [name, json] :
       {std::pair<const char*, nlohmann::json>{"metadata.json", files.metadata},
        {"3RScan.json", Make3RScanJson(files.annotations)},
        {"objects.json", MakeObjectsJson(files.annotations)},
        {"relationships.json", MakeRelationshipsJson(files.annotations)}}) {
    if (Status s = WriteJson(options.root / name, json); !s) return s;
  }
  if (Status s = WriteFileAtomically(options.root / "intrinsics.txt", files.intrinsics_txt); !s)
    return s;
  if (Status s = WritePoseFile(hidden_gt_dir / "test_gt.txt", files.test_gt); !s) return s;
  return WritePoseFile(hidden_gt_dir / "val_gt.txt", files.val_gt);
}

}  // namespace

Status SynthOptions::Check() const {
  if (root.empty()) return Error{"synth: no output folder given"};
  if (scenes < 1 || scenes > 99)
    return Error{"synth: --scenes " + std::to_string(scenes) + " not in 1..99"};
  if (rescans < 2 || rescans > 98) {
    return Error{"synth: --rescans " + std::to_string(rescans) +
                 " not in 2..98 (one validation scan and at least one test scan)"};
  }
  if (frames < 1 || frames > 100000)
    return Error{"synth: --frames " + std::to_string(frames) + " not in 1..100000"};
  if (width_px < 16 || width_px > 4096 || height_px < 16 || height_px > 4096) {
    return Error{"synth: image size " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                 " not in 16..4096"};
  }
  if (jpeg_quality < 1 || jpeg_quality > 100) return Error{"synth: JPEG quality not in 1..100"};
  return OkStatus();
}

Intrinsics SynthIntrinsics() {
  return Intrinsics{756.0, 756.0, 270.0, 492.0, kRio10ImageWidthPx, kRio10ImageHeightPx};
}

fs::path SynthHiddenGtDir(const SynthOptions& options) {
  if (!options.hidden_gt_dir.empty()) return options.hidden_gt_dir;
  fs::path root = options.root;
  if (root.filename().empty()) root = root.parent_path();  // "out/" -> "out"
  return root.parent_path() / (root.filename().string() + ".hidden");
}

Expected<SynthSummary> GenerateSynthDataset(const SynthOptions& options) {
  if (Status s = options.Check(); !s) return s.error();
  if (Status s = PrepareRoot(options); !s) return s.error();
  if (Status s = WriteJson(options.root / kMarkerFile, OptionsJson(options, false)); !s)
    return s.error();

  const int scans_per_scene = options.rescans + 1;
  const std::size_t total_frames = static_cast<std::size_t>(options.scenes) * scans_per_scene *
                                   static_cast<std::size_t>(options.frames);
  Progress progress("synth", total_frames, options.quiet);

  std::vector<SynthRoom> rooms;  // SynthSceneScans point into it: reserved, never reallocated
  rooms.reserve(static_cast<std::size_t>(options.scenes));
  DatasetWideFiles files;
  SynthSummary summary;
  summary.hidden_gt_dir = SynthHiddenGtDir(options);

  for (int scene = 1; scene <= options.scenes; ++scene) {
    rooms.push_back(MakeSynthRoom(scene, options.seed));
    const SynthRoom& room = rooms.back();
    SynthSceneScans record;
    record.room = &room;
    nlohmann::json split{{"test", nlohmann::json::array()}};
    std::map<int, std::string> label_of;
    for (const SynthObject& o : room.objects) label_of[o.instance_id] = o.label;

    for (int scan = 1; scan <= scans_per_scene; ++scan) {
      const SequenceId sequence{scene, scan};
      auto generated = GenerateScan(options, room, label_of, sequence, progress);
      if (!generated) return generated.error();
      RecordScan(sequence, generated->trajectory, split, files);
      summary.frames += generated->trajectory.size();
      ++summary.sequences;
      record.scans.push_back(std::move(generated->state));
      record.sequences.push_back(sequence);
      record.splits.push_back(SplitOfScan(scan));
    }
    files.metadata.push_back(
        {{"train", split["train"]}, {"val", split["val"]}, {"test", split["test"]}});
    files.annotations.push_back(std::move(record));
  }
  progress.Finish();

  if (Status s = WriteDatasetWideFiles(options, files, summary.hidden_gt_dir); !s) return s.error();
  if (Status s = WriteJson(options.root / kMarkerFile, OptionsJson(options, true)); !s)
    return s.error();
  return summary;
}

}  // namespace rio10
