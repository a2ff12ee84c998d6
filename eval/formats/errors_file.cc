#include "eval/formats/errors_file.h"
#include "metrics/base/file_io.h"

#include <charconv>
#include <cstdio>
#include <unordered_map>

namespace rio10 {

namespace {

std::string ShortestNumber(double value) {
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return ec == std::errc() ? std::string(buffer, end) : "nan";
}

}  // namespace

std::string FormatErrorsFile(const std::vector<FrameErrors>& errors) {
  std::string text;
  text.reserve(errors.size() * 64);
  for (const FrameErrors& e : errors) {
    text += e.frame.ToString() + " " + ShortestNumber(e.dt_m) + " " + ShortestNumber(e.dr_deg) +
            " " + ShortestNumber(e.dcre) + "\n";
  }
  return text;
}

Expected<std::vector<FrameErrors>> ParseErrorsFile(std::string_view text, const std::string& name) {
  std::vector<FrameErrors> errors;
  std::unordered_map<FrameId, int> seen;
  std::size_t pos = 0;
  int line_number = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    std::vector<std::string_view> fields;
    for (std::size_t i = 0; i < line.size();) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      const std::size_t start = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
      if (i > start) fields.push_back(line.substr(start, i - start));
    }
    if (fields.empty() || fields[0].front() == '#') continue;
    // A column-name header line (`frame dt dr dcre`) before the first row is accepted.
    if (errors.empty() && fields.size() == 4 && fields[0] == "frame" && fields[1] == "dt") continue;
    const std::string where = name + ":" + std::to_string(line_number) + ": ";
    if (fields.size() != 4) {
      return Error{where + "expected `frame_id dt dr dcre`, found " +
                   std::to_string(fields.size()) + " columns"};
    }
    std::string why;
    const auto frame = ParseFrameId(fields[0], &why);
    if (!frame) return Error{where + "bad frame id '" + std::string(fields[0]) + "': " + why};
    double values[3];
    for (int c = 0; c < 3; ++c) {
      const auto [p, ec] = std::from_chars(fields[c + 1].data(),
                                           fields[c + 1].data() + fields[c + 1].size(), values[c]);
      if (ec != std::errc() || p != fields[c + 1].data() + fields[c + 1].size()) {
        return Error{where + "not a number: '" + std::string(fields[c + 1]) + "'"};
      }
    }
    if (values[2] < 0 && values[2] != kUnmeasuredDcre) {
      return Error{where + "DCRE " + std::string(fields[3]) +
                   " is negative; a DCRE is in [0, 1], or -1 for a frame that was not measured"};
    }
    if (const auto [it, inserted] = seen.emplace(*frame, line_number); !inserted) {
      return Error{where + "frame " + frame->ToString() + " listed twice (first on line " +
                   std::to_string(it->second) + ")"};
    }
    errors.push_back({*frame, values[0], values[1], values[2], std::nullopt});
  }
  return errors;
}

Expected<std::vector<FrameErrors>> ReadErrorsFile(const std::filesystem::path& path) {
  Expected<std::string> text = ReadFile(path);
  if (!text) return text.error();
  return ParseErrorsFile(*text, path.string());
}

}  // namespace rio10
