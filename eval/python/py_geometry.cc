// Geometry in Python: DCRE of one pose pair on a depth map (metrics/dcre.h), depth / instance /
// colour renders of a mesh for many poses (render/render_scene.h, the mesh and labels loaded as
// `rio10 render` does), the intrinsics of a sequence (eval/dataset/benchmark.h).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "eval/dataset/benchmark.h"
#include "eval/dataset/dataset.h"
#include "eval/python/py_support.h"
#include "eval/scoring/render_jobs.h"
#include "metrics/dcre.h"
#include "render/render_scene.h"

namespace rio10::python {
namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using DepthArray = py::array_t<std::uint16_t, py::array::c_style | py::array::forcecast>;
static_assert(sizeof(Rgb8) == 3, "colour pixels are copied as packed RGB bytes");

// Rows qw qx qy qz tx ty tz (already checked by rio10 Python's pose conversion).
std::vector<Pose> PosesOfRows(const DoubleArray& rows) {
  if (rows.ndim() != 2 || rows.shape(1) != 7) {
    throw py::value_error("poses must have shape (N, 7) or (N, 4, 4)");
  }
  const auto r = rows.unchecked<2>();
  std::vector<Pose> poses(static_cast<std::size_t>(rows.shape(0)));
  for (py::ssize_t k = 0; k < rows.shape(0); ++k) {
    Pose& p = poses[static_cast<std::size_t>(k)];
    p.rotation = Eigen::Quaterniond(r(k, 0), r(k, 1), r(k, 2), r(k, 3)).normalized();
    p.translation = Eigen::Vector3d(r(k, 4), r(k, 5), r(k, 6));
  }
  return poses;
}

Intrinsics IntrinsicsOf(const std::vector<double>& fx_fy_cx_cy, int width_px, int height_px) {
  if (fx_fy_cx_cy.size() != 4) throw py::value_error("intrinsics must be (fx, fy, cx, cy)");
  if (width_px <= 0 || height_px <= 0) throw py::value_error("image size must be positive");
  return {fx_fy_cx_cy[0], fx_fy_cx_cy[1], fx_fy_cx_cy[2], fx_fy_cx_cy[3], width_px, height_px};
}

double DcreOfPair(const DepthArray& depth_mm, const std::vector<double>& intrinsics, int width_px,
                  int height_px, const DoubleArray& truth, const DoubleArray& estimate,
                  bool behind_camera_fails) {
  if (depth_mm.ndim() != 2) throw py::value_error("depth_mm must be an (H, W) array");
  const std::vector<Pose> t = PosesOfRows(truth), e = PosesOfRows(estimate);
  if (t.size() != 1 || e.size() != 1) throw py::value_error("one true and one estimated pose");
  const Intrinsics camera = IntrinsicsOf(intrinsics, width_px, height_px);
  const DepthView view(
      static_cast<int>(depth_mm.shape(1)), static_cast<int>(depth_mm.shape(0)),
      std::span<const std::uint16_t>(depth_mm.data(), static_cast<std::size_t>(depth_mm.size())));
  DcreOptions options;
  options.behind_camera_counts_as_failure = behind_camera_fails;
  py::gil_scoped_release release;
  return Take(Dcre(view, camera, t[0], e[0], options));
}

template <typename T>
void CopyInto(py::array_t<T>& out, py::ssize_t index, const std::vector<T>& pixels) {
  std::memcpy(out.mutable_data(index), pixels.data(), pixels.size() * sizeof(T));
}

py::dict RenderMesh(const std::filesystem::path& mesh,
                    const std::optional<std::filesystem::path>& labels, const DoubleArray& rows,
                    const std::vector<double>& intrinsics, int width_px, int height_px, bool depth,
                    bool instances, bool color, double near_m, double far_m, int jobs) {
  const std::vector<Pose> poses = PosesOfRows(rows);
  const Intrinsics camera = IntrinsicsOf(intrinsics, width_px, height_px);
  if (!(near_m > 0 && near_m < far_m)) throw py::value_error("need 0 < near_m < far_m");
  RenderJob job;
  job.mesh_path = mesh;
  if (labels) job.labels_path = *labels;
  RenderOptions options;
  options.depth = depth;
  options.instances = instances;
  options.color = color;
  options.near_m = near_m;
  options.far_m = far_m;
  const auto n = static_cast<py::ssize_t>(poses.size());
  const py::ssize_t h = height_px, w = width_px;
  py::array_t<std::uint16_t> depth_out(depth ? std::vector<py::ssize_t>{n, h, w}
                                             : std::vector<py::ssize_t>{0, h, w});
  py::array_t<std::uint16_t> instance_out(instances ? std::vector<py::ssize_t>{n, h, w}
                                                    : std::vector<py::ssize_t>{0, h, w});
  py::array_t<std::uint8_t> color_out(color ? std::vector<py::ssize_t>{n, h, w, 3}
                                            : std::vector<py::ssize_t>{0, h, w, 3});
  std::uint16_t* depth_data = depth_out.mutable_data();
  std::uint16_t* instance_data = instance_out.mutable_data();
  std::uint8_t* color_data = color_out.mutable_data();
  {
    py::gil_scoped_release release;
    const RenderScene scene = Take(LoadLabelledScene(job));
    const std::size_t pixels = static_cast<std::size_t>(h * w);
    tbb::task_arena arena(jobs > 0 ? jobs : tbb::task_arena::automatic);
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, poses.size(), [&](std::size_t k) {
        const RenderedFrame frame = scene.Render(camera, poses[k], options);
        if (depth) std::memcpy(depth_data + k * pixels, frame.depth_mm.pixels.data(), pixels * 2);
        if (instances) {
          std::memcpy(instance_data + k * pixels, frame.instance_ids.pixels.data(), pixels * 2);
        }
        if (color) std::memcpy(color_data + k * pixels * 3, frame.color.pixels.data(), pixels * 3);
      });
    });
  }
  py::dict d;
  if (depth) d["depth_mm"] = depth_out;
  if (instances) d["instances"] = instance_out;
  if (color) d["color"] = color_out;
  return d;
}

