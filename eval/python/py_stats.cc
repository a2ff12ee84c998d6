// stats.txt in Python: the reader of `rio10 eval --stats` and `rio10 filters`
// (eval/formats/stats_table.h), rows as one (N, 7) float array in the file's column order.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "eval/formats/stats_table.h"
#include "eval/python/py_support.h"

namespace rio10::python {
namespace {

py::dict ReadStats(const std::filesystem::path& path) {
  StatsTable table;
  {
    py::gil_scoped_release release;
    table = Take(ReadStatsTable(path));
  }
  const auto n = static_cast<py::ssize_t>(table.rows.size());
  py::array_t<double> values({n, py::ssize_t{7}});
  auto v = values.mutable_unchecked<2>();
  py::list frames, lines;
  for (py::ssize_t k = 0; k < n; ++k) {
    const StatsRow& row = table.rows[static_cast<std::size_t>(k)];
    frames.append(row.frame.ToString());
    lines.append(row.line);
    const ChangeStats& s = row.stats;
    const double columns[7] = {s.nssd, s.nccoeff, s.semantic_change, s.geometric_change,
                               s.vol,  s.context, s.pose_novelty};
    for (int c = 0; c < 7; ++c) v(k, c) = columns[c];
  }
  py::list names;
  const std::string header(StatsHeader());
  std::size_t start = 0;
  while (start <= header.size()) {
    const std::size_t tab = std::min(header.find('\t', start), header.size());
    names.append(header.substr(start, tab - start));
    start = tab + 1;
  }
  py::dict d;
  d["header"] = names;  // "frame" then the seven statistics
  d["frames"] = frames;
  d["lines"] = lines;
  d["values"] = values;
  return d;
}

}  // namespace

void RegisterStats(py::module_& module) { module.def("read_stats", &ReadStats, py::arg("path")); }

}  // namespace rio10::python
