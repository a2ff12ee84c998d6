#include "eval/formats/stats_table.h"

#include <charconv>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

namespace rio10 {
namespace {

constexpr std::string_view kHeader =
    "frame\tNSSD\tNCCOEFF\tSemanticChange\tGeometricChange\tVoL\tContext\tPoseNovelity";

std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

bool ParseNumber(std::string_view text, double* value) {
  if (text == "nan" || text == "-nan") {
    *value = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  const char* begin = text.data();
  if (!text.empty() && text[0] == '+') ++begin;
  const auto [end, ec] = std::from_chars(begin, text.data() + text.size(), *value);
  return ec == std::errc() && end == text.data() + text.size();
}

std::string Where(std::string_view name, int line) {
  return std::string(name) + ":" + std::to_string(line) + ": ";
}

}  // namespace

std::string_view StatsHeader() { return kHeader; }

Expected<StatsTable> ParseStatsTable(std::string_view contents, std::string_view name) {
  if (contents.substr(0, 3) == "\xEF\xBB\xBF") contents.remove_prefix(3);
  StatsTable table;
  table.name = std::string(name);
  const auto expected_header = SplitFields(kHeader);
  int line_number = 0;
  bool header_seen = false;
  std::size_t pos = 0;
  while (pos < contents.size()) {
    std::size_t end = contents.find('\n', pos);
    if (end == std::string_view::npos) end = contents.size();
    std::string_view line = contents.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const auto fields = SplitFields(line);
    if (fields.empty()) continue;
    if (!header_seen) {
      if (fields != expected_header) {
        return Error{Where(name, line_number) + "expected the stats.txt header '" +
                     std::string(kHeader) + "' (tab separated), found '" +
                     std::string(line.substr(0, 160)) + "'"};
      }
      header_seen = true;
      continue;
    }
    if (fields.size() != 8) {
      return Error{Where(name, line_number) + "expected 8 columns (frame and 7 values), found " +
                   std::to_string(fields.size()) + ": '" + std::string(line.substr(0, 120)) + "'"};
    }
    std::string why;
    const auto frame = ParseFrameId(fields[0], &why);
    if (!frame) {
      return Error{Where(name, line_number) + "bad frame id '" + std::string(fields[0]) +
                   "': " + why};
    }
    double values[7];
    for (int c = 0; c < 7; ++c) {
      if (!ParseNumber(fields[c + 1], &values[c])) {
        return Error{Where(name, line_number) + "column " + std::string(expected_header[c + 1]) +
                     ": not a number: '" + std::string(fields[c + 1]) + "'"};
      }
    }
    StatsRow row;
    row.frame = *frame;
    row.line = line_number;
    row.stats =
        ChangeStats{values[0], values[1], values[2], values[3], values[4], values[5], values[6]};
    const auto [it, inserted] = table.index.emplace(*frame, table.rows.size());
    if (!inserted) {
      return Error{Where(name, line_number) + "frame " + frame->ToString() +
                   " is listed twice (first on line " +
                   std::to_string(table.rows[it->second].line) + ")"};
    }
    table.rows.push_back(row);
  }
  if (!header_seen) return Error{std::string(name) + ": empty file, expected a stats.txt header"};
  return table;
}

Expected<StatsTable> ReadStatsTable(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path.string() + ": cannot open the stats file"};
  std::ostringstream contents;
  contents << in.rdbuf();
  if (in.bad()) return Error{path.string() + ": read error"};
  return ParseStatsTable(contents.str(), path.string());
}

}  // namespace rio10
