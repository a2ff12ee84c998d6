#include "eval/formats/object_predictions_io.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "eval/formats/object_annotations_io.h"
#include "metrics/base/file_io.h"
#include "metrics/base/problem_list.h"
#include "metrics/base/text_parse.h"

namespace rio10 {
namespace {

using nlohmann::json;
using Severity = ObjectPredictionProblem::Severity;

constexpr std::size_t kMaxTextChars = 120;
constexpr const char* kColumnsHint =
    "write `rescan_id instance_id qw qx qy qz tx ty tz` (9 columns) or `rescan_id instance_id` "
    "followed by the 16 numbers of a column-major 4x4 matrix (18 columns)";
constexpr const char* kMatrixHint =
    "16 numbers in column-major order like 3RScan.json: the translation is at indices 12-14 "
    "and the last row (indices 3, 7, 11, 15) is 0 0 0 1";

class Collector {
 public:
  Collector(ObjectPredictionFile* file, std::size_t max_problems)
      : problems_(file->problems, file->problems_dropped, file->errors_dropped, max_problems) {}
  void Add(Severity severity, int line, std::string where, std::string_view text,
           std::string message, std::string hint) {
    const bool is_error = severity == Severity::kError;
    if (!problems_.Admit(is_error)) return;
    problems_.Add({severity, line, std::move(where), SanitizedUtf8(text, kMaxTextChars),
                   std::move(message), std::move(hint)},
                  is_error);
  }

 private:
  CappedProblems<ObjectPredictionProblem> problems_;
};

// The same (rescan, instance) twice: error naming both places.
class DuplicateCheck {
 public:
  // Returns the first place if `key` was seen before.
  std::optional<std::string> Seen(const std::string& rescan, int instance,
                                  const std::string& where) {
    const auto [it, inserted] = first_.emplace(std::make_pair(rescan, instance), where);
    if (inserted) return std::nullopt;
    return it->second;
  }

