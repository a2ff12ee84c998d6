#include "eval/formats/pose_file.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <unordered_map>
#include <utility>

#include "metrics/base/file_io.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;
using Severity = PoseFileProblem::Severity;

constexpr std::size_t kMaxTextChars = 120;  // offending line as quoted in a problem
constexpr std::size_t kMaxQuoteChars = 40;  // one offending value as quoted in a message
constexpr double kNormTolerance = 1e-3;     // SPEC 3: normalise with a warning beyond this
constexpr double kMinNorm = 0.5;            // SPEC 3: below / above is an error
constexpr double kMaxNorm = 2.0;
constexpr std::size_t kMaxColumns = 24;  // columns kept per line; more are only counted

constexpr std::array<std::string_view, 9> kRio10Columns = {
    "frame_id", "qw", "qx", "qy", "qz", "tx", "ty", "tz", "confidence"};
constexpr std::array<std::string_view, 9> kKaptureColumns = {
    "timestamp", "device_id", "qw", "qx", "qy", "qz", "tx", "ty", "tz"};

constexpr std::string_view kColumnOrderHint =
    "the columns must be `frame_id qw qx qy qz tx ty tz [confidence]` with the scalar part qw "
    "first; a file written as x y z w, or with the translation first, gives this";

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

// Copies `text` as valid UTF-8 of at most `max_chars` code points: invalid bytes and control
// characters become '?', so every message can go into JSON as is.
std::string SanitizedUtf8(std::string_view text, std::size_t max_chars) {
  std::string out;
  out.reserve(std::min(text.size(), max_chars) + 3);
  std::size_t chars = 0;
  std::size_t i = 0;
  while (i < text.size()) {
    if (chars == max_chars) {
      out += "...";
      return out;
    }
    const auto c = static_cast<unsigned char>(text[i]);
    std::size_t length = 0;
    if (c < 0x80) {
      length = 1;
    } else if ((c & 0xE0) == 0xC0 && c >= 0xC2) {
      length = 2;
    } else if ((c & 0xF0) == 0xE0) {
      length = 3;
    } else if ((c & 0xF8) == 0xF0 && c <= 0xF4) {
      length = 4;
    }
    bool valid = length > 0 && i + length <= text.size();
    for (std::size_t k = 1; valid && k < length; ++k) {
      valid = (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
    }
    if (valid && length == 1 && (c < 0x20 || c == 0x7F) && c != '\t') valid = false;
    if (valid) {
      out.append(text.substr(i, length));
      i += length;
    } else {
      out += '?';
      i += 1;
    }
    ++chars;
  }
  return out;
}

std::string Quote(std::string_view value) {
  // Appends instead of `"\"" + ...`: GCC 12 -O3 reports a false -Wrestrict on the latter.
  std::string out(1, '"');
  out += SanitizedUtf8(value, kMaxQuoteChars);
  out += '"';
  return out;
}

struct Columns {
  std::array<std::string_view, kMaxColumns> tokens;
  std::size_t count = 0;  // may exceed kMaxColumns
  void Add(std::string_view token) {
    if (count < kMaxColumns) tokens[count] = token;
    ++count;
  }
};

Columns SplitBlanks(std::string_view line) {
  Columns columns;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsBlank(line[i])) ++i;
    if (i == line.size()) break;
    const std::size_t start = i;
    while (i < line.size() && !IsBlank(line[i])) ++i;
    columns.Add(line.substr(start, i - start));
  }
  return columns;
}

std::string_view TrimBlanks(std::string_view text) {
  while (!text.empty() && IsBlank(text.front())) text.remove_prefix(1);
  while (!text.empty() && IsBlank(text.back())) text.remove_suffix(1);
  return text;
}

Columns SplitCommas(std::string_view line) {
  Columns columns;
  while (true) {
    const std::size_t comma = line.find(',');
    columns.Add(TrimBlanks(line.substr(0, comma)));
    if (comma == std::string_view::npos) break;
    line.remove_prefix(comma + 1);
  }
  return columns;
}

enum class NumberStatus { kOk, kNotANumber, kOutOfRange };

