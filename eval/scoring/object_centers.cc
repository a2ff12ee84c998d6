#include "eval/scoring/object_centers.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

#include "metrics/base/file_io.h"
#include "render/mesh_io.h"

namespace rio10 {
namespace {

std::vector<std::string_view> Tokens(std::string_view line) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
  return tokens;
}

}  // namespace

Expected<ObjectCenters> ParseObjectCenters(std::string_view contents, std::string_view name) {
  ObjectCenters centers;
  std::map<std::pair<std::string, int>, int> line_of;
  int line_number = 0;
  std::size_t pos = 0;
  while (pos < contents.size()) {
    std::size_t end = contents.find('\n', pos);
    if (end == std::string_view::npos) end = contents.size();
    std::string_view line = contents.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const auto tokens = Tokens(line);
    if (tokens.empty() || tokens[0].front() == '#') continue;
    const std::string where = std::string(name) + ":" + std::to_string(line_number) + ": ";
    std::string quoted(1, '"');  // built stepwise: GCC 12 -Wrestrict misfires on "x" + string
    quoted.append(line.substr(0, 120)).push_back('"');
    if (tokens.size() != 5) {
      return Error{where + std::to_string(tokens.size()) +
                   " columns, expected `scan_id instance_id cx cy cz`: " + quoted};
    }
    int instance = 0;
    const auto [iptr, iec] =
        std::from_chars(tokens[1].data(), tokens[1].data() + tokens[1].size(), instance);
    if (iec != std::errc() || iptr != tokens[1].data() + tokens[1].size() || instance < 0) {
      return Error{where + "instance id \"" + std::string(tokens[1]) +
                   "\" is not a non-negative integer"};
    }
    Eigen::Vector3d centre;
    for (int k = 0; k < 3; ++k) {
      const std::string_view token = tokens[2 + k];
      double value = 0;
      const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
      if (ec != std::errc() || ptr != token.data() + token.size() || !std::isfinite(value)) {
        return Error{where + "\"" + std::string(token) + "\" is not a finite number"};
      }
      centre[k] = value;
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
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path.string() + ": cannot open the file"};
  std::stringstream buffer;
  buffer << in.rdbuf();
  return ParseObjectCenters(buffer.str(), path.string());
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
