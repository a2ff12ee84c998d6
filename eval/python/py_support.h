// What every binding file of the `rio10._core` extension shares: the error types (an input the
// CLI refuses with exit code 1 becomes rio10.Rio10Error with the CLI's message), option names
// parsed like the CLI's, JSON handed to Python as plain dicts.
#pragma once

#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <utility>

#include "eval/dataset/benchmark.h"
#include "eval/formats/pose_file.h"
#include "metrics/base/expected.h"

namespace rio10::python {

namespace py = pybind11;

// An unusable input (a file that does not parse, a missing depth map): rio10.Rio10Error.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

template <typename T>
T Take(Expected<T>&& value) {
  if (!value) throw InputError(value.message());
  return std::move(*value);
}
void Check(const Status& status);

// Bad arguments (the CLI's exit code 2) are ValueError with the CLI's wording.
PoseConvention ConventionNamed(const std::string& name);
Split EvaluatedSplitNamed(const std::string& name);  // val or test

// The same value as Python's json.loads(dump): dicts, lists, str, int, float, None.
py::object JsonToPython(const nlohmann::json& json);

void RegisterPoseFiles(py::module_& module);
void RegisterEvaluation(py::module_& module);
void RegisterStats(py::module_& module);
void RegisterGeometry(py::module_& module);
void RegisterSceneScoring(py::module_& module);

}  // namespace rio10::python
