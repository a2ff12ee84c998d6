#include "eval/formats/stats_shard_file.h"

#include <cstdint>
#include <cstdio>

#include "eval/formats/stats_writer.h"
#include "metrics/base/file_io.h"
#include "metrics/base/text_parse.h"

namespace rio10 {
namespace {

constexpr std::string_view kShardKey = "rio10 stats shard";

std::string Line(std::string_view key, std::string_view value) {
  return "# " + std::string(key) + ": " + std::string(value) + "\n";
}

bool ParseSize(std::string_view text, std::size_t& value) {
  if (text.empty()) return false;
  value = 0;
  for (const char c : text) {
    if (c < '0' || c > '9' || value > (SIZE_MAX - 9) / 10) return false;
    value = value * 10 + static_cast<std::size_t>(c - '0');
  }
  return true;
}

// "K/N" with 0 <= K < N.
bool ParseIndexOfCount(std::string_view text, int& index, int& count) {
  const std::size_t slash = text.find('/');
  std::size_t k = 0, n = 0;
  if (slash == std::string_view::npos || !ParseSize(text.substr(0, slash), k) ||
      !ParseSize(text.substr(slash + 1), n) || n == 0 || k >= n || n > 1000000) {
    return false;
  }
  index = static_cast<int>(k);
  count = static_cast<int>(n);
  return true;
}

// "B E of T" with B <= E <= T.
bool ParseRange(std::string_view text, StatsShardHeader& header) {
  std::vector<std::string_view> words;
  SplitBlanks(text, words);
  return words.size() == 4 && words[2] == "of" && ParseSize(words[0], header.begin) &&
         ParseSize(words[1], header.end) && ParseSize(words[3], header.total) &&
         header.begin <= header.end && header.end <= header.total;
}

}  // namespace

std::string FormatStatsShardHeader(const StatsShardHeader& header) {
  std::string text =
      Line(kShardKey, std::to_string(header.index) + "/" + std::to_string(header.count));
  text += Line("frames", std::to_string(header.begin) + " " + std::to_string(header.end) + " of " +
                             std::to_string(header.total));
  text += Line("first-frame", header.first_frame.empty() ? "-" : header.first_frame);
  text += Line("last-frame", header.last_frame.empty() ? "-" : header.last_frame);
  for (const auto& [key, value] : header.inputs) text += Line(key, value);
  text += Line("fingerprint", header.fingerprint);
  return text;
}

Expected<StatsShardHeader> ParseStatsShardHeader(std::string_view preamble, std::string_view name) {
  StatsShardHeader header;
  bool has_shard = false, has_frames = false, has_first = false, has_last = false;
  LineCursor lines(preamble);
  std::string_view line;
  while (lines.Next(line)) {
    const std::string where = std::string(name) + ":" + std::to_string(lines.line_number()) + ": ";
    const std::size_t colon = line.find(": ");
    if (line.substr(0, 2) != "# " || colon == std::string_view::npos) {
      return Error{where + "expected a shard header line '# key: value', found '" +
                   std::string(line.substr(0, 120)) + "'"};
    }
    const std::string_view key = line.substr(2, colon - 2);
    const std::string_view value = line.substr(colon + 2);
    bool good = true;
    if (key == kShardKey) {
      good = ParseIndexOfCount(value, header.index, header.count);
      has_shard = true;
    } else if (key == "frames") {
      good = ParseRange(value, header);
      has_frames = true;
    } else if (key == "first-frame") {
      header.first_frame = value == "-" ? "" : std::string(value);
      has_first = true;
    } else if (key == "last-frame") {
      header.last_frame = value == "-" ? "" : std::string(value);
      has_last = true;
    } else if (key == "fingerprint") {
      header.fingerprint = std::string(value);
    } else {
      header.inputs.emplace_back(std::string(key), std::string(value));
    }
    if (!good) {
      return Error{where + "bad value '" + std::string(value.substr(0, 80)) + "' for '" +
                   std::string(key) + "' (expected " +
                   (key == kShardKey ? "K/N with 0 <= K < N" : "B E of T with B <= E <= T") + ")"};
    }
  }
  if (!has_shard) {
    return Error{std::string(name) + ": not a shard file of `rio10 stats --shard` (no '# " +
                 std::string(kShardKey) + ": K/N' line)"};
  }
  if (!has_frames || !has_first || !has_last || header.fingerprint.empty()) {
    return Error{std::string(name) +
                 ": incomplete shard header (needs frames, first-frame, last-frame and "
                 "fingerprint lines)"};
  }
  return header;
}

Expected<StatsShardFile> ReadStatsShardFile(const std::filesystem::path& path) {
  auto contents = ReadFile(path);
  if (!contents) return contents.error();
  StatsShardFile file;
  file.path = path;
  auto header = ParseStatsShardHeader(StatsPreamble(*contents), path.string());
  if (!header) return header.error();
  file.header = std::move(*header);
  auto rows = ReadStatsRowLines(*contents, path.string());
  if (!rows) return rows.error();
  file.rows = std::move(*rows);
  return file;
}

}  // namespace rio10