// std::from_chars: locale-independent and allocation-free (the parser's hot loop). It does not
// take a leading '+', which some writers emit, so that is skipped here.
NumberStatus ParseDouble(std::string_view token, double* value) {
  if (token.size() > 1 && token[0] == '+' && token[1] != '-' && token[1] != '+') {
    token.remove_prefix(1);
  }
  const char* first = token.data();
  const char* last = token.data() + token.size();
  const auto [end, ec] = std::from_chars(first, last, *value, std::chars_format::general);
  if (end != last || token.empty()) return NumberStatus::kNotANumber;
  if (ec == std::errc::result_out_of_range) {
    // Underflow to a tiny value is harmless; overflow is not a coordinate.
    char buffer[128];
    if (token.size() >= sizeof buffer) return NumberStatus::kOutOfRange;
    std::memcpy(buffer, token.data(), token.size());
    buffer[token.size()] = '\0';
    *value = std::strtod(buffer, nullptr);
    return std::isinf(*value) ? NumberStatus::kOutOfRange : NumberStatus::kOk;
  }
  if (ec != std::errc()) return NumberStatus::kNotANumber;
  return NumberStatus::kOk;
}

bool AllDigits(std::string_view text) {
  return !text.empty() &&
         std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// A hint for a frame id that does not parse, from the most common mistakes.
std::string FrameIdHint(std::string_view token) {
  double number = 0;
  if (ParseDouble(token, &number) == NumberStatus::kOk) {
    return "the first column must be the frame id (seqXX_YY/frame-NNNNNN), then qw qx qy qz tx "
           "ty tz";
  }
  if (token.starts_with("frame-")) {
    return "prefix the sequence id: seqXX_YY/" + SanitizedUtf8(token, kMaxQuoteChars);
  }
  const std::size_t dot = token.find('.');
  if (dot != std::string_view::npos &&
      token.substr(0, dot).find("/frame-") != std::string_view::npos) {
    return "drop the file name suffix: " + SanitizedUtf8(token.substr(0, dot), kMaxQuoteChars);
  }
  if (token.find('\\') != std::string_view::npos) return "use '/' between sequence and frame";
  return "frame ids look like seq02_03/frame-000042: sequence seqXX_YY (2 + 2 digits), '/', "
         "frame- and 6 digits (zero-padded)";
}

class Parser {
 public:
  Parser(const PoseFileOptions& options, PoseFile* out) : options_(options), out_(out) {}

  void Parse(std::string_view text) {
    const std::size_t newlines =
        static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
    out_->records.reserve(newlines + 1);
    first_line_of_.reserve(newlines + 1);
    std::size_t position = 0;
    int line_number = 0;
    while (position < text.size()) {
      const std::size_t newline = text.find('\n', position);
      const std::size_t end = newline == std::string_view::npos ? text.size() : newline;
      std::string_view line = text.substr(position, end - position);
      position = end + 1;
      ++line_number;
      while (!line.empty() && line.back() == '\r') line.remove_suffix(1);  // CRLF
      ParseLine(line, line_number);
    }
    out_->lines = static_cast<std::size_t>(line_number);
    Finish();
  }

  void AddProblem(PoseFileProblem problem) {
    if (out_->problems.size() >= options_.max_problems) {
      ++out_->problems_dropped;
      if (problem.is_error()) ++out_->errors_dropped;
      return;
    }
    out_->problems.push_back(std::move(problem));
  }

 private:
  void Problem(Severity severity, std::string code, int line, std::string_view text,
               std::string message, std::string hint) {
    if (out_->problems.size() >= options_.max_problems) {  // skip building the strings
      ++out_->problems_dropped;
      if (severity == Severity::kError) ++out_->errors_dropped;
      return;
    }
    PoseFileProblem problem;
    problem.severity = severity;
    problem.code = std::move(code);
    problem.line = line;
    problem.text = SanitizedUtf8(text, kMaxTextChars);
    problem.message = std::move(message);
    problem.hint = std::move(hint);
    out_->problems.push_back(std::move(problem));
  }

  // A whole-file summary inserted at its line position after the pass.
  void InsertSummary(PoseFileProblem problem) {
    auto& problems = out_->problems;
    const auto at =
        std::upper_bound(problems.begin(), problems.end(), problem.line,
                         [](int line, const PoseFileProblem& p) { return line < p.line; });
    problems.insert(at, std::move(problem));
    if (problems.size() > options_.max_problems) {
      ++out_->problems_dropped;
      if (problems.back().is_error()) ++out_->errors_dropped;
      problems.pop_back();
    }
  }

  void ColumnCountError(std::string_view line, int line_number, const Columns& columns) {
    const bool kapture = options_.convention == PoseConvention::kKapture;
    std::string message = "expected " +
                          std::string(kapture ? "9 comma-separated columns" : "8 or 9 columns") +
                          ", found " + std::to_string(columns.count);
    std::string hint;
    const Columns blank_columns = kapture ? SplitBlanks(line) : columns;
    if (kapture && line.find(',') == std::string_view::npos &&
        (blank_columns.count == 8 || blank_columns.count == 9)) {
      hint =
          "kapture trajectories.txt is comma separated; this line looks like the RIO10 "
          "format: drop --convention kapture";
    } else if (kapture) {
      hint =
          "kapture lines are `timestamp, device_id, qw, qx, qy, qz, tx, ty, tz` with "
          "timestamp = frame index and device_id = sequence id (seq02_03)";
    } else if (line.find(',') != std::string_view::npos) {
      hint =
          "columns are separated by spaces or tabs, not commas; for a kapture "
          "trajectories.txt use --convention kapture";
    } else if (columns.count == 17 || columns.count == 13 || columns.count == 16) {
      hint =
          "a pose matrix per line is not accepted: write the rotation as a unit quaternion "
          "`frame_id qw qx qy qz tx ty tz`";
    } else if (std::any_of(columns.tokens.begin(),
                           columns.tokens.begin() + std::min(columns.count, kMaxColumns),
                           [](std::string_view t) { return t.starts_with('#'); })) {
      hint = "comments must be on their own line starting with '#'";
    } else {
      hint = "each line is `frame_id qw qx qy qz tx ty tz [confidence]`";
    }
    Problem(Severity::kError, "column-count", line_number, line, std::move(message),
            std::move(hint));
  }

  void ParseLine(std::string_view line, int line_number) {
    std::size_t first = 0;
    while (first < line.size() && IsBlank(line[first])) ++first;
    if (first == line.size() || line[first] == '#') {
      ++out_->comment_lines;
      return;
    }
    const bool kapture = options_.convention == PoseConvention::kKapture;
    if (!kapture && line.find(',') != std::string_view::npos && SplitCommas(line).count >= 8) {
      Problem(Severity::kError, "column-count", line_number, line,
              "columns are separated by commas; expected 8 or 9 columns separated by spaces or "
              "tabs",
              "for a kapture trajectories.txt use --convention kapture; otherwise separate the "
              "columns by spaces");
      return;
    }
    const Columns columns = kapture ? SplitCommas(line) : SplitBlanks(line);
    const bool count_ok = kapture ? columns.count == 9 : (columns.count == 8 || columns.count == 9);
    if (!count_ok) {
      ColumnCountError(line, line_number, columns);
      return;
    }
    const auto& names = kapture ? kKaptureColumns : kRio10Columns;
    bool line_ok = true;

    // Frame id.
    std::optional<FrameId> frame;
    std::string why;
    if (kapture) {
      const std::string_view timestamp = columns.tokens[0];
      const auto sequence = ParseSequenceId(columns.tokens[1], &why);
      if (!sequence) {
        Problem(Severity::kError, "bad-frame-id", line_number, line,
                "device_id " + Quote(columns.tokens[1]) + " is not a sequence id: " + why,
                "kapture mapping: device_id is the RIO10 sequence id (seq02_03), timestamp the "
                "frame index");
        line_ok = false;
      }
      if (!AllDigits(timestamp) || timestamp.size() > 6) {
        Problem(Severity::kError, "bad-frame-id", line_number, line,
                "timestamp " + Quote(timestamp) + " is not a frame index (an integer 0..999999)",
                "kapture mapping: timestamp is the frame index (42 for frame-000042), not a "
                "time");
        line_ok = false;
      } else if (sequence) {
        int index = 0;
        std::from_chars(timestamp.data(), timestamp.data() + timestamp.size(), index);
        frame = FrameId{*sequence, index};
      }
    } else {
      frame = ParseFrameId(columns.tokens[0], &why);
      if (!frame) {
        Problem(Severity::kError, "bad-frame-id", line_number, line,
                "frame id " + Quote(columns.tokens[0]) + ": " + why,
                FrameIdHint(columns.tokens[0]));
        line_ok = false;
      }
    }

    // Numbers: 7 pose values, then the optional confidence.
    const std::size_t first_number = kapture ? 2 : 1;
    std::array<double, 8> values{};
    bool finite = true;
    for (std::size_t c = first_number; c < columns.count; ++c) {
      double& value = values[c - first_number];
      const NumberStatus status = ParseDouble(columns.tokens[c], &value);
      if (status != NumberStatus::kOk) {
        const std::string column =
            "column " + std::to_string(c + 1) + " (" + std::string(names[c]) + ")";
        Problem(Severity::kError, "bad-number", line_number, line,
                column + " " + Quote(columns.tokens[c]) +
                    (status == NumberStatus::kOutOfRange ? " is out of the range of a double"
                                                         : " is not a number"),
                "write plain decimal numbers such as -0.841 or 1.5e-3 (a '.' as decimal point, "
                "no thousands separators or units)");
        line_ok = false;
      } else if (!std::isfinite(value)) {
        finite = false;
      }
    }
    const bool has_confidence = !kapture && columns.count == 9;
    if (line_ok && finite && has_confidence && values[7] < 0) {
      Problem(Severity::kError, "bad-confidence", line_number, line,
              "confidence " + Quote(columns.tokens[8]) + " is negative",
              "confidence (9th column) must be a finite number >= 0 (higher = more confident)");
      line_ok = false;
    }

    // Quaternion norm (only meaningful for finite values).
    double norm = 1;
    if (line_ok && finite) {
      norm = std::sqrt(values[0] * values[0] + values[1] * values[1] + values[2] * values[2] +
                       values[3] * values[3]);
      if (norm < kMinNorm || norm > kMaxNorm) {
        std::string hint(kColumnOrderHint);
        const double shifted = std::sqrt(values[3] * values[3] + values[4] * values[4] +
                                         values[5] * values[5] + values[6] * values[6]);
        if (std::abs(shifted - 1) < 0.01) {
          hint =
              "columns 5-8 form a unit quaternion: the translation seems to come first; "
              "write `frame_id qw qx qy qz tx ty tz`";
        }
        Problem(Severity::kError, "quaternion-norm", line_number, line,
                "quaternion (qw qx qy qz) has norm " + FormatNorm(norm) +
                    ", not 1 (allowed for normalising: 0.5 to 2)",
                std::move(hint));
        line_ok = false;
      }
    }

    // Duplicates, also among lines with other problems, so both lines are always named.
    if (frame) {
      const auto [it, inserted] = first_line_of_.try_emplace(frame->Key(), line_number);
      if (!inserted) {
        PoseFileProblem problem;
        problem.severity = Severity::kError;
        problem.code = "duplicate-frame";
        problem.line = line_number;
        problem.other_line = it->second;
        problem.text = SanitizedUtf8(line, kMaxTextChars);
        problem.message = "frame " + frame->ToString() + " appears twice: on line " +
                          std::to_string(it->second) + " and line " + std::to_string(line_number);
        problem.hint = "keep one pose per frame: remove line " + std::to_string(it->second) +
                       " or line " + std::to_string(line_number);
        AddProblem(std::move(problem));
        return;
      }
    }
    if (!line_ok) return;

    PoseRecord record;
    record.frame = *frame;
    record.line = line_number;
    if (!finite) {
      if (out_->non_finite.empty()) first_non_finite_text_ = SanitizedUtf8(line, kMaxTextChars);
      out_->non_finite.push_back(record);
      return;
    }
    if (std::abs(norm - 1) > kNormTolerance) {
      ++out_->normalised;
      Problem(Severity::kWarning, "quaternion-normalised", line_number, line,
              "quaternion norm " + FormatNorm(norm) + " is off 1 by more than 1e-3; normalised",
              "write unit quaternions with enough digits (e.g. %.9g)");
    }
    Pose pose;
    pose.rotation =
        Eigen::Quaterniond(values[0] / norm, values[1] / norm, values[2] / norm, values[3] / norm);
    pose.translation = {values[4], values[5], values[6]};
    record.world_from_cam =
        options_.convention == PoseConvention::kCameraToWorld ? pose : pose.Inverse();
    if (has_confidence) record.confidence = values[7];
    out_->records.push_back(record);
  }

  static std::string FormatNorm(double norm) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.6g", norm);
    return buffer;
  }

  void Finish() {
    if (!out_->non_finite.empty()) {
      const std::size_t count = out_->non_finite.size();
      PoseFileProblem problem;
      problem.severity = Severity::kWarning;
      problem.code = "non-finite";
      problem.line = out_->non_finite.front().line;
      problem.text = first_non_finite_text_;
      problem.message = std::to_string(count) + (count == 1 ? " line holds" : " lines hold") +
                        " NaN or Inf (first: line " + std::to_string(problem.line) +
                        "); those frames count as not predicted";
      problem.hint = "leave out frames you cannot localize, or write a finite pose";
      InsertSummary(std::move(problem));
    }
    std::size_t with_confidence = 0;
    int first_without = 0;
    for (const PoseRecord& record : out_->records) {
      if (record.confidence) {
        ++with_confidence;
      } else if (first_without == 0) {
        first_without = record.line;
      }
    }
    out_->has_confidence = with_confidence > 0 && with_confidence == out_->records.size();
    if (with_confidence > 0 && !out_->has_confidence) {
      PoseFileProblem problem;
      problem.severity = Severity::kWarning;
      problem.code = "mixed-confidence";
      problem.line = first_without;
      problem.message =
          std::to_string(with_confidence) + " of " + std::to_string(out_->records.size()) +
          " pose lines have a confidence column (first without: line " +
          std::to_string(first_without) + "); confidence is ignored for the whole file";
      problem.hint = "give every line a 9th column confidence, or none";
      InsertSummary(std::move(problem));
    }
    if (out_->records.empty() && out_->non_finite.empty() && out_->error_count() == 0) {
      PoseFileProblem problem;
      problem.code = "no-poses";
      problem.message = "the file holds no pose lines (" + std::to_string(out_->lines) +
                        " lines, all comments or blank)";
      problem.hint = "each line is `frame_id qw qx qy qz tx ty tz [confidence]`";
      InsertSummary(std::move(problem));
    }
  }

  const PoseFileOptions& options_;
  PoseFile* out_;
  std::unordered_map<std::uint64_t, int> first_line_of_;
  std::string first_non_finite_text_;
};

