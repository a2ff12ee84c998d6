// `rio10 objects`: object instance re-localization scores (SPEC section 8) of a prediction file
// against 3RScan.json-style annotations: DIR/summary.json, summary.txt, report.html,
// instances.txt.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <set>

#include "metrics/base/file_io.h"
#include "eval/dataset/dataset.h"
#include "eval/scoring/object_report.h"
#include "eval/scoring/report_html.h"
#include "eval/formats/json_file.h"
#include "eval/formats/scene_graph_io.h"
#include "eval/cli/verbs.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

// Labels of the reference scans' instances from a 3DSSG objects.json (object id = instance id).
Expected<ObjectLabels> LabelsFromObjectsJson(const fs::path& path,
                                             const ObjectAnnotations& annotations) {
  const auto objects = ReadJsonFile(path);
  if (!objects) return objects.error();
  const auto graphs = ParseSceneGraphs(*objects, path.string(),
                                       {{"scans", nlohmann::json::array()}}, "(no relationships)");
  if (!graphs) return graphs.error();
  ObjectLabels labels;
  for (const SceneAnnotation& scene : annotations.scenes) {
    const SceneGraph* graph = graphs->Find(scene.reference);
    if (graph == nullptr) continue;
    for (const SceneGraphNode& node : graph->nodes) {
      int id = -1;
      try {
        std::size_t used = 0;
        id = std::stoi(node.id, &used);
        if (used != node.id.size()) id = -1;
      } catch (const std::exception&) {
        id = -1;
      }
      if (id >= 0) labels[{scene.reference, id}] = node.label;
    }
  }
  return labels;
}

// The reference scans that have at least one rigid change to evaluate.
std::set<std::string> EvaluatedReferences(const ObjectAnnotations& annotations,
                                          const ObjectEvaluationOptions& options) {
  std::set<std::string> references;
  for (const SceneAnnotation& scene : annotations.scenes) {
    if (options.scene_type && scene.type != *options.scene_type) continue;
    for (const RescanAnnotation& rescan : scene.rescans) {
      if (!rescan.rigid.empty()) references.insert(scene.reference);
    }
  }
  return references;
}

}  // namespace

