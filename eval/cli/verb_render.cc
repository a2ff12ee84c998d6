// `rio10 render`: depth, colour, instance and visibility views of a scan mesh for a list of
// poses (docs/FORMATS.md#meshes-and-rendered-views; render/render_frames.h names the outputs).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "eval/cli/verbs.h"
#include "eval/cli_grammar/cli_grammar.h"
#include "eval/scoring/render_jobs.h"
#include "render/mesh_io.h"

namespace rio10 {
namespace {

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

// The options as typed; RenderJob gets them once they are checked.
struct RenderArguments {
  std::string intrinsics_text, sequence_text, what = "depth", color_format = "jpg";
  bool semantics_names = false;
  std::string poses_path, sequence_dir;
};

void AddRenderOptions(CLI::App& app, RenderJob& job, RenderArguments& args) {
  app.add_option("--mesh", job.mesh_path, "mesh.obj (with its MTL and texture) or a .ply")
      ->required();
  app.add_option("--labels", job.labels_path,
                 "labels.ply: instance and class ids are rendered from its own triangles (the "
                 "corner with the largest barycentric weight); a labels.ply without faces gives "
                 "each mesh vertex the ids of the nearest labels vertex (ties: smallest index)");
  app.add_option("--instance-property", job.label_names.instance,
                 "labels.ply vertex property holding the instance id")
      ->capture_default_str();
  app.add_option("--class-property", job.label_names.class_id,
                 "labels.ply vertex property holding the class id (globalId, NYU40, Eigen13, "
                 "RIO27)")
      ->capture_default_str();
  app.add_option("--max-label-distance", job.max_label_distance_m,
                 "metres, for a labels.ply without faces: mesh vertices farther from every "
                 "labels.ply vertex get id 0")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  auto* poses_opt = app.add_option("--poses", args.poses_path,
                                   "pose file (frame_id qw qx qy qz tx ty tz, camera-to-world)");
  auto* sequence_opt =
      app.add_option("--sequence", args.sequence_dir,
                     "sequence folder with frame-NNNNNN.pose.txt files (4x4 matrices)");
  poses_opt->excludes(sequence_opt);
  app.add_option("--intrinsics", args.intrinsics_text,
                 "fx,fy,cx,cy in pixels for the --width x --height image");
  app.add_option(
      "--sequence-id", args.sequence_text,
      "seqXX_YY: official intrinsics of that sequence (scaled to --width); also names the "
      "frames of --sequence. Without --intrinsics and --sequence-id each pose-file frame uses "
      "its own sequence's official intrinsics");
  app.add_option("--width", job.width_px, "image width in pixels")
      ->check(CLI::Range(1, 16384))
      ->capture_default_str();
  app.add_option("--height", job.height_px, "image height in pixels")
      ->check(CLI::Range(1, 16384))
      ->capture_default_str();
  app.add_option("--out", job.out_dir, "output folder (created)")->required();
  app.add_option("--what", args.what, "comma-separated outputs: depth,color,instances,visibility")
      ->capture_default_str();
  app.add_flag("--semantics-names", args.semantics_names,
               "instance images as OUT/<frame id>.instances.png, no classes image: with --out "
               "ROOT/semantics and --sequence ROOT/seqXX/seqXX_YY, the images `rio10 eval` reads "
               "for the object-aligned failures");
  app.add_option("--color-format", args.color_format, "colour image format")
      ->check(CLI::IsMember({"jpg", "png"}))
      ->capture_default_str();
  app.add_option("--near", job.options.near_m, "metres: closer surfaces are ignored")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--far", job.options.far_m, "metres: farther surfaces are no surface (depth 0)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cli::AddQuiet(app, job.quiet);
}

// Checks the arguments and fills the rest of `job`; the message of a bad argument (exit 2).
std::optional<std::string> FinishRenderJob(const RenderArguments& args, RenderJob& job) {
  if (args.poses_path.empty() == args.sequence_dir.empty()) {
    return "give exactly one of --poses FILE and --sequence DIR";
  }
  if (!args.intrinsics_text.empty() && !args.sequence_text.empty()) {
    return "give --intrinsics or --sequence-id, not both";
  }
  if (job.width_px <= 0 || job.height_px <= 0 || job.width_px > 16384 || job.height_px > 16384) {
    return "--width and --height must be in 1..16384";
  }
  if (!(job.options.near_m >= 0) || !(job.options.far_m > job.options.near_m)) {
    return "need 0 <= --near < --far";
  }
  Expected<RenderOutputs> outputs = ParseRenderOutputs(args.what);
  if (!outputs.ok()) return "--what: " + outputs.message();
  if (args.color_format != "jpg" && args.color_format != "png") {
    return "--color-format must be jpg or png, not '" + args.color_format + "'";
  }
  job.outputs = *outputs;
  job.outputs.semantics_names = args.semantics_names;
  if (args.semantics_names && !job.outputs.instances) {
    return "--semantics-names names instance images: add instances to --what";
  }
  job.outputs.color_extension = "." + args.color_format;
  if (!args.intrinsics_text.empty()) {
    job.intrinsics = ParseIntrinsicsOption(args.intrinsics_text, job.width_px, job.height_px);
    if (!job.intrinsics) {
      return "--intrinsics: expected fx,fy,cx,cy (fx, fy > 0), got '" + args.intrinsics_text + "'";
    }
  }
  if (!args.sequence_text.empty()) {
    std::string why;
    job.sequence = ParseSequenceId(args.sequence_text, &why);
    if (!job.sequence) return "--sequence-id '" + args.sequence_text + "': " + why;
  }
  job.poses_path = args.poses_path;
  job.sequence_dir = args.sequence_dir;
  // A folder that exists but names no sequence is a bad argument; a missing one bad input.
  std::error_code ec;
  if (!args.sequence_dir.empty() && !job.intrinsics && !job.sequence &&
      std::filesystem::is_directory(args.sequence_dir, ec) &&
      !SequenceOfFolder(args.sequence_dir)) {
    return args.sequence_dir + " is not named seqXX_YY: pass --sequence-id or --intrinsics";
  }
  return std::nullopt;
}

// Where the ids come from, for the summary line; a labels.ply without faces is also noted on
// stderr (its ids are a transfer by position, not the labelled triangles).
std::string DescribeLabelRule(const std::string& labels_path) {
  if (labels_path.empty()) return {};
  Expected<std::size_t> faces = PlyFaceCount(labels_path);
  if (!faces.ok()) return {};  // the render reports the unreadable file
  if (*faces > 0) {
    return "; ids from the " + std::to_string(*faces) + " faces of " + labels_path;
  }
  std::fprintf(stderr,
               "rio10 render: %s has no faces: each mesh vertex takes the ids of the nearest "
               "labels vertex (ties: the smallest vertex index), not of labelled triangles\n",
               labels_path.c_str());
  return "; ids by nearest vertex of " + labels_path + " (no faces)";
}

}  // namespace

int RunRender(int argc, char** argv) {
  CLI::App app{
      "Render depth (16-bit PNG, mm), colour, instance/class ids and per-instance visibility "
      "of a scan mesh for the poses of a pose file or a sequence folder "
      "(docs/FORMATS.md#meshes-and-rendered-views). "
      "Output: OUT/<frame id>.rendered.{depth.png,color.jpg,instances.png,classes.png,"
      "visibility.txt}.",
      "rio10 render"};
  RenderJob job;
  RenderArguments args;
  AddRenderOptions(app, job, args);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (std::optional<std::string> bad = FinishRenderJob(args, job)) {
    std::fprintf(stderr, "rio10 render: %s\n", bad->c_str());
    return 2;
  }
  const std::string label_rule = DescribeLabelRule(job.labels_path);
  Expected<RenderJobReport> report = RunRenderJob(job);
  if (!report.ok()) {
    std::fprintf(stderr, "rio10 render: %s\n", report.message().c_str());
    return 1;
  }
  if (!job.quiet) {
    std::printf("rendered %zu frames (%zu files) of %s (%zu triangles) to %s in %.1f s%s\n",
                report->summary.frames, report->summary.files, job.mesh_path.c_str(),
                report->triangles, job.out_dir.c_str(), report->seconds, label_rule.c_str());
  }
  return 0;
}

}  // namespace rio10