 private:
  std::map<std::pair<std::string, int>, std::string> first_;
};

std::string Quote(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.9g", value);
  return buffer;
}

// Builds the transform from 7 (quaternion + translation) or 16 (column-major) finite numbers;
// problems go to `add` (severity, message, hint). nullopt on error.
template <typename Add>
std::optional<Eigen::Matrix4d> TransformOf(const std::vector<double>& numbers, bool quaternion,
                                           std::size_t* normalised, Add&& add) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (quaternion) {
    Eigen::Quaterniond q(numbers[0], numbers[1], numbers[2], numbers[3]);
    const double norm = q.norm();
    if (norm < 0.5 || norm > 2.0) {
      add(Severity::kError, "quaternion norm " + Quote(norm) + " is far from 1",
          "the quaternion order is qw qx qy qz (scalar first); check the column order");
      return std::nullopt;
    }
    if (std::abs(norm - 1.0) > 1e-3) {
      add(Severity::kWarning, "quaternion norm " + Quote(norm) + " is not 1: normalised",
          "write unit quaternions with enough digits");
      ++*normalised;
    }
    q.normalize();
    m.topLeftCorner<3, 3>() = q.toRotationMatrix();
    m.topRightCorner<3, 1>() = Eigen::Vector3d(numbers[4], numbers[5], numbers[6]);
    return m;
  }
  std::array<double, 16> values{};
  for (int i = 0; i < 16; ++i) values[i] = numbers[i];
  m = MatrixFromColumnMajor(values);
  const bool last_row_ok = std::abs(m(3, 0)) < 1e-6 && std::abs(m(3, 1)) < 1e-6 &&
                           std::abs(m(3, 2)) < 1e-6 && std::abs(m(3, 3) - 1) < 1e-6;
  if (!last_row_ok) {
    const bool row_major = std::abs(values[12]) < 1e-9 && std::abs(values[13]) < 1e-9 &&
                           std::abs(values[14]) < 1e-9 && std::abs(values[15] - 1) < 1e-6;
    add(Severity::kError,
        "the last matrix row (numbers 4, 8, 12, 16) is " + Quote(values[3]) + " " +
            Quote(values[7]) + " " + Quote(values[11]) + " " + Quote(values[15]) + ", not 0 0 0 1" +
            (row_major ? " (the matrix looks row-major)" : ""),
        kMatrixHint);
    return std::nullopt;
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const double deviation = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (deviation > 1e-3 || r.determinant() <= 0) {
    add(Severity::kError,
        "the rotation part is not a rotation: |R^T R - I| = " + Quote(deviation) +
            ", det = " + Quote(r.determinant()),
        kMatrixHint);
    return std::nullopt;
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  m.topLeftCorner<3, 3>() = svd.matrixU() * svd.matrixV().transpose();
  return m;
}

void ParseText(std::string_view contents, ObjectPredictionFile* file, Collector* problems) {
  DuplicateCheck duplicates;
  LineCursor lines(contents);
  std::string_view line;
  std::vector<std::string_view> tokens;
  while (lines.Next(line)) {
    const int line_number = lines.line_number();
    ++file->lines;
    SplitBlanks(line, tokens);
    if (tokens.empty() || tokens[0].front() == '#') {
      ++file->comment_lines;
      continue;
    }
    const std::string where = "line " + std::to_string(line_number);
    auto add = [&](Severity severity, std::string message, std::string hint) {
      problems->Add(severity, line_number, where, line, std::move(message), std::move(hint));
    };
    if (tokens.size() != 9 && tokens.size() != 18) {
      add(Severity::kError, std::to_string(tokens.size()) + " columns, expected 9 or 18",
          kColumnsHint);
      continue;
    }
    ObjectPrediction record;
    record.rescan = std::string(tokens[0]);
    record.line = line_number;
    record.where = where;
    if (const std::optional<int> id = ParseNonNegativeInt(tokens[1])) {
      record.instance = *id;
    } else {
      add(Severity::kError,
          "instance id \"" + std::string(tokens[1]) + "\" is not a non-negative integer",
          "the second column is the integer instance id of the reference scan "
          "(3RScan.json's instance_reference)");
      continue;
    }
    std::vector<double> numbers;
    bool bad_number = false;
    for (std::size_t i = 2; i < tokens.size(); ++i) {
      const auto value = ParseDouble(tokens[i]);
      if (!value) {
        add(Severity::kError,
            "column " + std::to_string(i + 1) + ": \"" + SanitizedUtf8(tokens[i], kMaxTextChars) +
                "\" is not a number",
            "numbers use a dot as the decimal separator, e.g. 0.25 or -1.5e-3");
        bad_number = true;
        break;
      }
      numbers.push_back(*value);
    }
    if (bad_number) continue;
    if (const auto first = duplicates.Seen(record.rescan, record.instance, where)) {
      add(Severity::kError,
          "the prediction for re-scan \"" + record.rescan + "\" instance " +
              std::to_string(record.instance) + " appears twice: " + *first + " and " + where,
          "keep one line per (rescan, instance)");
      continue;
    }
    bool finite = true;
    for (const double v : numbers) finite = finite && std::isfinite(v);
    if (!finite) {
      file->non_finite.push_back(record);
      continue;
    }
    const auto transform = TransformOf(numbers, tokens.size() == 9, &file->normalised, add);
    if (!transform) continue;
    record.rescan_from_reference = *transform;
    file->records.push_back(std::move(record));
  }
}

std::string DumpTruncated(const json& value) { return SanitizedUtf8(value.dump(), kMaxTextChars); }

constexpr const char* kJsonHint = "see docs/FORMATS.md, \"Object predictions\"";

void AddJsonError(Collector* problems, const std::string& where, const json& value,
                  std::string message, std::string hint = kJsonHint) {
  problems->Add(Severity::kError, 0, where, DumpTruncated(value), std::move(message),
                std::move(hint));
}

// The 16 numbers of "transform", or the 4 of "quaternion" then the 3 of "translation";
// nullopt (with the problem added) when one is missing or not a number.
std::optional<std::vector<double>> PoseNumbers(const json& entry, const std::string& where,
                                               bool has_matrix, Collector* problems) {
  std::vector<double> numbers;
  bool ok = true;
  auto collect = [&](const char* key, std::size_t count) {
    const auto it = entry.find(key);
    if (it == entry.end() || !it->is_array() || it->size() != count) {
      AddJsonError(
          problems, where + "/" + key, entry,
          std::string("expected \"") + key + "\" with " + std::to_string(count) + " numbers");
      ok = false;
      return;
    }
    for (std::size_t k = 0; k < count; ++k) {
      if (!(*it)[k].is_number()) {
        AddJsonError(problems, where + "/" + key + "/" + std::to_string(k), (*it)[k],
                     "\"" + DumpTruncated((*it)[k]) + "\" is not a number");
        ok = false;
        return;
      }
      numbers.push_back((*it)[k].get<double>());
    }
  };
  if (has_matrix) {
    collect("transform", 16);
  } else {
    collect("quaternion", 4);
    if (ok) collect("translation", 3);
  }
  if (!ok) return std::nullopt;
  return numbers;
}

// One entry of a scan's "instances": a record, a non-finite record, or problems.
void ParseJsonInstance(const json& entry, const std::string& rescan, const std::string& where,
                       DuplicateCheck& duplicates, ObjectPredictionFile* file,
                       Collector* problems) {
  if (!entry.is_object()) {
    AddJsonError(problems, where, entry, "expected an object");
    return;
  }
  ObjectPrediction record;
  record.rescan = rescan;
  record.where = where;
  const auto instance = entry.find("instance");
  if (instance == entry.end() || !instance->is_number_integer() || instance->get<long long>() < 0 ||
      instance->get<long long>() > 999999999) {
    AddJsonError(
        problems, where + "/instance", entry, "expected \"instance\", a non-negative integer id",
        "the integer instance id of the reference scan (3RScan.json's instance_reference)");
    return;
  }
  record.instance = instance->get<int>();
  const bool has_matrix = entry.contains("transform");
  const bool has_quaternion = entry.contains("quaternion") || entry.contains("translation");
  if (has_matrix == has_quaternion) {
    AddJsonError(
        problems, where, entry,
        "expected either \"transform\" (16 numbers) or \"quaternion\" and \"translation\"");
    return;
  }
  if (const auto first = duplicates.Seen(record.rescan, record.instance, where)) {
    AddJsonError(problems, where, entry,
                 "the prediction for re-scan \"" + record.rescan + "\" instance " +
                     std::to_string(record.instance) + " appears twice: " + *first + " and " +
                     where,
                 "keep one entry per (rescan, instance)");
    return;
  }
  if (has_matrix && entry["transform"].is_null()) {
    file->non_finite.push_back(record);
    return;
  }
  const std::optional<std::vector<double>> numbers =
      PoseNumbers(entry, where, has_matrix, problems);
  if (!numbers) return;
  auto add = [&](Severity severity, std::string message, std::string hint) {
    problems->Add(severity, 0, where, DumpTruncated(entry), std::move(message), std::move(hint));
  };
  const auto transform = TransformOf(*numbers, !has_matrix, &file->normalised, add);
  if (!transform) return;
  record.rescan_from_reference = *transform;
  file->records.push_back(std::move(record));
}

void ParseJson(std::string_view contents, ObjectPredictionFile* file, Collector* problems) {
  json document;
  try {
    document = json::parse(contents);
  } catch (const json::exception& e) {  // syntax, and numbers such as 1e400
    problems->Add(Severity::kError, 0, "", "", std::string("not valid JSON: ") + e.what(),
                  kJsonHint);
    return;
  }
  const auto scans = document.find("scans");
  if (scans == document.end() || !scans->is_array()) {
    AddJsonError(problems, "/scans", document, "expected an array \"scans\" at the top level");
    return;
  }
  DuplicateCheck duplicates;
  for (std::size_t s = 0; s < scans->size(); ++s) {
    const json& scan = (*scans)[s];
    const std::string scan_path = "/scans/" + std::to_string(s);
    if (!scan.is_object()) {
      AddJsonError(problems, scan_path, scan, "expected an object");
      continue;
    }
    const auto rescan = scan.find("rescan");
    if (rescan == scan.end() || !rescan->is_string() || rescan->get<std::string>().empty()) {
      AddJsonError(problems, scan_path + "/rescan", scan,
                   "expected the re-scan id as a non-empty string");
      continue;
    }
    const auto instances = scan.find("instances");
    if (instances == scan.end() || !instances->is_array()) {
      AddJsonError(problems, scan_path + "/instances", scan, "expected an array \"instances\"");
      continue;
    }
    for (std::size_t i = 0; i < instances->size(); ++i) {
      ParseJsonInstance((*instances)[i], rescan->get<std::string>(),
                        scan_path + "/instances/" + std::to_string(i), duplicates, file, problems);
    }
  }
}

}  // namespace

std::size_t ObjectPredictionFile::error_count() const {
  std::size_t count = 0;
  for (const auto& problem : problems) count += problem.severity == Severity::kError ? 1 : 0;
  return count + errors_dropped;
}

std::size_t ObjectPredictionFile::warning_count() const {
  std::size_t count = 0;
  for (const auto& problem : problems) count += problem.severity == Severity::kWarning ? 1 : 0;
  return count + problems_dropped - errors_dropped;
}

ObjectPredictionFile ParseObjectPredictions(std::string_view contents, std::string_view name,
                                            std::size_t max_problems) {
  ObjectPredictionFile file;
  file.name = std::string(name);
  if (contents.starts_with("\xEF\xBB\xBF")) contents.remove_prefix(3);
  Collector problems(&file, max_problems);
  const std::size_t first = contents.find_first_not_of(" \t\r\n");
  file.json = first != std::string_view::npos && contents[first] == '{';
  if (file.json) {
    ParseJson(contents, &file, &problems);
  } else {
    ParseText(contents, &file, &problems);
  }
  return file;
}

Expected<ObjectPredictionFile> ReadObjectPredictions(const std::filesystem::path& path,
                                                     std::size_t max_problems) {
  Expected<std::string> contents = ReadFile(path);
  if (!contents) return contents.error();
  return ParseObjectPredictions(*contents, path.string(), max_problems);
}

std::string FormatObjectPredictions(const std::vector<ObjectPrediction>& predictions) {
  std::string out = "# rescan_id instance_id m0..m15 (4x4 rescan_from_reference, column-major)\n";
  char buffer[32];
  for (const ObjectPrediction& p : predictions) {
    out += p.rescan + " " + std::to_string(p.instance);
    for (const double v : ColumnMajorValues(p.rescan_from_reference)) {
      std::snprintf(buffer, sizeof buffer, " %.17g", v);
      out += buffer;
    }
    out += "\n";
  }
  return out;
}

Status WriteObjectPredictions(const std::filesystem::path& path,
                              const std::vector<ObjectPrediction>& predictions) {
  return WriteFileAtomically(path, FormatObjectPredictions(predictions));
}

std::string DescribeProblem(const ObjectPredictionProblem& problem) {
  std::string out = problem.where.empty() ? "" : problem.where + ": ";
  out += problem.severity == Severity::kWarning ? "warning: " : "";
  out += problem.message;
  if (!problem.text.empty()) out += " [" + problem.text + "]";
  if (!problem.hint.empty()) out += " (" + problem.hint + ")";
  return out;
}

}  // namespace rio10
