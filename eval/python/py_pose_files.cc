// Pose files in Python: read or parse one (the parser of `rio10 eval` and `rio10 validate`),
// turn numpy rows or 4x4 matrices into pose-file lines so that they meet the same line rules
// and messages, and validate against a split (submissions/validate_inputs.h).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "eval/dataset/dataset.h"
#include "eval/formats/pose_file_problems.h"
#include "eval/python/py_support.h"
#include "submissions/validate_inputs.h"
#include "submissions/validation.h"

namespace rio10::python {
namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

void AppendNumber(std::string& out, double value) {
  char buffer[32];
  if (std::isnan(value)) {
    out += "nan";
    return;
  }
  if (std::isinf(value)) {
    out += value > 0 ? "inf" : "-inf";
    return;
  }
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, result.ptr);
}

// One line per row, `frame v0 .. v6 [confidence]`, numbers in shortest round-trip form: line
// k + 1 of the text is row k, so the parser's messages name the row.
std::string PoseText(const std::vector<std::string>& frames, const DoubleArray& rows,
                     const std::optional<DoubleArray>& confidence) {
  if (rows.ndim() != 2 || rows.shape(1) != 7) {
    throw py::value_error("pose rows must have shape (N, 7): qw qx qy qz tx ty tz");
  }
  const auto n = static_cast<std::size_t>(rows.shape(0));
  if (frames.size() != n) {
    throw py::value_error(std::to_string(frames.size()) + " frame ids for " + std::to_string(n) +
                          " poses");
  }
  if (confidence && (confidence->ndim() != 1 || confidence->shape(0) != rows.shape(0))) {
    throw py::value_error("confidence must have shape (N,), one value per pose");
  }
  const auto values = rows.unchecked<2>();
  std::string text;
  text.reserve(n * 120);
  for (std::size_t k = 0; k < n; ++k) {
    text += frames[k];
    for (py::ssize_t c = 0; c < 7; ++c) {
      text += ' ';
      AppendNumber(text, values(static_cast<py::ssize_t>(k), c));
    }
    if (confidence) {
      text += ' ';
      AppendNumber(text, confidence->at(static_cast<py::ssize_t>(k)));
    }
    text += '\n';
  }
  return text;
}

// (N, 4, 4) rigid transforms -> (N, 7) rows qw qx qy qz tx ty tz, the same matrix rules as
// pose.txt files (last row 0 0 0 1 to 1e-6, rotation orthonormal to 1e-3, determinant > 0).
DoubleArray MatrixRows(const std::vector<std::string>& frames, const DoubleArray& matrices,
                       const std::string& name) {
  if (matrices.ndim() != 3 || matrices.shape(1) != 4 || matrices.shape(2) != 4) {
    throw py::value_error("pose matrices must have shape (N, 4, 4)");
  }
  const auto n = matrices.shape(0);
  if (static_cast<py::ssize_t>(frames.size()) != n) {
    throw py::value_error(std::to_string(frames.size()) + " frame ids for " + std::to_string(n) +
                          " poses");
  }
  const auto m = matrices.unchecked<3>();
  DoubleArray rows({n, py::ssize_t{7}});
  auto out = rows.mutable_unchecked<2>();
  for (py::ssize_t k = 0; k < n; ++k) {
    Eigen::Matrix4d matrix;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) matrix(r, c) = m(k, r, c);
    }
    const std::string where = name + ": " + frames[static_cast<std::size_t>(k)] + ": ";
    if (!matrix.allFinite()) {
      for (int c = 0; c < 7; ++c) out(k, c) = std::nan("");  // not predicted, as a NaN line
      continue;
    }
    if ((matrix.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-6) {
      throw InputError(where + "the last row must be 0 0 0 1");
    }
    const Eigen::Matrix3d rotation = matrix.topLeftCorner<3, 3>();
    const double off =
        (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (off > 1e-3 || rotation.determinant() < 0) {
      throw InputError(where + "the upper-left 3x3 block is not a rotation (off by " +
                       std::to_string(off) + ")");
    }
    const Pose pose = Pose::FromMatrix(matrix);
    const double values[7] = {pose.rotation.w(),   pose.rotation.x(),    pose.rotation.y(),
                              pose.rotation.z(),   pose.translation.x(), pose.translation.y(),
                              pose.translation.z()};
    for (int c = 0; c < 7; ++c) out(k, c) = values[c];
  }
  return rows;
}

py::dict ProblemDict(const PoseFileProblem& p) {
  py::dict d;
  d["severity"] = p.is_error() ? "error" : "warning";
  d["code"] = p.code;
  d["line"] = p.line;
  d["other_line"] = p.other_line;
  d["text"] = p.text;
  d["message"] = p.message;
  d["hint"] = p.hint;
  return d;
}

py::dict RecordArrays(const std::vector<PoseRecord>& records) {
  const auto n = static_cast<py::ssize_t>(records.size());
  DoubleArray q({n, py::ssize_t{4}}), t({n, py::ssize_t{3}}), confidence(n);
  auto qm = q.mutable_unchecked<2>();
  auto tm = t.mutable_unchecked<2>();
  auto cm = confidence.mutable_unchecked<1>();
  py::list frames, lines;
  for (py::ssize_t k = 0; k < n; ++k) {
    const PoseRecord& r = records[static_cast<std::size_t>(k)];
    frames.append(r.frame.ToString());
    lines.append(r.line);
    qm(k, 0) = r.world_from_cam.rotation.w();
    qm(k, 1) = r.world_from_cam.rotation.x();
    qm(k, 2) = r.world_from_cam.rotation.y();
    qm(k, 3) = r.world_from_cam.rotation.z();
    for (int c = 0; c < 3; ++c) tm(k, c) = r.world_from_cam.translation[c];
    cm(k) = r.confidence.value_or(std::nan(""));
  }
  py::dict d;
  d["frames"] = frames;
  d["lines"] = lines;
  d["quaternions"] = q;
  d["translations"] = t;
  d["confidence"] = confidence;
  return d;
}

