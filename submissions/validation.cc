#include "submissions/validation.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>

namespace rio10 {
namespace {

using Severity = PoseFileProblem::Severity;

PoseFileProblem SplitProblem(Severity severity, std::string code, int line, std::string message,
                             std::string hint) {
  PoseFileProblem problem;
  problem.severity = severity;
  problem.code = std::move(code);
  problem.line = line;
  problem.message = std::move(message);
  problem.hint = std::move(hint);
  return problem;
}

std::string Examples(const std::vector<FrameExample>& examples, std::size_t total) {
  std::string out;
  for (const FrameExample& example : examples) {
    if (!out.empty()) out += ", ";
    out += example.frame.ToString() + " (line " + std::to_string(example.line) + ")";
  }
  if (total > examples.size()) out += ", ...";
  return out;
}

std::string Metres(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f m", value);
  return buffer;
}

std::string Degrees(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f deg", value);
  return buffer;
}

std::string SeverityName(const PoseFileProblem& problem) {
  return problem.is_error() ? "error" : "warning";
}

// The frames of the split: one coverage row per sequence (in sequence order), the row of each
// frame.
struct SplitIndex {
  std::map<SequenceId, std::size_t> row_of;
  std::unordered_map<std::uint64_t, std::size_t> frame_row;
};

// Ignored frames per split they belong to ("none": no benchmark sequence), for the hints.
using IgnoredBySplit = std::map<std::string, std::size_t>;

ValidationReport ReportOfParsedFile(const PoseFile& file, Split split) {
  ValidationReport report;
  report.file = file.name;
  report.split = split;
  report.convention = file.convention;
  report.lines = file.lines;
  report.comment_lines = file.comment_lines;
  report.pose_lines = file.records.size() + file.non_finite.size();
  report.normalised = file.normalised;
  report.non_finite = file.non_finite.size();
  report.has_confidence = file.has_confidence;
  report.problems = file.problems;
  report.problems_dropped = file.problems_dropped;
  report.errors = file.error_count();
  report.warnings = file.warning_count();
  return report;
}

SplitIndex IndexSplitFrames(const std::vector<FrameId>& split_frames, ValidationReport& report) {
  SplitIndex index;
  for (const FrameId& frame : split_frames) index.row_of.emplace(frame.sequence, 0);
  for (auto& [sequence, row] : index.row_of) {
    row = report.coverage.size();
    report.coverage.push_back(SequenceCoverage{sequence});
  }
  index.frame_row.reserve(split_frames.size());
  for (const FrameId& frame : split_frames) {
    const std::size_t row = index.row_of[frame.sequence];
    if (index.frame_row.emplace(frame.Key(), row).second) ++report.coverage[row].expected;
  }
  report.expected = index.frame_row.size();
  return index;
}

// Counts every pose line into its coverage row, or as an unknown or ignored frame (with the
// first examples, in line order).
IgnoredBySplit ClassifyPoseLines(const PoseFile& file, const SplitIndex& index,
                                 const ValidationOptions& options, ValidationReport& report) {
  IgnoredBySplit ignored_by_split;
  const auto classify = [&](const PoseRecord& record, bool finite) {
    const auto it = index.frame_row.find(record.frame.Key());
    if (it != index.frame_row.end()) {
      SequenceCoverage& row = report.coverage[it->second];
      ++(finite ? row.predicted : row.non_finite);
      return;
    }
    if (index.row_of.contains(record.frame.sequence)) {
      if (report.unknown_examples.size() < options.max_examples) {
        report.unknown_examples.push_back({record.frame, record.line});
      }
      ++report.unknown;
      return;
    }
    if (report.ignored_examples.size() < options.max_examples) {
      report.ignored_examples.push_back({record.frame, record.line});
    }
    ++report.ignored;
    if (options.benchmark != nullptr) {
      const auto other = options.benchmark->SplitOf(record.frame.sequence);
      ++ignored_by_split[other ? std::string(SplitName(*other)) : "none"];
    }
  };
  for (const PoseRecord& record : file.records) classify(record, true);
  for (const PoseRecord& record : file.non_finite) classify(record, false);
  // Records and non-finite lines were classified separately.
  const auto by_line = [](const FrameExample& a, const FrameExample& b) { return a.line < b.line; };
  std::sort(report.ignored_examples.begin(), report.ignored_examples.end(), by_line);
  std::sort(report.unknown_examples.begin(), report.unknown_examples.end(), by_line);
  return ignored_by_split;
}

// Missing frames per row and in total; returns the NaN/Inf lines of split frames.
std::size_t TotalCoverage(ValidationReport& report) {
  std::size_t non_finite_in_split = 0;
  for (SequenceCoverage& row : report.coverage) {
    row.missing = row.expected - row.predicted;
    report.predicted += row.predicted;
    non_finite_in_split += row.non_finite;
  }
  report.missing = report.expected - report.predicted;
  return non_finite_in_split;
}

std::string IgnoredFramesHint(const IgnoredBySplit& ignored_by_split, std::size_t ignored) {
  if (ignored_by_split.empty()) return "they are not scored; remove them, or check --split";
  // The split most of them belong to; frames of no benchmark sequence are named apart (a tie
  // with them must not hide the split that the others belong to).
  const auto none = ignored_by_split.find("none");
  const std::size_t outside_benchmark = none == ignored_by_split.end() ? 0 : none->second;
  std::string most_split;
  std::size_t most_count = 0;
  for (const auto& [name, count] : ignored_by_split) {
    if (name != "none" && count > most_count) {
      most_split = name;
      most_count = count;
    }
  }
  if (most_split.empty()) {
    return "their sequences are not part of the benchmark: check the sequence ids";
  }
  std::string hint = "they are not scored; " +
                     std::string(most_count == ignored ? "they" : "most") + " belong to the " +
                     most_split + " split: remove them, or use --split " + most_split;
  if (outside_benchmark > 0) {
    hint += "; " + std::to_string(outside_benchmark) +
            " are of sequences that are not part of the benchmark: check their ids";
  }
  return hint;
}

std::optional<PoseFileProblem> IgnoredFramesProblem(const ValidationReport& report,
                                                    const IgnoredBySplit& ignored_by_split) {
  if (report.ignored == 0) return std::nullopt;
  return SplitProblem(Severity::kWarning, "ignored-frames", report.ignored_examples.front().line,
                      std::to_string(report.ignored) + " frame(s) of sequences outside the " +
                          std::string(SplitName(report.split)) + " split are ignored: " +
                          Examples(report.ignored_examples, report.ignored),
                      IgnoredFramesHint(ignored_by_split, report.ignored));
}

std::optional<PoseFileProblem> UnknownFramesProblem(const ValidationReport& report) {
  if (report.unknown == 0) return std::nullopt;
  return SplitProblem(Severity::kWarning, "unknown-frames", report.unknown_examples.front().line,
                      std::to_string(report.unknown) + " frame(s) of " +
                          std::string(SplitName(report.split)) +
                          " sequences are not frames of the split and are ignored: " +
                          Examples(report.unknown_examples, report.unknown),
                      "check the frame numbering: ids are the file names of the dataset "
                      "(seqXX_YY/frame-NNNNNN, the first frame is frame-000000)");
}

// No frame of the split predicted (an error), or some not (a warning).
std::optional<PoseFileProblem> CoverageProblem(const ValidationReport& report,
                                               const IgnoredBySplit& ignored_by_split,
                                               std::size_t non_finite_in_split) {
  const std::string split_name(SplitName(report.split));
  if (report.pose_lines > 0 && report.predicted == 0) {
    std::string hint = "predict the frames of the " + split_name + " split";
    if (!ignored_by_split.empty()) {
      const auto most =
          std::max_element(ignored_by_split.begin(), ignored_by_split.end(),
                           [](const auto& a, const auto& b) { return a.second < b.second; });
      if (most->first != "none" && most->first != split_name) {
        hint = "the file holds frames of the " + most->first + " split: use --split " + most->first;
      }
    }
    return SplitProblem(Severity::kError, "no-matching-frame", 0,
                        "none of the " + std::to_string(report.pose_lines) +
                            " pose lines is a finite pose of a frame of the " + split_name +
                            " split (" + std::to_string(report.expected) + " frames" +
                            (non_finite_in_split > 0 ? "; " + std::to_string(non_finite_in_split) +
                                                           " match but hold NaN/Inf)"
                                                     : ")"),
                        std::move(hint));
  }
  if (report.missing == 0 || report.expected == 0) return std::nullopt;
  std::string message = std::to_string(report.missing) + " of " + std::to_string(report.expected) +
                        " frames of the " + split_name + " split are not predicted";
  if (non_finite_in_split > 0) {
    message += " (" + std::to_string(non_finite_in_split) + " of them with NaN/Inf)";
  }
  return SplitProblem(Severity::kWarning, "missing-frames", 0, message + "; they count as failures",
                      "predict every frame of the split; the coverage table lists "
                      "the missing frames per sequence");
}

std::vector<std::optional<PoseFileProblem>> ConventionProblems(
    const std::vector<ConventionWarning>& warnings) {
  std::vector<std::optional<PoseFileProblem>> problems;
  for (const ConventionWarning& w : warnings) {
    problems.push_back(SplitProblem(Severity::kWarning, w.code, 0, w.message, w.hint));
  }
  return problems;
}

// Counts the split-level problems and sorts all problems by line (whole-file ones first).
void AddSplitProblems(std::vector<std::optional<PoseFileProblem>> added, ValidationReport& report) {
  for (std::optional<PoseFileProblem>& problem : added) {
    if (!problem) continue;
    ++(problem->is_error() ? report.errors : report.warnings);
    report.problems.push_back(std::move(*problem));
  }
  std::stable_sort(
      report.problems.begin(), report.problems.end(),
      [](const PoseFileProblem& a, const PoseFileProblem& b) { return a.line < b.line; });
}

}  // namespace

ValidationReport ValidatePoseFile(const PoseFile& file, Split split,
                                  const std::vector<FrameId>& split_frames,
                                  const std::vector<PoseRecord>* ground_truth,
                                  const ValidationOptions& options) {
  ValidationReport report = ReportOfParsedFile(file, split);
  const SplitIndex index = IndexSplitFrames(split_frames, report);
  const IgnoredBySplit ignored_by_split = ClassifyPoseLines(file, index, options, report);
  const std::size_t non_finite_in_split = TotalCoverage(report);
  std::vector<std::optional<PoseFileProblem>> problems = {
      IgnoredFramesProblem(report, ignored_by_split), UnknownFramesProblem(report),
      CoverageProblem(report, ignored_by_split, non_finite_in_split)};
  if (ground_truth != nullptr) {
    const ConventionChecks checks =
        RunConventionChecks(file.records, *ground_truth, file.convention, options.checks);
    for (auto& problem : ConventionProblems(
             ConventionWarnings(checks, file.convention, options.withhold_check_numbers))) {
      problems.push_back(std::move(problem));
    }
    if (!options.withhold_check_numbers) {
      report.inversion = checks.inversion;
      report.quaternion_order = checks.quaternion_order;
    }
  }
  AddSplitProblems(std::move(problems), report);
  report.usable = report.errors == 0 && report.predicted > 0;
  return report;
}

std::string FormatValidationText(const ValidationReport& report) {
  std::string out;
  for (const PoseFileProblem& problem : report.problems) {
    out += report.file;
    if (problem.line > 0) {  // appended: GCC 12 -Wrestrict misfires on ":" + string here
      out += ':';
      out += std::to_string(problem.line);
    }
    out += ": " + SeverityName(problem) + ": " + problem.message + " [" + problem.code + "]\n";
    if (!problem.text.empty()) out += "  | " + problem.text + "\n";
    if (!problem.hint.empty()) out += "  hint: " + problem.hint + "\n";
  }
  if (report.problems_dropped > 0) {
    out += report.file + ": " + std::to_string(report.problems_dropped) +
           " more problem(s) not shown (raise --max-problems to see them)\n";
  }
  char buffer[256];
  std::snprintf(buffer, sizeof buffer,
                "%s: %zu lines: %zu pose lines (%zu with NaN/Inf), %zu comment or blank, "
                "%zu quaternion(s) normalised%s\n",
                report.file.c_str(), report.lines, report.pose_lines, report.non_finite,
                report.comment_lines, report.normalised,
                report.has_confidence ? ", confidence column" : "");
  out += buffer;
  const std::string split_name(SplitName(report.split));
  std::snprintf(buffer, sizeof buffer,
                "split %s: %zu frames expected, %zu predicted, %zu not predicted (count as "
                "failures); %zu ignored (outside the split), %zu unknown\n",
                split_name.c_str(), report.expected, report.predicted, report.missing,
                report.ignored, report.unknown);
  out += buffer;
  if (!report.coverage.empty()) {
    std::snprintf(buffer, sizeof buffer, "  %-10s %9s %10s %11s %8s\n", "sequence", "expected",
                  "predicted", "non-finite", "missing");
    out += buffer;
    for (const SequenceCoverage& row : report.coverage) {
      std::snprintf(buffer, sizeof buffer, "  %-10s %9zu %10zu %11zu %8zu\n",
                    row.sequence.ToString().c_str(), row.expected, row.predicted, row.non_finite,
                    row.missing);
      out += buffer;
    }
  }
  if (report.inversion && report.inversion->frames > 0) {
    out += "inverted-poses check: median translation error " +
           Metres(report.inversion->median_dt_m_as_given) + " as read, " +
           Metres(report.inversion->median_dt_m_inverted) + " inverted (" +
           std::to_string(report.inversion->frames) + " frames with ground truth)\n";
  }
  if (report.quaternion_order && report.quaternion_order->frames > 0) {
    out += "quaternion-order check: median rotation error " +
           Degrees(report.quaternion_order->median_dr_deg_as_read) + " as qw qx qy qz, " +
           Degrees(report.quaternion_order->median_dr_deg_reordered) + " as qx qy qz qw\n";
  }
  out += report.file + ": " + (report.usable ? "usable" : "NOT usable") + " (" +
         std::to_string(report.errors) + " error(s), " + std::to_string(report.warnings) +
         " warning(s))\n";
  return out;
}

nlohmann::json ValidationReportToJson(const ValidationReport& report) {
  using nlohmann::json;
  json problems = json::array();
  for (const PoseFileProblem& p : report.problems) {
    problems.push_back({{"severity", SeverityName(p)},
                        {"code", p.code},
                        {"line", p.line},
                        {"other_line", p.other_line},
                        {"text", p.text},
                        {"message", p.message},
                        {"hint", p.hint}});
  }
  const auto examples = [](const std::vector<FrameExample>& list) {
    json out = json::array();
    for (const FrameExample& e : list)
      out.push_back({{"frame", e.frame.ToString()}, {"line", e.line}});
    return out;
  };
  json coverage = json::array();
  for (const SequenceCoverage& row : report.coverage) {
    coverage.push_back({{"sequence", row.sequence.ToString()},
                        {"expected", row.expected},
                        {"predicted", row.predicted},
                        {"non_finite", row.non_finite},
                        {"missing", row.missing}});
  }
  json inversion = nullptr;
  if (report.inversion) {
    inversion = {{"frames", report.inversion->frames},
                 {"median_dt_m_as_given", report.inversion->median_dt_m_as_given},
                 {"median_dt_m_inverted", report.inversion->median_dt_m_inverted},
                 {"looks_inverted", report.inversion->looks_inverted}};
  }
  json quaternion_order = nullptr;
  if (report.quaternion_order) {
    const QuaternionOrderCheck& q = *report.quaternion_order;
    quaternion_order = {{"frames", q.frames},
                        {"median_dr_deg_as_read", q.median_dr_deg_as_read},
                        {"median_dr_deg_reordered", q.median_dr_deg_reordered},
                        {"frames_better_reordered", q.frames_better_reordered},
                        {"looks_xyzw", q.looks_xyzw}};
  }
  return {{"schema", kValidationReportSchemaId},
          {"file", report.file},
          {"split", SplitName(report.split)},
          {"convention", PoseConventionName(report.convention)},
          {"usable", report.usable},
          {"errors", report.errors},
          {"warnings", report.warnings},
          {"problems_dropped", report.problems_dropped},
          {"has_confidence", report.has_confidence},
          {"counts",
           {{"lines", report.lines},
            {"comment_lines", report.comment_lines},
            {"pose_lines", report.pose_lines},
            {"normalised", report.normalised},
            {"non_finite", report.non_finite},
            {"ignored", report.ignored},
            {"unknown", report.unknown},
            {"expected", report.expected},
            {"predicted", report.predicted},
            {"missing", report.missing}}},
          {"problems", std::move(problems)},
          {"ignored_examples", examples(report.ignored_examples)},
          {"unknown_examples", examples(report.unknown_examples)},
          {"coverage", std::move(coverage)},
          {"inversion_check", std::move(inversion)},
          {"quaternion_order_check", std::move(quaternion_order)}};
}

}  // namespace rio10
