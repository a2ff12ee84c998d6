#include "eval/formats/stats_table.h"

#include "metrics/base/file_io.h"
#include "metrics/base/text_parse.h"

#include <charconv>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

namespace rio10 {
namespace {

constexpr std::string_view kHeader =
    "frame\tNSSD\tNCCOEFF\tSemanticChange\tGeometricChange\tVoL\tContext\tPoseNovelity";

// Python writes NaN as "nan" (and some writers "-nan"): both read as the same quiet NaN.
bool ParseNumber(std::string_view text, double* value) {
  if (text == "nan" || text == "-nan") {
    *value = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  return ParseDouble(text, *value) == NumberStatus::kOk;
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
  const auto expected_header = SplitBlanks(kHeader);
  bool header_seen = false;
  LineCursor lines(contents);
  std::string_view line;
  std::vector<std::string_view> fields;
  while (lines.Next(line)) {
    const int line_number = lines.line_number();
    SplitBlanks(line, fields);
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
  Expected<std::string> contents = ReadFile(path);
  if (!contents) return contents.error();
  return ParseStatsTable(*contents, path.string());
}

}  // namespace rio10