int RunObjects(int argc, char** argv) {
  CLI::App app{
      "Score object instance re-localization (SPEC section 8): for every rigid change of every "
      "re-scan in 3RScan.json, the predicted transform of that reference instance is compared "
      "with the truth, symmetry-aware (k-fold or rotational about the object's vertical axis) "
      "and look-alike-aware (the ambiguity groups). Reports recall at (0.1 m, 10 deg) and "
      "(0.2 m, 20 deg), the mean errors of the recalled, per category. Missing predictions "
      "count as failures. Writes DIR/summary.json, summary.txt, report.html, instances.txt.",
      "rio10 objects"};
  fs::path annotations_path, predictions_path, objects_path, centers_path, data_root,
      categories_path, out_dir;
  std::string scene_type;
  std::size_t max_problems = 1000;
  bool quiet = false;
  app.add_option("--annotations", annotations_path, "3RScan.json with the true rigid changes")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--predictions", predictions_path,
                 "predictions, text or JSON (docs/FORMATS.md, \"Object predictions\")")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--objects", objects_path,
                 "3DSSG objects.json giving the labels of the reference scans' instances "
                 "(default: ROOT/semantics/<reference>/instances.txt when --data is given)")
      ->check(CLI::ExistingFile);
  app.add_option("--centers", centers_path,
                 "instance centres, `scan_id instance_id cx cy cz` per line (reference-scan "
                 "coordinates, metres); take precedence over --data")
      ->check(CLI::ExistingFile);
  app.add_option("--data", data_root,
                 "dataset ROOT: centres from ROOT/models/<reference>/labels.ply (bounding-box "
                 "centre of each objectId), labels from ROOT/semantics/<reference>/instances.txt")
      ->check(CLI::ExistingDirectory);
  app.add_option("--categories", categories_path,
                 "label-to-category mapping, `label<TAB>category` per line (default: the built-in "
                 "eval/scoring/object_categories.txt)")
      ->check(CLI::ExistingFile);
  app.add_option("--type", scene_type,
                 "evaluate only scenes whose \"type\" is this (e.g. validation, test)");
  app.add_option("--max-problems", max_problems, "prediction-file problems to list")
      ->capture_default_str();
  app.add_option("--out", out_dir, "output folder DIR (created)")->required();
  app.add_flag("--quiet", quiet, "print nothing but errors");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (centers_path.empty() && data_root.empty()) {
    std::fprintf(stderr,
                 "rio10 objects: the instance centres are needed: pass --centers FILE or "
                 "--data ROOT (with models/<reference>/labels.ply)\n");
    return 2;
  }
  auto fail = [](const std::string& message) {
    std::fprintf(stderr, "rio10 objects: %s\n", message.c_str());
    return 1;
  };
  ObjectEvaluationOptions options;
  if (!scene_type.empty()) options.scene_type = scene_type;

  const auto annotations = ReadObjectAnnotations(annotations_path);
  if (!annotations) return fail(annotations.message());
  const auto predictions = ReadObjectPredictions(predictions_path, max_problems);
  if (!predictions) return fail(predictions.message());
  for (const ObjectPredictionProblem& problem : predictions->problems) {
    if (problem.severity == ObjectPredictionProblem::Severity::kWarning && quiet) continue;
    std::fprintf(stderr, "%s: %s\n", predictions->name.c_str(), DescribeProblem(problem).c_str());
  }
  if (predictions->problems_dropped > 0) {
    std::fprintf(stderr, "%s: %zu more problems not listed\n", predictions->name.c_str(),
                 predictions->problems_dropped);
  }
  if (!predictions->usable()) {
    return fail(predictions->name + ": " + std::to_string(predictions->error_count()) +
                " error(s); nothing was scored");
  }

  ObjectCategories categories = DefaultObjectCategories();
  if (!categories_path.empty()) {
    auto read = ReadObjectCategories(categories_path);
    if (!read) return fail(read.message());
    categories = std::move(*read);
  }

  ObjectCenters centers;
  if (!centers_path.empty()) {
    auto read = ReadObjectCenters(centers_path);
    if (!read) return fail(read.message());
    centers = std::move(*read);
  }
  ObjectLabels labels;
  const std::set<std::string> references = EvaluatedReferences(*annotations, options);
  if (!data_root.empty()) {
    for (const std::string& reference : references) {
      const fs::path ply = data_root / "models" / reference / "labels.ply";
      if (fs::exists(ply)) {
        const auto from_ply = CentersFromLabelsPly(ply);
        if (!from_ply) return fail(from_ply.message());
        for (const auto& [instance, centre] : *from_ply)
          centers.emplace(std::make_pair(reference, instance), centre);
      }
      const fs::path instances = data_root / "semantics" / reference / "instances.txt";
      if (objects_path.empty() && fs::exists(instances)) {
        const auto read = ReadInstanceLabels(instances);
        if (!read) return fail(read.message());
        for (const auto& [instance, label] : *read) labels[{reference, instance}] = label;
      }
    }
  }
  if (!objects_path.empty()) {
    auto read = LabelsFromObjectsJson(objects_path, *annotations);
    if (!read) return fail(read.message());
    labels = std::move(*read);
  }

  const auto evaluation =
      EvaluateObjects(*annotations, *predictions, centers, labels, categories, options);
  if (!evaluation) return fail(evaluation.message());

  const nlohmann::json option_json = {
      {"annotations", annotations_path.string()},
      {"predictions", predictions_path.string()},
      {"prediction_form", predictions->json ? "json" : "text"},
      {"objects",
       objects_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(objects_path.string())},
      {"centers",
       centers_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(centers_path.string())},
      {"data", data_root.empty() ? nlohmann::json(nullptr) : nlohmann::json(data_root.string())},
      {"categories", categories_path.empty() ? nlohmann::json("built-in")
                                             : nlohmann::json(categories_path.string())},
      {"type", scene_type.empty() ? nlohmann::json(nullptr) : nlohmann::json(scene_type)},
      {"normalised_quaternions", predictions->normalised}};
  const std::string text = FormatObjectSummaryText(*evaluation);
  const std::string subtitle =
      predictions_path.filename().string() + " against " + annotations_path.filename().string();
  if (Status s = WriteFileAtomically(out_dir / "summary.json",
                                     ObjectSummaryJson(*evaluation, option_json).dump(2) + "\n");
      !s) {
    return fail(s.message());
  }
  if (Status s = WriteFileAtomically(out_dir / "summary.txt", text); !s) return fail(s.message());
  if (Status s = WriteFileAtomically(out_dir / "instances.txt", FormatObjectInstances(*evaluation));
      !s) {
    return fail(s.message());
  }
  if (Status s =
          WriteReportHtml(out_dir / "report.html", ObjectReportDocument(*evaluation, subtitle));
      !s) {
    return fail(s.message());
  }
  if (!quiet) std::printf("%s\nwrote %s\n", text.c_str(), out_dir.string().c_str());
  return 0;
}

}  // namespace rio10
