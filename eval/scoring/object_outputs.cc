#include "eval/scoring/object_outputs.h"

#include <cctype>
#include <charconv>
#include <cstdio>
#include <set>
#include <string_view>
#include <utility>

#include "eval/dataset/dataset.h"
#include "eval/formats/json_file.h"
#include "eval/formats/scene_graph_io.h"
#include "eval/scoring/object_report.h"
#include "eval/scoring/report_html.h"
#include "metrics/base/file_io.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

// A node id read as std::stoi reads it (leading spaces and a sign allowed), whole text only.
Expected<int> InstanceIdOfNode(std::string_view text) {
  std::size_t at = 0;
  while (at < text.size() && std::isspace(static_cast<unsigned char>(text[at]))) ++at;
  if (at < text.size() && text[at] == '+') ++at;
  int id = 0;
  const char* end = text.data() + text.size();
  const auto [stop, ec] = std::from_chars(text.data() + at, end, id);
  if (ec != std::errc() || stop != end) {
    return Error{"node id '" + std::string(text) + "' is not an integer"};
  }
  return id;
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

Expected<ObjectPredictionFile> ReadPredictionsReportingProblems(
    const ObjectScoringRequest& request) {
  Expected<ObjectPredictionFile> predictions =
      ReadObjectPredictions(request.predictions, request.max_problems);
  if (!predictions) return predictions.error();
  for (const ObjectPredictionProblem& problem : predictions->problems) {
    if (problem.severity == ObjectPredictionProblem::Severity::kWarning && request.quiet) continue;
    std::fprintf(stderr, "%s: %s\n", predictions->name.c_str(), DescribeProblem(problem).c_str());
  }
  if (predictions->problems_dropped > 0) {
    std::fprintf(stderr, "%s: %zu more problems not listed\n", predictions->name.c_str(),
                 predictions->problems_dropped);
  }
  if (!predictions->usable()) {
    return Error{predictions->name + ": " + std::to_string(predictions->error_count()) +
                 " error(s); nothing was scored"};
  }
  return predictions;
}

// Centres and labels of the evaluated references found under ROOT (centres given in a file
// win over those of labels.ply).
Status AddFromDataset(const ObjectScoringRequest& request, ObjectInputs& inputs) {
  for (const std::string& reference : EvaluatedReferences(inputs.annotations, request.options)) {
    const fs::path ply = request.data_root / "models" / reference / "labels.ply";
    if (fs::exists(ply)) {
      const auto from_ply = CentersFromLabelsPly(ply);
      if (!from_ply) return from_ply.error();
      for (const auto& [instance, centre] : *from_ply) {
        inputs.centers.emplace(std::make_pair(reference, instance), centre);
      }
    }
    const fs::path instances = request.data_root / "semantics" / reference / "instances.txt";
    if (request.objects.empty() && fs::exists(instances)) {
      const auto read = ReadInstanceLabels(instances);
      if (!read) return read.error();
      for (const auto& [instance, label] : *read) inputs.labels[{reference, instance}] = label;
    }
  }
  return OkStatus();
}

nlohmann::json PathOrNull(const fs::path& path) {
  return path.empty() ? nlohmann::json(nullptr) : nlohmann::json(path.string());
}

}  // namespace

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
      const Expected<int> id = InstanceIdOfNode(node.id);
      if (id.ok() && *id >= 0) labels[{scene.reference, *id}] = node.label;
    }
  }
  return labels;
}

Expected<ObjectInputs> ReadObjectInputs(const ObjectScoringRequest& request) {
  auto annotations = ReadObjectAnnotations(request.annotations);
  if (!annotations) return annotations.error();
  auto predictions = ReadPredictionsReportingProblems(request);
  if (!predictions) return predictions.error();
  ObjectInputs inputs{
      std::move(*annotations), std::move(*predictions), {}, {}, DefaultObjectCategories()};
  if (!request.categories.empty()) {
    auto read = ReadObjectCategories(request.categories);
    if (!read) return read.error();
    inputs.categories = std::move(*read);
  }
  if (!request.centers.empty()) {
    auto read = ReadObjectCenters(request.centers);
    if (!read) return read.error();
    inputs.centers = std::move(*read);
  }
  if (!request.data_root.empty()) {
    if (Status added = AddFromDataset(request, inputs); !added) return added.error();
  }
  if (!request.objects.empty()) {
    auto read = LabelsFromObjectsJson(request.objects, inputs.annotations);
    if (!read) return read.error();
    inputs.labels = std::move(*read);
  }
  return inputs;
}

nlohmann::json ObjectOptionsJson(const ObjectScoringRequest& request,
                                 const ObjectPredictionFile& predictions) {
  const auto& type = request.options.scene_type;
  return {{"annotations", request.annotations.string()},
          {"predictions", request.predictions.string()},
          {"prediction_form", predictions.json ? "json" : "text"},
          {"objects", PathOrNull(request.objects)},
          {"centers", PathOrNull(request.centers)},
          {"data", PathOrNull(request.data_root)},
          {"categories", request.categories.empty() ? nlohmann::json("built-in")
                                                    : nlohmann::json(request.categories.string())},
          {"type", type ? nlohmann::json(*type) : nlohmann::json(nullptr)},
          {"normalised_quaternions", predictions.normalised}};
}

Status WriteObjectOutputs(const ObjectScoringRequest& request,
                          const ObjectPredictionFile& predictions,
                          const ObjectEvaluation& evaluation) {
  const fs::path& out = request.out_dir;
  const nlohmann::json summary =
      ObjectSummaryJson(evaluation, ObjectOptionsJson(request, predictions));
  if (Status s = WriteFileAtomically(out / "summary.json", summary.dump(2) + "\n"); !s) return s;
  if (Status s = WriteFileAtomically(out / "summary.txt", FormatObjectSummaryText(evaluation));
      !s) {
    return s;
  }
  if (Status s = WriteFileAtomically(out / "instances.txt", FormatObjectInstances(evaluation));
      !s) {
    return s;
  }
  const std::string subtitle = request.predictions.filename().string() + " against " +
                               request.annotations.filename().string();
  return WriteReportHtml(out / "report.html", ObjectReportDocument(evaluation, subtitle));
}

Expected<std::string> ScoreObjectsToFolder(const ObjectScoringRequest& request) {
  const Expected<ObjectInputs> inputs = ReadObjectInputs(request);
  if (!inputs) return inputs.error();
  const auto evaluation = EvaluateObjects(inputs->annotations, inputs->predictions, inputs->centers,
                                          inputs->labels, inputs->categories, request.options);
  if (!evaluation) return evaluation.error();
  if (Status s = WriteObjectOutputs(request, inputs->predictions, *evaluation); !s) {
    return s.error();
  }
  return FormatObjectSummaryText(*evaluation);
}

}  // namespace rio10
