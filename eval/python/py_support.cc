#include "eval/python/py_support.h"

namespace rio10::python {

void Check(const Status& status) {
  if (!status) throw InputError(status.message());
}

PoseConvention ConventionNamed(const std::string& name) {
  const auto convention = ParsePoseConvention(name);
  if (!convention) {
    throw py::value_error("unknown convention '" + name +
                          "' (camera-to-world, world-to-camera or kapture)");
  }
  return *convention;
}

Split EvaluatedSplitNamed(const std::string& name) {
  const auto split = ParseSplit(name);
  if (!split || *split == Split::kTrain) {
    throw py::value_error("split must be val or test, not '" + name + "'");
  }
  return *split;
}

py::object JsonToPython(const nlohmann::json& json) {
  return py::module_::import("json").attr("loads")(json.dump());
}

}  // namespace rio10::python
