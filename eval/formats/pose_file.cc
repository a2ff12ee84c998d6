#include "eval/formats/pose_file.h"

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
#include "metrics/base/gzip.h"
#include "metrics/base/problem_list.h"
#include "metrics/base/text_parse.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;
using Severity = PoseFileProblem::Severity;

constexpr std::size_t kMaxTextChars = 120;  // offending line as quoted in a problem
constexpr std::size_t kMaxQuoteChars = 40;  // one offending value as quoted in a message
constexpr double kNormTolerance = 1e-3;     // normalise with a warning beyond this
constexpr double kMinNorm = 0.5;            // below / above is an error
constexpr double kMaxNorm = 2.0;
constexpr std::size_t kMaxColumns = 24;  // columns kept per line; more are only counted
// Records reserved up front at most, above the largest split (165,744 test frames); growth
// beyond is amortised. Reserving one per newline let a 255 KB gzip of newlines reserve 28 GB.
constexpr std::size_t kMaxReservedRecords = std::size_t{1} << 18;
constexpr std::size_t kLinesPerSplitFrame = 2;
constexpr std::size_t kExtraLines = 1000;

constexpr std::array<std::string_view, 9> kRio10Columns = {
    "frame_id", "qw", "qx", "qy", "qz", "tx", "ty", "tz", "confidence"};
constexpr std::array<std::string_view, 9> kKaptureColumns = {
    "timestamp", "device_id", "qw", "qx", "qy", "qz", "tx", "ty", "tz"};

constexpr std::string_view kColumnOrderHint =
    "the columns must be `frame_id qw qx qy qz tx ty tz [confidence]` with the scalar part qw "
    "first; a file written as x y z w, or with the translation first, gives this";

std::string Quote(std::string_view value) { return Quoted(SanitizedUtf8(value, kMaxQuoteChars)); }

struct Columns {
  std::array<std::string_view, kMaxColumns> tokens;
  std::size_t count = 0;  // may exceed kMaxColumns
  void Add(std::string_view token) {
    if (count < kMaxColumns) tokens[count] = token;
    ++count;
  }
};

