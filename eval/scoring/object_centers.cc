#include "eval/scoring/object_centers.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

#include "metrics/base/file_io.h"
#include "metrics/base/problem_list.h"
#include "metrics/base/text_parse.h"
#include "render/mesh_io.h"

namespace rio10 {
Expected<ObjectCenters> ParseObjectCenters(std::string_view contents, std::string_view name) {
  ObjectCenters centers;
  std::map<std::pair<std::string, int>, int> line_of;
  LineCursor lines(contents);
  std::string_view line;
  std::vector<std::string_view> tokens;
  while (lines.Next(line)) {
    const int line_number = lines.line_number();
    SplitBlanks(line, tokens);
    if (tokens.empty() || tokens[0].front() == '#') continue;
    const std::string where = std::string(name) + ":" + std::to_string(line_number) + ": ";
    const std::string quoted = Quoted(line.substr(0, 120));
    if (tokens.size() != 5) {
      return Error{where + std::to_string(tokens.size()) +
                   " columns, expected `scan_id instance_id cx cy cz`: " + quoted};
    }
    const std::optional<int> instance_id = ParseNonNegativeInt(tokens[1]);
    if (!instance_id) {
      return Error{where + "instance id \"" + std::string(tokens[1]) +
                   "\" is not a non-negative integer"};
    }
    const int instance = *instance_id;
    Eigen::Vector3d centre;
    for (int k = 0; k < 3; ++k) {
      const std::string_view token = tokens[2 + k];
      const std::optional<double> value = ParseDouble(token);
      if (!value || !std::isfinite(*value)) {
        return Error{where + "\"" + std::string(token) + "\" is not a finite number"};
      }
      centre[k] = *value;
    }
    const auto key = std::make_pair(std::string(tokens[0]), instance);
    if (const auto [it, inserted] = line_of.emplace(key, line_number); !inserted) {
      return Error{where + "scan \"" + key.first + "\" instance " + std::to_string(instance) +
                   " already has a centre on line " + std::to_string(it->second)};
    }
    centers[key] = centre;
  }
  return centers;
}

Expected<ObjectCenters> ReadObjectCenters(const std::filesystem::path& path) {
  Expected<std::string> contents = ReadFile(path);
  if (!contents) return contents.error();
  return ParseObjectCenters(*contents, path.string());
}

std::string FormatObjectCenters(const ObjectCenters& centers) {
  std::string out = "# scan_id instance_id cx cy cz (reference-scan coordinates, metres)\n";
  char buffer[128];
  for (const auto& [key, c] : centers) {
    std::snprintf(buffer, sizeof buffer, " %d %.17g %.17g %.17g\n", key.second, c.x(), c.y(),
                  c.z());
    out += key.first + buffer;
  }
  return out;
}

Status WriteObjectCenters(const std::filesystem::path& path, const ObjectCenters& centers) {
  return WriteFileAtomically(path, FormatObjectCenters(centers));
}

Expected<std::map<int, Eigen::Vector3d>> CentersFromLabelsPly(const std::filesystem::path& path) {
  const auto labels = ReadPlyLabels(path);
  if (!labels.ok()) return labels.error();
  std::map<int, std::pair<Eigen::Vector3d, Eigen::Vector3d>> boxes;  // instance -> (min, max)
  for (std::size_t i = 0; i < labels->positions.size(); ++i) {
    const int instance = labels->instance_ids[i];
    if (instance == 0) continue;
    const Eigen::Vector3d p = labels->positions[i].cast<double>();
    const auto [it, inserted] = boxes.emplace(instance, std::make_pair(p, p));
    if (!inserted) {
      it->second.first = it->second.first.cwiseMin(p);
      it->second.second = it->second.second.cwiseMax(p);
    }
  }
  std::map<int, Eigen::Vector3d> centers;
  for (const auto& [instance, box] : boxes) centers[instance] = 0.5 * (box.first + box.second);
  return centers;
}

}  // namespace rio10
