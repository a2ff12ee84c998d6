// Scene retrieval and object re-localization in Python: `rio10 retrieval` and `rio10 objects`
// as their library calls (eval/scoring/retrieval_outputs.h, object_outputs.h), which write the
// same output folder; rio10/__init__.py reads its summary.json back.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <optional>
#include <string>

#include "eval/python/py_support.h"
#include "eval/scoring/object_outputs.h"
#include "eval/scoring/retrieval_outputs.h"
#include "eval/scoring/retrieval_report.h"

namespace rio10::python {
namespace {

using Path = std::filesystem::path;
using OptionalPath = std::optional<Path>;

std::string ScoreRetrieval(const Path& objects, const Path& relationships,
                           const OptionalPath& annotations, const OptionalPath& frames,
                           const std::string& queries, const std::string& similarity,
                           const std::string& parts, int min_pixels, const Path& out) {
  RetrievalScoringRequest request;
  request.objects = objects;
  request.relationships = relationships;
  request.annotations = annotations.value_or(Path());
  request.frames_root = frames.value_or(Path());
  const auto q = ParseRetrievalQueries(queries);
  const auto s = ParseSetSimilarity(similarity);
  const auto p = ParseGraphParts(parts);
  if (!q) throw py::value_error("unknown queries '" + queries + "' (rescans or frames)");
  if (!s) throw py::value_error("unknown similarity '" + similarity + "' (jaccard or simpson)");
  if (!p) throw py::value_error("unknown parts '" + parts + "' (nodes or graph)");
  request.options.queries = *q;
  request.options.similarity = *s;
  request.options.parts = *p;
  request.options.min_visible_px = min_pixels;
  request.options.quiet = true;
  request.out_dir = out;
  py::gil_scoped_release release;
  return Take(ScoreRetrievalToFolder(request));
}

std::string ScoreObjects(const Path& annotations, const Path& predictions,
                         const OptionalPath& objects, const OptionalPath& centers,
                         const OptionalPath& data, const OptionalPath& categories,
                         const std::optional<std::string>& scene_type, const Path& out) {
  if (!centers && !data) {
    throw py::value_error(
        "the instance centres are needed: pass centers=FILE or data=ROOT (with "
        "models/<reference>/labels.ply)");
  }
  ObjectScoringRequest request;
  request.annotations = annotations;
  request.predictions = predictions;
  request.objects = objects.value_or(Path());
  request.centers = centers.value_or(Path());
  request.data_root = data.value_or(Path());
  request.categories = categories.value_or(Path());
  if (scene_type) request.options.scene_type = *scene_type;
  request.quiet = true;
  request.out_dir = out;
  py::gil_scoped_release release;
  return Take(ScoreObjectsToFolder(request));
}

}  // namespace

void RegisterSceneScoring(py::module_& module) {
  module.def("score_retrieval", &ScoreRetrieval, py::arg("objects"), py::arg("relationships"),
             py::arg("annotations"), py::arg("frames"), py::arg("queries"), py::arg("similarity"),
             py::arg("parts"), py::arg("min_pixels"), py::arg("out"));
  module.def("score_objects", &ScoreObjects, py::arg("annotations"), py::arg("predictions"),
             py::arg("objects"), py::arg("centers"), py::arg("data"), py::arg("categories"),
             py::arg("scene_type"), py::arg("out"));
}

}  // namespace rio10::python