PoseFileProblem WholeFileError(std::string code, std::string message, std::string hint) {
  PoseFileProblem problem;
  problem.code = std::move(code);
  problem.message = std::move(message);
  problem.hint = std::move(hint);
  return problem;
}

// Refuses contents that are not UTF-8 text; returns false with the problem added.
bool CheckEncoding(std::string_view text, PoseFile* file) {
  std::string message;
  std::string hint = "save the file as plain UTF-8 (or ASCII) text";
  if (text.starts_with("\xFF\xFE") || text.starts_with("\xFE\xFF")) {
    message = "the file is UTF-16 encoded";
  } else if (text.starts_with("PK\x03\x04")) {
    message = "the file is a zip archive";
    hint = "unzip it and pass the pose file inside (or gzip it: .gz input is accepted)";
  } else if (text.find('\0') != std::string_view::npos) {
    message = "the file contains NUL bytes at offset " + std::to_string(text.find('\0')) +
              " (binary data?)";
  } else {
    return true;
  }
  file->problems.push_back(WholeFileError("bad-encoding", std::move(message), std::move(hint)));
  return false;
}

void AppendNumber(std::string* out, double value) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out->append(buffer, ec == std::errc() ? end : buffer);
}

}  // namespace

std::string_view PoseConventionName(PoseConvention convention) {
  switch (convention) {
    case PoseConvention::kCameraToWorld:
      return "camera-to-world";
    case PoseConvention::kWorldToCamera:
      return "world-to-camera";
    case PoseConvention::kKapture:
      return "kapture";
  }
  return "camera-to-world";
}