py::dict SequenceIntrinsics(const std::string& sequence,
                            const std::optional<std::filesystem::path>& data) {
  const auto id = ParseSequenceId(sequence);
  if (!id) throw py::value_error("not a sequence id (seqXX_YY): '" + sequence + "'");
  const Benchmark benchmark = data ? Take(Benchmark::ForDataset(*data)) : Benchmark::Official();
  const Intrinsics i = Take(benchmark.IntrinsicsOf(*id));
  py::dict d;
  d["fx"] = i.fx;
  d["fy"] = i.fy;
  d["cx"] = i.cx;
  d["cy"] = i.cy;
  d["width_px"] = i.width_px;
  d["height_px"] = i.height_px;
  return d;
}

py::array_t<std::uint16_t> ReadDepth(const std::filesystem::path& path) {
  DepthImage depth;
  {
    py::gil_scoped_release release;
    depth = Take(ReadDepthPng(path));
  }
  py::array_t<std::uint16_t> out({py::ssize_t{depth.height}, py::ssize_t{depth.width}});
  std::memcpy(out.mutable_data(), depth.pixels.data(), depth.pixels.size() * 2);
  return out;
}

}  // namespace

void RegisterGeometry(py::module_& module) {
  module.def("dcre", &DcreOfPair, py::arg("depth_mm"), py::arg("intrinsics"), py::arg("width_px"),
             py::arg("height_px"), py::arg("truth"), py::arg("estimate"),
             py::arg("behind_camera_fails"));
  module.def("render", &RenderMesh, py::arg("mesh"), py::arg("labels"), py::arg("poses"),
             py::arg("intrinsics"), py::arg("width_px"), py::arg("height_px"), py::arg("depth"),
             py::arg("instances"), py::arg("color"), py::arg("near_m"), py::arg("far_m"),
             py::arg("jobs"));
  module.def("read_depth", &ReadDepth, py::arg("path"));
  module.def("intrinsics", &SequenceIntrinsics, py::arg("sequence"), py::arg("data"));
}

}  // namespace rio10::python
