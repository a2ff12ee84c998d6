#include "eval/formats/stats_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "eval/formats/python_round.h"
#include "eval/formats/stats_table.h"
#include "metrics/base/file_io.h"

namespace rio10 {
namespace fs = std::filesystem;

namespace {

// Validates `contents` as a stats table and collects each row's line verbatim (with '\n').
Status CollectRows(const std::string& contents, const fs::path& path,
                   std::map<FrameId, std::string>* rows) {
  auto table = ParseStatsTable(contents, path.string());
  if (!table) return table.error();
  std::vector<std::string> lines;
  std::size_t begin = 0;
  while (begin < contents.size()) {
    std::size_t end = contents.find('\n', begin);
    if (end == std::string::npos) end = contents.size();
    std::string line = contents.substr(begin, end - begin);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line + "\n");
    begin = end + 1;
  }
  for (const StatsRow& row : table->rows) {
    const std::size_t index = static_cast<std::size_t>(row.line - 1);
    if (index >= lines.size()) return Error{path.string() + ": internal line mismatch"};
    // Normalise the separators to single tabs; keep the numbers as written.
    std::istringstream fields(lines[index]);
    std::string field, normalised;
    while (fields >> field) normalised += (normalised.empty() ? "" : "\t") + field;
    (*rows)[row.frame] = normalised + "\n";
  }
  return OkStatus();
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

Expected<StatsWriter> StatsWriter::Open(const fs::path& out_path) {
  StatsWriter writer;
  writer.out_path_ = out_path;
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
      if (auto s = WriteFileAtomically(writer.partial_path_, StatsHeaderLine()); !s) {
        return s.error();
      }
    } else if (auto s = CollectRows(text, writer.partial_path_, &writer.rows_); !s) {
      return s.error();
    }
    return writer;
  }
  if (fs::exists(out_path, ec)) {
    auto contents = ReadFile(out_path);
    if (!contents) return contents.error();
    if (auto s = CollectRows(*contents, out_path, &writer.rows_); !s) return s.error();
  }
  std::string start = StatsHeaderLine();
  for (const auto& [frame, line] : writer.rows_) start += line;
  if (auto s = WriteFileAtomically(writer.partial_path_, start); !s) return s.error();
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
  std::string contents = StatsHeaderLine();
  for (const auto& [frame, line] : rows_) contents += line;
  if (auto s = WriteFileAtomically(out_path_, contents); !s) return s;
  std::error_code ec;
  fs::remove(partial_path_, ec);
  if (ec) return Error{partial_path_.string() + ": cannot remove: " + ec.message()};
  return OkStatus();
}

}  // namespace rio10