std::optional<PoseConvention> ParsePoseConvention(std::string_view name) {
  for (const PoseConvention convention :
       {PoseConvention::kCameraToWorld, PoseConvention::kWorldToCamera, PoseConvention::kKapture}) {
    if (name == PoseConventionName(convention)) return convention;
  }
  return std::nullopt;
}

std::size_t PoseFile::error_count() const {
  return errors_dropped + static_cast<std::size_t>(
                              std::count_if(problems.begin(), problems.end(),
                                            [](const PoseFileProblem& p) { return p.is_error(); }));
}

std::size_t PoseFile::warning_count() const {
  return (problems_dropped - errors_dropped) +
         static_cast<std::size_t>(
             std::count_if(problems.begin(), problems.end(),
                           [](const PoseFileProblem& p) { return !p.is_error(); }));
}

bool IsGzip(std::string_view bytes) { return bytes.starts_with("\x1f\x8b"); }

std::string GzipBytes(std::string_view bytes, int level) {
  z_stream stream{};
  if (deflateInit2(&stream, level, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    return {};
  }
  std::string out(deflateBound(&stream, bytes.size()), '\0');
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  stream.avail_in = static_cast<uInt>(bytes.size());
  stream.next_out = reinterpret_cast<Bytef*>(out.data());
  stream.avail_out = static_cast<uInt>(out.size());
  const int result = deflate(&stream, Z_FINISH);
  out.resize(stream.total_out);
  deflateEnd(&stream);
  return result == Z_STREAM_END ? out : std::string();
}

Expected<std::string> GunzipBytes(std::string_view bytes, std::string_view name,
                                  std::size_t max_bytes) {
  const std::string label(name);
  z_stream stream{};
  if (inflateInit2(&stream, 16 + MAX_WBITS) != Z_OK) {
    return Error{label + ": cannot initialise zlib"};
  }
  std::string out;
  if (bytes.size() >= 4) {  // ISIZE, the size of the last member mod 2^32: a reserve hint
    const auto* tail = reinterpret_cast<const unsigned char*>(bytes.data() + bytes.size() - 4);
    const std::size_t isize =
        tail[0] | (tail[1] << 8) | (tail[2] << 16) | (static_cast<std::size_t>(tail[3]) << 24);
    out.reserve(std::min(isize, max_bytes));
  }
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  stream.avail_in = static_cast<uInt>(bytes.size());
  std::array<char, 1 << 16> chunk;
  int status = Z_OK;
  while (true) {
    stream.next_out = reinterpret_cast<Bytef*>(chunk.data());
    stream.avail_out = static_cast<uInt>(chunk.size());
    status = inflate(&stream, Z_NO_FLUSH);
    if (status != Z_OK && status != Z_STREAM_END) break;
    out.append(chunk.data(), chunk.size() - stream.avail_out);
    if (out.size() > max_bytes) {
      inflateEnd(&stream);
      return Error{label + ": decompresses to more than " + std::to_string(max_bytes) +
                   " bytes; refused"};
    }
    if (status == Z_STREAM_END) {
      if (stream.avail_in == 0) break;
      if (inflateReset(&stream) != Z_OK) break;  // the next gzip member
      continue;
    }
    if (stream.avail_in == 0 && stream.avail_out != 0) {
      status = Z_BUF_ERROR;
      break;
    }
  }
  const std::string zlib_message = stream.msg != nullptr ? stream.msg : "";
  inflateEnd(&stream);
  if (status != Z_STREAM_END) {
    return Error{label + ": not a valid gzip file (" +
                 (status == Z_BUF_ERROR  ? std::string("truncated")
                  : zlib_message.empty() ? "zlib error " + std::to_string(status)
                                         : zlib_message) +
                 ")"};
  }
  return out;
}

PoseFile ParsePoseFile(std::string_view contents, std::string_view name,
                       const PoseFileOptions& options) {
  PoseFile file;
  file.name = std::string(name);
  file.convention = options.convention;
  std::string inflated;
  if (IsGzip(contents)) {
    auto text = GunzipBytes(contents, name, options.max_decompressed_bytes);
    if (!text) {
      file.problems.push_back(WholeFileError("bad-compression", text.message(),
                                             "re-create the file with gzip, or upload it "
                                             "uncompressed"));
      return file;
    }
    inflated = std::move(*text);
    contents = inflated;
  }
  if (contents.starts_with("\xEF\xBB\xBF")) contents.remove_prefix(3);  // UTF-8 BOM
  if (!CheckEncoding(contents, &file)) return file;
  Parser parser(options, &file);
  parser.Parse(contents);
  return file;
}

Expected<PoseFile> ReadPoseFile(const fs::path& path, const PoseFileOptions& options) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return Error{path.string() + ": is a folder, not a pose file"};
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path.string() + ": file not found or not readable"};
  // One read into a buffer of the file's size (istreambuf_iterator is 4x slower than parsing).
  std::string bytes;
  constexpr std::size_t kChunk = std::size_t{1} << 20;
  const auto size = fs::file_size(path, ec);
  std::size_t capacity = ec ? kChunk : static_cast<std::size_t>(size) + 1;
  std::size_t used = 0;
  while (true) {
    bytes.resize(capacity);
    in.read(bytes.data() + used, static_cast<std::streamsize>(capacity - used));
    used += static_cast<std::size_t>(in.gcount());
    if (!in) break;
    capacity += kChunk;  // the file grew, or its size is unknown
  }
  if (in.bad()) return Error{path.string() + ": read error"};
  bytes.resize(used);
  const std::string name = path.filename().string();
  if (IsGzip(bytes)) {
    auto text = GunzipBytes(bytes, path.string(), options.max_decompressed_bytes);
    if (!text) return text.error();
    return ParsePoseFile(*text, name, options);
  }
  return ParsePoseFile(bytes, name, options);
}

