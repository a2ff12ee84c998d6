#include "eval/formats/stats_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "eval/formats/python_round.h"
#include "eval/formats/stats_table.h"
#include "metrics/base/file_io.h"

namespace rio10 {
namespace fs = std::filesystem;

namespace {

// Checks that an existing file starts with the preamble of this run.
Status CheckPreamble(std::string_view contents, std::string_view preamble, const fs::path& path) {
  const std::string_view found = StatsPreamble(contents);
  if (found == preamble) return OkStatus();
  if (preamble.empty()) {
    return Error{path.string() +
                 ": starts with '#' lines (a shard file of `rio10 stats --shard`?); combine shards "
                 "with `rio10 stats --merge` or choose another --out"};
  }
  return Error{path.string() +
               ": was written for other inputs, options or another shard (its '#' header lines "
               "differ from this run's); remove it to start over"};
}

Status WriteAllAndSync(int fd, std::string_view data, const fs::path& path) {
  while (!data.empty()) {
    const ssize_t n = ::write(fd, data.data(), data.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return Error{path.string() + ": write failed: " + std::strerror(errno)};
    }
    data.remove_prefix(static_cast<std::size_t>(n));
  }
  if (::fsync(fd) != 0) return Error{path.string() + ": fsync failed: " + std::strerror(errno)};
  return OkStatus();
}

}  // namespace

std::string_view StatsPreamble(std::string_view contents) {
  std::size_t end = 0;
  while (end < contents.size() && contents[end] == '#') {
    const std::size_t newline = contents.find('\n', end);
    if (newline == std::string_view::npos) break;  // a torn '#' line is not part of it
    end = newline + 1;
  }
  return contents.substr(0, end);
}

Expected<std::map<FrameId, std::string>> ReadStatsRowLines(std::string_view contents,
                                                           const std::string& name) {
  // The preamble's lines become empty lines, so the parser's line numbers stay the file's.
  const std::string_view preamble = StatsPreamble(contents);
  std::string text(static_cast<std::size_t>(std::count(preamble.begin(), preamble.end(), '\n')),
                   '\n');
  text += contents.substr(preamble.size());
  auto table = ParseStatsTable(text, name);
  if (!table) return table.error();
  std::vector<std::string_view> lines;
  const std::string_view all(text);
  std::size_t begin = 0;
  while (begin < all.size()) {
    std::size_t end = all.find('\n', begin);
    if (end == std::string_view::npos) end = all.size();
    lines.push_back(all.substr(begin, end - begin));
    begin = end + 1;
  }
  std::map<FrameId, std::string> rows;
  for (const StatsRow& row : table->rows) {
    const std::size_t index = static_cast<std::size_t>(row.line - 1);
    if (index >= lines.size()) return Error{name + ": internal line mismatch"};
    // Normalise the separators to single tabs; keep the numbers as written.
    std::istringstream fields{std::string(lines[index])};
    std::string field, normalised;
    while (fields >> field) normalised += (normalised.empty() ? "" : "\t") + field;
    rows[row.frame] = normalised + "\n";
  }
  return rows;
}

std::string StatsFileText(std::string_view preamble,
                          const std::map<FrameId, std::string>& row_lines) {
  std::string contents(preamble);
  contents += StatsHeaderLine();
  for (const auto& [frame, line] : row_lines) contents += line;
  return contents;
}

std::string StatsHeaderLine() { return std::string(StatsHeader()) + "\n"; }

std::string FormatStatsRow(const FrameId& frame, const ChangeStats& s) {
  std::string line = frame.ToString();
  for (const double value : {s.nssd, s.nccoeff, s.semantic_change, s.geometric_change, s.vol,
                             s.context, s.pose_novelty}) {
    line += '\t';
    line += PythonRoundRepr(value, 3);
  }
  line += '\n';
  return line;
}

Expected<StatsWriter> StatsWriter::Open(const fs::path& out_path, std::string preamble) {
  if (StatsPreamble(preamble) != preamble) {
    throw std::invalid_argument("StatsWriter::Open: the preamble must be whole '#' lines");
  }
  StatsWriter writer;
  writer.out_path_ = out_path;
  writer.preamble_ = std::move(preamble);
  writer.partial_path_ = fs::path(out_path.string() + ".partial");
  std::error_code ec;
  if (fs::exists(writer.partial_path_, ec)) {
    auto contents = ReadFile(writer.partial_path_);
    if (!contents) return contents.error();
    std::string text = std::move(*contents);
    const std::size_t last_newline = text.rfind('\n');
    const std::size_t keep = last_newline == std::string::npos ? 0 : last_newline + 1;
    if (keep != text.size()) {  // a torn last line from a run that died mid-write
      text.resize(keep);
      writer.repaired_torn_line_ = true;
      fs::resize_file(writer.partial_path_, keep, ec);
      if (ec) return Error{writer.partial_path_.string() + ": cannot truncate: " + ec.message()};
    }
    if (text.empty()) {  // died before the header was complete
      if (auto s = WriteFileAtomically(writer.partial_path_, StatsFileText(writer.preamble_, {}));
          !s) {
        return s.error();
      }
      return writer;
    }
    if (auto s = CheckPreamble(text, writer.preamble_, writer.partial_path_); !s) return s.error();
    auto rows = ReadStatsRowLines(text, writer.partial_path_.string());
    if (!rows) return rows.error();
    writer.rows_ = std::move(*rows);
    return writer;
  }
  if (fs::exists(out_path, ec)) {
    auto contents = ReadFile(out_path);
    if (!contents) return contents.error();
    if (auto s = CheckPreamble(*contents, writer.preamble_, out_path); !s) return s.error();
    auto rows = ReadStatsRowLines(*contents, out_path.string());
    if (!rows) return rows.error();
    writer.rows_ = std::move(*rows);
  }
  if (auto s =
          WriteFileAtomically(writer.partial_path_, StatsFileText(writer.preamble_, writer.rows_));
      !s) {
    return s.error();
  }
  return writer;
}

Status StatsWriter::Append(const std::vector<std::pair<FrameId, ChangeStats>>& rows) {
  if (rows.empty()) return OkStatus();
  std::string batch;
  for (const auto& [frame, stats] : rows) {
    if (rows_.count(frame)) {
      return Error{partial_path_.string() + ": frame " + frame.ToString() + " already written"};
    }
    batch += FormatStatsRow(frame, stats);
  }
  const int fd = ::open(partial_path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) return Error{partial_path_.string() + ": cannot open: " + std::strerror(errno)};
  const Status written = WriteAllAndSync(fd, batch, partial_path_);
  ::close(fd);
  if (!written) return written;
  for (const auto& [frame, stats] : rows) rows_[frame] = FormatStatsRow(frame, stats);
  return OkStatus();
}

Status StatsWriter::Finish() {
  if (auto s = WriteFileAtomically(out_path_, StatsFileText(preamble_, rows_)); !s) return s;
  std::error_code ec;
  fs::remove(partial_path_, ec);
  if (ec) return Error{partial_path_.string() + ": cannot remove: " + ec.message()};
  return OkStatus();
}

}  // namespace rio10