Columns BlankColumns(std::string_view line) {
  Columns columns;
  ForEachToken(line, [&](std::string_view token) { columns.Add(token); });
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

bool AllDigits(std::string_view text) {
  return !text.empty() &&
         std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// A hint for a frame id that does not parse, from the most common mistakes.
std::string FrameIdHint(std::string_view token) {
  double number = 0;
  if (ParseDouble(token, number) == NumberStatus::kOk) {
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

// Physical lines as the parser counts them: a last line without a newline counts.
std::size_t CountLines(std::string_view text) {
  const auto newlines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  return newlines + (!text.empty() && text.back() != '\n' ? 1 : 0);
}

class Parser {
 public:
  Parser(const PoseFileOptions& options, PoseFile* out)
      : options_(options),
        out_(out),
        problems_(out->problems, out->problems_dropped, out->errors_dropped, options.max_problems) {
  }

  void Parse(std::string_view text) {
    const std::size_t expected = std::min(CountLines(text), kMaxReservedRecords);
    out_->records.reserve(expected);
    first_line_of_.reserve(expected);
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
    const bool is_error = problem.is_error();
    problems_.Add(std::move(problem), is_error);
  }

 private:
  void Problem(Severity severity, std::string code, int line, std::string_view text,
               std::string message, std::string hint) {
    if (!problems_.Admit(severity == Severity::kError)) return;  // skip building the strings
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
    problems_.InsertByLine(std::move(problem),
                           [](const PoseFileProblem& p) { return p.is_error(); });
  }

  void ColumnCountError(std::string_view line, int line_number, const Columns& columns) {
    const bool kapture = options_.convention == PoseConvention::kKapture;
    std::string message = "expected " +
                          std::string(kapture ? "9 comma-separated columns" : "8 or 9 columns") +
                          ", found " + std::to_string(columns.count);
    std::string hint;
    const Columns blank_columns = kapture ? BlankColumns(line) : columns;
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
    const Columns columns = kapture ? SplitCommas(line) : BlankColumns(line);
    const bool count_ok = kapture ? columns.count == 9 : (columns.count == 8 || columns.count == 9);
    if (!count_ok) {
      ColumnCountError(line, line_number, columns);
      return;
    }
    bool line_ok = true;
    const std::optional<FrameId> frame = kapture ? KaptureFrame(line, line_number, columns, line_ok)
                                                 : Rio10Frame(line, line_number, columns, line_ok);
    std::array<double, 8> values{};
    bool finite = true;
    ParseNumbers(line, line_number, columns, values, line_ok, finite);
    const bool has_confidence = !kapture && columns.count == 9;
    if (line_ok && finite && has_confidence && values[7] < 0) {
      Problem(Severity::kError, "bad-confidence", line_number, line,
              "confidence " + Quote(columns.tokens[8]) + " is negative",
              "confidence (9th column) must be a finite number >= 0 (higher = more confident)");
      line_ok = false;
    }
    const double norm = line_ok && finite ? QuaternionNorm(line, line_number, values, line_ok) : 1;
    // Duplicates, also among lines with other problems, so both lines are always named.
    if (frame && IsDuplicate(*frame, line, line_number)) return;
    if (!line_ok) return;
    AddRecord(*frame, line, line_number, values, finite, norm, has_confidence);
  }

  std::optional<FrameId> KaptureFrame(std::string_view line, int line_number,
                                      const Columns& columns, bool& line_ok) {
    const std::string_view timestamp = columns.tokens[0];
    std::string why;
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
      return std::nullopt;
    }
    if (!sequence) return std::nullopt;
    int index = 0;
    std::from_chars(timestamp.data(), timestamp.data() + timestamp.size(), index);
    return FrameId{*sequence, index};
  }

  std::optional<FrameId> Rio10Frame(std::string_view line, int line_number, const Columns& columns,
                                    bool& line_ok) {
    std::string why;
    std::optional<FrameId> frame = ParseFrameId(columns.tokens[0], &why);
    if (!frame) {
      Problem(Severity::kError, "bad-frame-id", line_number, line,
              "frame id " + Quote(columns.tokens[0]) + ": " + why, FrameIdHint(columns.tokens[0]));
      line_ok = false;
    }
    return frame;
  }

  // The 7 pose values, then the optional confidence, into `values`.
  void ParseNumbers(std::string_view line, int line_number, const Columns& columns,
                    std::array<double, 8>& values, bool& line_ok, bool& finite) {
    const bool kapture = options_.convention == PoseConvention::kKapture;
    const auto& names = kapture ? kKaptureColumns : kRio10Columns;
    const std::size_t first_number = kapture ? 2 : 1;
    for (std::size_t c = first_number; c < columns.count; ++c) {
      double& value = values[c - first_number];
      const NumberStatus status = ParseDouble(columns.tokens[c], value);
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
  }

  // The norm of the finite quaternion values[0..3]; an error outside 0.5..2.
  double QuaternionNorm(std::string_view line, int line_number, const std::array<double, 8>& values,
                        bool& line_ok) {
    const double norm = std::sqrt(values[0] * values[0] + values[1] * values[1] +
                                  values[2] * values[2] + values[3] * values[3]);
    if (norm >= kMinNorm && norm <= kMaxNorm) return norm;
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
    return norm;
  }

  // Records the first line of `frame`; a later one is a duplicate-frame error naming both.
  bool IsDuplicate(const FrameId& frame, std::string_view line, int line_number) {
    const auto [it, inserted] = first_line_of_.try_emplace(frame.Key(), line_number);
    if (inserted) return false;
    PoseFileProblem problem;
    problem.severity = Severity::kError;
    problem.code = "duplicate-frame";
    problem.line = line_number;
    problem.other_line = it->second;
    problem.text = SanitizedUtf8(line, kMaxTextChars);
    problem.message = "frame " + frame.ToString() + " appears twice: on line " +
                      std::to_string(it->second) + " and line " + std::to_string(line_number);
    problem.hint = "keep one pose per frame: remove line " + std::to_string(it->second) +
                   " or line " + std::to_string(line_number);
    AddProblem(std::move(problem));
    return true;
  }

  void AddRecord(const FrameId& frame, std::string_view line, int line_number,
                 const std::array<double, 8>& values, bool finite, double norm,
                 bool has_confidence) {
    PoseRecord record;
    record.frame = frame;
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
  CappedProblems<PoseFileProblem> problems_;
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

}  // namespace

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

std::size_t MaxPoseFileLines(std::size_t split_frames) {
  return kLinesPerSplitFrame * split_frames + kExtraLines;
}

Status CheckPoseFileLines(std::string_view text, std::string_view name, std::size_t split_frames) {
  const std::size_t lines = CountLines(text);
  const std::size_t limit = MaxPoseFileLines(split_frames);
  if (lines <= limit) return OkStatus();
  return Error{std::string(name) + " has " + std::to_string(lines) + " lines, more than the " +
               std::to_string(limit) + " allowed for " + std::to_string(split_frames) +
               " frames (" + std::to_string(kLinesPerSplitFrame) + " per frame + " +
               std::to_string(kExtraLines) +
               ", comment and blank lines included); refused before parsing: keep one line per "
               "frame"};
}

namespace {

// Decoded text: the BOM, the encoding check, then the parser.
PoseFile ParseText(std::string_view text, PoseFile file, const PoseFileOptions& options) {
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // UTF-8 BOM
  if (!CheckEncoding(text, &file)) return file;
  Parser parser(options, &file);
  parser.Parse(text);
  return file;
}

}  // namespace

PoseFile ParsePoseFile(std::string_view contents, std::string_view name,
                       const PoseFileOptions& options) {
  PoseFile file;
  file.name = std::string(name);
  file.convention = options.convention;
  std::string inflated;
  if (IsGzip(contents)) {
    auto text = GunzipNamed(contents, name, options.max_decompressed_bytes);
    if (!text) {
      file.problems.push_back(WholeFileError("bad-compression", text.message(),
                                             "re-create the file with gzip, or upload it "
                                             "uncompressed"));
      return file;
    }
    inflated = std::move(*text);
    contents = inflated;
  }
  if (options.split_frames) {
    if (Status lines = CheckPoseFileLines(contents, name, *options.split_frames); !lines.ok()) {
      file.problems.push_back(WholeFileError("too-many-lines", lines.message(),
                                             "a pose file for a split holds one line per frame "
                                             "of the split; remove the lines of other splits"));
      return file;
    }
  }
  return ParseText(contents, std::move(file), options);
}

Expected<PoseFile> ReadPoseFile(const fs::path& path, const PoseFileOptions& options) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return Error{path.string() + ": is a folder, not a pose file"};
  if (!fs::exists(path, ec)) return Error{path.string() + ": file not found"};
  Expected<std::string> read = ReadFile(path);
  if (!read) return read.error();
  std::string text = std::move(*read);
  if (IsGzip(text)) {
    Expected<std::string> inflated =
        GunzipNamed(text, path.string(), options.max_decompressed_bytes);
    if (!inflated) return inflated.error();
    text = std::move(*inflated);
  }
  if (options.split_frames) {
    if (Status lines = CheckPoseFileLines(text, path.string(), *options.split_frames);
        !lines.ok()) {
      return lines.error();
    }
  }
  PoseFile file;
  file.name = path.filename().string();
  file.convention = options.convention;
  return ParseText(text, std::move(file), options);
}

}  // namespace rio10
