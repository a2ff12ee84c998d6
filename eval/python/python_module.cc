// `rio10._core`: the C++ libraries as a Python extension. The package rio10/ (__init__.py)
// wraps these functions in Python idioms; nothing here is meant to be called directly.
#include <pybind11/pybind11.h>

#include "eval/python/py_support.h"

PYBIND11_MODULE(_core, module) {
  namespace py = pybind11;
  using namespace rio10::python;
  module.doc() = "C++ core of the rio10 package (use `import rio10`)";
  py::register_exception<InputError>(module, "Rio10Error", PyExc_ValueError);
  RegisterPoseFiles(module);
  RegisterEvaluation(module);
  RegisterStats(module);
  RegisterGeometry(module);
  RegisterSceneScoring(module);
}