std::string FormatPoseFile(const std::vector<PoseRecord>& records, PoseConvention convention) {
  const bool kapture = convention == PoseConvention::kKapture;
  const bool confidence = !kapture && !records.empty() &&
                          std::all_of(records.begin(), records.end(),
                                      [](const PoseRecord& r) { return r.confidence.has_value(); });
  std::string out;
  out.reserve(records.size() * 160 + 128);
  if (kapture) {
    out += "# kapture format: 1.0\n# timestamp, device_id, qw, qx, qy, qz, tx, ty, tz\n";
  } else {
    out += "# frame_id qw qx qy qz tx ty tz";
    out += confidence ? " confidence" : "";
    out += " (";
    out += PoseConventionName(convention);
    out += ")\n";
  }
  const std::string_view separator = kapture ? ", " : " ";
  for (const PoseRecord& record : records) {
    const Pose pose = convention == PoseConvention::kCameraToWorld
                          ? record.world_from_cam
                          : record.world_from_cam.Inverse();
    if (kapture) {
      out += std::to_string(record.frame.index);
      out += separator;
      out += record.frame.sequence.ToString();
    } else {
      out += record.frame.ToString();
    }
    const Eigen::Quaterniond& q = pose.rotation;
    for (const double value : {q.w(), q.x(), q.y(), q.z(), pose.translation.x(),
                               pose.translation.y(), pose.translation.z()}) {
      out += separator;
      AppendNumber(&out, value);
    }
    if (confidence) {
      out += separator;
      AppendNumber(&out, *record.confidence);
    }
    out += '\n';
  }
  return out;
}

Status WritePoseFile(const fs::path& path, const std::vector<PoseRecord>& records,
                     PoseConvention convention) {
  return WriteFileAtomically(path, FormatPoseFile(records, convention));
}

}  // namespace rio10