ValidationReport ValidateLoaded(const PoseFile& file, Split split,
                                const std::optional<std::filesystem::path>& data,
                                const std::optional<std::filesystem::path>& ground_truth) {
  // Mirrors ValidatePredictionFile (submissions/validate_inputs.h) for a file already parsed.
  if (!data == !ground_truth) throw py::value_error("give exactly one of ground_truth or data");
  std::optional<Dataset> dataset;
  if (data) dataset = Take(Dataset::Open(*data));
  ValidationReference reference =
      Take(dataset ? ReferenceFromDataset(*dataset, split)
                   : ReferenceFromGroundTruthFile(*ground_truth, split));
  if (dataset) reference.ground_truth = SampleGroundTruth(*dataset, file);
  ValidationOptions options;
  options.benchmark = reference.benchmark;
  const std::vector<PoseRecord>& truth = reference.ground_truth;
  return ValidatePoseFile(file, split, reference.split_frames, truth.empty() ? nullptr : &truth,
                          options);
}

py::dict ReportDict(const ValidationReport& report) {
  py::dict d;
  d["json"] = JsonToPython(ValidationReportToJson(report));
  d["text"] = FormatValidationText(report);
  d["usable"] = report.usable;
  return d;
}

}  // namespace

void RegisterPoseFiles(py::module_& module) {
  py::class_<PoseFile>(module, "PoseFile")
      .def_readonly("name", &PoseFile::name)
      .def_property_readonly("convention",
                             [](const PoseFile& f) { return PoseConventionName(f.convention); })
      .def_property_readonly("records", [](const PoseFile& f) { return RecordArrays(f.records); })
      .def_property_readonly("non_finite_frames",
                             [](const PoseFile& f) {
                               py::list frames;
                               for (const auto& r : f.non_finite) frames.append(r.frame.ToString());
                               return frames;
                             })
      .def_property_readonly("problems",
                             [](const PoseFile& f) {
                               py::list problems;
                               for (const auto& p : f.problems) problems.append(ProblemDict(p));
                               return problems;
                             })
      .def_property_readonly("problems_text",
                             [](const PoseFile& f) { return FormatPoseFileProblems(f); })
      .def_readonly("problems_dropped", &PoseFile::problems_dropped)
      .def_readonly("lines", &PoseFile::lines)
      .def_readonly("comment_lines", &PoseFile::comment_lines)
      .def_readonly("normalised", &PoseFile::normalised)
      .def_readonly("has_confidence", &PoseFile::has_confidence)
      .def_property_readonly("error_count", &PoseFile::error_count)
      .def_property_readonly("warning_count", &PoseFile::warning_count)
      .def_property_readonly("usable", &PoseFile::usable);

  module.def(
      "read_pose_file",
      [](const std::filesystem::path& path, const std::string& convention) {
        PoseFileOptions options;
        options.convention = ConventionNamed(convention);
        py::gil_scoped_release release;
        return Take(ReadPoseFile(path, options));
      },
      py::arg("path"), py::arg("convention"));
  module.def(
      "parse_pose_text",
      [](const std::string& text, const std::string& name, const std::string& convention) {
        PoseFileOptions options;
        options.convention = ConventionNamed(convention);
        py::gil_scoped_release release;
        return ParsePoseFile(text, name, options);
      },
      py::arg("text"), py::arg("name"), py::arg("convention"));
  module.def("pose_text", &PoseText, py::arg("frames"), py::arg("rows"),
             py::arg("confidence") = std::nullopt);
  module.def("matrix_rows", &MatrixRows, py::arg("frames"), py::arg("matrices"), py::arg("name"));
  module.def(
      "validate_file",
      [](const std::filesystem::path& path, const std::string& split,
         const std::optional<std::filesystem::path>& data,
         const std::optional<std::filesystem::path>& ground_truth, const std::string& convention,
         std::size_t max_problems) {
        std::optional<Dataset> dataset;
        if (data) dataset = Take(Dataset::Open(*data));
        ValidationRequest request{EvaluatedSplitNamed(split),
                                  ground_truth.value_or(""),
                                  dataset ? &*dataset : nullptr,
                                  path,
                                  {}};
        request.parse_options.convention = ConventionNamed(convention);
        request.parse_options.max_problems = max_problems;
        ValidationReport report;
        {
          py::gil_scoped_release release;
          report = Take(ValidatePredictionFile(request));
        }
        return ReportDict(report);
      },
      py::arg("path"), py::arg("split"), py::arg("data"), py::arg("ground_truth"),
      py::arg("convention"), py::arg("max_problems"));
  module.def(
      "validate_loaded",
      [](const PoseFile& file, const std::string& split,
         const std::optional<std::filesystem::path>& data,
         const std::optional<std::filesystem::path>& ground_truth) {
        const Split s = EvaluatedSplitNamed(split);
        ValidationReport report;
        {
          py::gil_scoped_release release;
          report = ValidateLoaded(file, s, data, ground_truth);
        }
        return ReportDict(report);
      },
      py::arg("pose_file"), py::arg("split"), py::arg("data"), py::arg("ground_truth"));
}

}  // namespace rio10::python
