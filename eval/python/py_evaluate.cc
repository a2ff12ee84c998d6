// `rio10 eval` and `rio10 filters` in Python: the same Evaluate call (eval/scoring/evaluate.h)
// and the same filter scoring (eval/scoring/filter_scores.h), results as numpy arrays and dicts.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>

#include "eval/dataset/dataset.h"
#include "eval/formats/errors_file.h"
#include "eval/python/py_support.h"
#include "eval/scoring/evaluate.h"
#include "eval/scoring/filter_scores.h"
#include "eval/scoring/object_aligned_labels_render.h"

namespace rio10::python {
namespace {

using Path = std::filesystem::path;
using OptionalPath = std::optional<Path>;

py::dict ResultDict(const EvaluationResult& result) {
  const auto n = static_cast<py::ssize_t>(result.errors.size());
  py::array_t<double> dt(n), dr(n), dcre(n), confidence(n);
  auto dtm = dt.mutable_unchecked<1>();
  auto drm = dr.mutable_unchecked<1>();
  auto dcrem = dcre.mutable_unchecked<1>();
  auto cm = confidence.mutable_unchecked<1>();
  py::list frames;
  for (py::ssize_t k = 0; k < n; ++k) {
    const FrameErrors& e = result.errors[static_cast<std::size_t>(k)];
    frames.append(e.frame.ToString());
    dtm(k) = e.dt_m;
    drm(k) = e.dr_deg;
    dcrem(k) = e.dcre;
    cm(k) = e.confidence.value_or(std::nan(""));
  }
  py::dict d;
  d["frames"] = frames;
  d["dt_m"] = dt;
  d["dr_deg"] = dr;
  d["dcre"] = dcre;
  d["confidence"] = confidence;
  d["summary"] = JsonToPython(result.summary);
  d["summary_text"] = result.summary_text;
  d["errors_text"] = FormatErrorsFile(result.errors);
  return d;
}

py::dict EvaluateLoaded(const PoseFile& predictions, const Path& data, const std::string& split,
                        const OptionalPath& ground_truth, const OptionalPath& intrinsics,
                        const OptionalPath& stats, const OptionalPath& depth_store,
                        bool behind_camera_fails, int jobs, const OptionalPath& out) {
  EvaluateOptions options;
  options.split = EvaluatedSplitNamed(split);
  options.ground_truth_file = ground_truth;
  options.intrinsics_file = intrinsics;
  options.stats_file = stats;
  options.depth_store = depth_store;
  options.behind_camera_counts_as_failure = behind_camera_fails;
  options.threads = jobs;
  options.quiet = true;
  options.instance_renderer = RenderInstancesFromLabelsPly;  // the test split: no semantics/
  EvaluationResult result;
  {
    // Scoring runs on the TBB arena of Evaluate (options.threads) without the GIL.
    py::gil_scoped_release release;
    const Dataset dataset = Take(Dataset::Open(data));
    result = Take(Evaluate(dataset, predictions, options));
    if (out) Check(WriteEvaluationOutputs(result, *out));
  }
  return ResultDict(result);
}

py::dict ScoreFilters(const Path& stats, const OptionalPath& errors,
                      const std::optional<std::string>& split) {
  std::optional<Split> chosen;
  if (split && !(chosen = ParseSplit(*split))) {
    throw py::value_error("unknown split '" + *split + "'");
  }
  FilterScoring scoring;
  {
    py::gil_scoped_release release;
    scoring = Take(ScoreFiltersOfFiles(stats, errors.value_or(Path()), chosen));
  }
  py::dict d;
  d["filters"] = JsonToPython(FilterScoresJson(scoring));
  d["table"] = FormatFilterTable(scoring);
  d["frames"] = scoring.frames;
  d["with_errors"] = scoring.with_errors;
  d["inferred_split"] = scoring.inferred_split
                            ? py::object(py::str(std::string(SplitName(*scoring.inferred_split))))
                            : py::object(py::none());
  d["unmeasured_frames"] = scoring.unmeasured_frames;
  return d;
}

}  // namespace

void RegisterEvaluation(py::module_& module) {
  module.def("evaluate", &EvaluateLoaded, py::arg("predictions"), py::arg("data"), py::arg("split"),
             py::arg("ground_truth"), py::arg("intrinsics"), py::arg("stats"),
             py::arg("depth_store"), py::arg("behind_camera_fails"), py::arg("jobs"),
             py::arg("out"));
  module.def("score_filters", &ScoreFilters, py::arg("stats"), py::arg("errors"), py::arg("split"));
  module.def(
      "read_errors_file",
      [](const Path& path) {
        EvaluationResult result;
        result.errors = Take(ReadErrorsFile(path));
        py::dict d = ResultDict(result);
        for (const char* key : {"summary", "summary_text"}) d.attr("pop")(key);
        return d;
      },
      py::arg("path"));
}

}  // namespace rio10::python
