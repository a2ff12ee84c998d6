// End to end: the real `rio10` binary validates a real-format ground-truth file of 40,000
// lines (the ten official val sequences) and a copy of it with one planted defect of every
// kind of docs/FORMATS.md#pose-files at known lines.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <zlib.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "eval/dataset/benchmark.h"
#include "eval/formats/pose_file.h"
#include "metrics/base/gzip.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr int kFramesPerSequence = 4000;

// <build>/rio10: from RIO10_BINARY_DIR (set by CTest), else next to this test's folder.
fs::path Rio10Binary() {
  if (std::getenv("RIO10_BINARY_DIR") != nullptr) return testing::BinaryDir() / "rio10";
  std::error_code ec;
  return fs::read_symlink("/proc/self/exe", ec).parent_path().parent_path() / "rio10";
}

struct CliRun {
  int exit_code = -1;
  std::string output;  // stdout
  std::string errors;  // stderr
};

std::string ShellQuote(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Runs `rio10 ARGS` in `dir` (so messages name files as given).
CliRun RunRio10(const fs::path& dir, const std::string& args) {
  const std::string command = "cd " + ShellQuote(dir.string()) + " && " +
                              ShellQuote(Rio10Binary().string()) + " " + args + " >stdout.txt" +
                              " 2>stderr.txt";
  const int status = std::system(command.c_str());
  CliRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.output = testing::ReadTextFile(dir / "stdout.txt");
  run.errors = testing::ReadTextFile(dir / "stderr.txt");
  return run;
}

// Official-looking ground truth: every val sequence, frames 0..3999, unit quaternions printed
// with 9 decimals (as the official GT_RIO10.txt does), translations in a room-sized box.
std::vector<std::string> GroundTruthLines() {
  std::mt19937 random(20261212);
  std::normal_distribution<double> gauss(0, 1);
  std::uniform_real_distribution<double> box(-4, 4);
  std::vector<std::string> lines = {"# RIO10 ground truth: frame_id qw qx qy qz tx ty tz"};
  for (const SequenceId sequence : Benchmark::Official().Sequences(Split::kVal)) {
    for (int i = 0; i < kFramesPerSequence; ++i) {
      std::array<double, 4> q;
      double norm = 0;
      for (double& v : q) {
        v = gauss(random);
        norm += v * v;
      }
      norm = std::sqrt(norm);
      char buffer[200];
      std::snprintf(buffer, sizeof buffer, "%s %.9f %.9f %.9f %.9f %.6f %.6f %.6f",
                    FrameId{sequence, i}.ToString().c_str(), q[0] / norm, q[1] / norm, q[2] / norm,
                    q[3] / norm, box(random), box(random), 0.5 + box(random) / 8);
      lines.push_back(buffer);
    }
  }
  return lines;
}

std::string Join(const std::vector<std::string>& lines, const std::string& end = "\n") {
  std::string text;
  for (const std::string& line : lines) text += line + end;
  return text;
}

std::vector<std::string> Columns(const std::string& line) {
  std::vector<std::string> columns;
  std::size_t start = 0;
  while (start < line.size()) {
    const std::size_t space = line.find(' ', start);
    columns.push_back(line.substr(start, space - start));
    if (space == std::string::npos) break;
    start = space + 1;
  }
  return columns;
}

std::string JoinColumns(const std::vector<std::string>& columns) {
  std::string line;
  for (const std::string& c : columns) line += (line.empty() ? "" : " ") + c;
  return line;
}

class ValidateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(Rio10Binary()))
        << "the rio10 binary is not at " << Rio10Binary()
        << ": build it first (cmake --build BUILD --target rio10), or set RIO10_BINARY_DIR to "
           "the build folder holding it";
    truth_ = GroundTruthLines();
    ASSERT_EQ(truth_.size(), 40001u);
    testing::WriteTextFile(dir_ / "GT.txt", Join(truth_));
  }

  testing::TempDir dir_;
  std::vector<std::string> truth_;
};

TEST_F(ValidateCli, CleanFileExitsZero) {
  const CliRun run = RunRio10(dir_.path(), "validate --split val --ground-truth GT.txt GT.txt");
  EXPECT_EQ(run.exit_code, 0) << run.output << run.errors;
  EXPECT_THAT(run.output, HasSubstr("GT.txt: usable (0 error(s), 0 warning(s))"));
  EXPECT_THAT(run.output, HasSubstr("split val: 40000 frames expected, 40000 predicted"));
}

TEST_F(ValidateCli, BomCrlfTabsAndNoFinalNewlineAreFine) {
  std::vector<std::string> lines = truth_;
  for (std::size_t i = 1; i < lines.size(); i += 7) {
    std::vector<std::string> columns = Columns(lines[i]);
    lines[i] = columns[0] + "\t" + JoinColumns({columns.begin() + 1, columns.end()}) + " \t";
  }
  std::string text = "\xEF\xBB\xBF" + Join(lines, "\r\n");
  text.resize(text.size() - 2);  // no final line end
  testing::WriteTextFile(dir_ / "PRED.txt", text);
  const CliRun run = RunRio10(dir_.path(), "validate --split val --ground-truth GT.txt PRED.txt");
  EXPECT_EQ(run.exit_code, 0) << run.output << run.errors;
  EXPECT_THAT(run.output, HasSubstr("40000 predicted, 0 not predicted"));
}

TEST_F(ValidateCli, GzipPredictionIsRead) {
  const std::string text = Join(truth_);
  gzFile out = gzopen((dir_ / "PRED.txt.gz").c_str(), "wb");
  ASSERT_NE(out, nullptr);
  ASSERT_EQ(gzwrite(out, text.data(), static_cast<unsigned>(text.size())),
            static_cast<int>(text.size()));
  ASSERT_EQ(gzclose(out), Z_OK);
  const CliRun run =
      RunRio10(dir_.path(), "validate --split val --ground-truth GT.txt PRED.txt.gz");
  EXPECT_EQ(run.exit_code, 0) << run.output << run.errors;
}

// Replays the finding on `rio10 validate`: a gzip of far more unique lines than the split has
// frames (here 81,001 for a split of 40,000) is refused after decoding, before parsing, with
// the count and the limit; a gzip file inside a gzip file is refused naming the file.
TEST_F(ValidateCli, FarMoreLinesThanTheSplitHasFramesOrNestedGzipAreRefused) {
  std::string text = Join(truth_);  // 40,001 lines
  for (int i = 0; i < 41000; ++i) {
    text += FrameId{SequenceId{1, 3}, i}.ToString() + " 1 0 0 0 0 0 0\n";
  }
  testing::WriteTextFile(dir_ / "PRED.txt.gz", Gzip(text));
  CliRun run = RunRio10(dir_.path(), "validate --split val --ground-truth GT.txt PRED.txt.gz");
  EXPECT_EQ(run.exit_code, 1) << run.output << run.errors;
  EXPECT_THAT(run.errors, HasSubstr("rio10 validate: PRED.txt.gz has 81001 lines, more than the "
                                    "81000 allowed for 40000 frames"));
  EXPECT_EQ(run.output, "");
  text.resize(text.rfind('\n', text.size() - 2) + 1);  // at the limit: validated
  testing::WriteTextFile(dir_ / "PRED.txt.gz", Gzip(text));
  run = RunRio10(dir_.path(), "validate --split val --ground-truth GT.txt PRED.txt.gz");
  EXPECT_EQ(run.exit_code, 0) << run.output << run.errors;

  testing::WriteTextFile(dir_ / "NESTED.gz", Gzip(Gzip(Join(truth_))));
  run = RunRio10(dir_.path(), "validate --split val --ground-truth GT.txt NESTED.gz");
  EXPECT_EQ(run.exit_code, 1) << run.output << run.errors;
  EXPECT_THAT(run.errors, HasSubstr("rio10 validate: NESTED.gz: a gzip file inside a gzip file"));
}

TEST_F(ValidateCli, EveryPlantedDefectIsListedWithItsLine) {
  std::vector<std::string> lines = truth_;
  // Line numbers are 1-based: lines[n - 1] is line n.
  const auto at = [&](int line) -> std::string& { return lines[line - 1]; };
  const auto column = [&](int line, std::size_t index, const std::string& value) {
    std::vector<std::string> columns = Columns(at(line));
    columns[index] = value;
    at(line) = JoinColumns(columns);
  };
  // Fatal defects.
  const int column_count = 1234;
  at(column_count) = at(column_count).substr(0, at(column_count).rfind(' '));  // 7 columns
  const int bad_number = 5021;
  column(bad_number, 6, "1.2.3");
  const int bad_frame_id = 9999;
  column(bad_frame_id, 0, "seq03_02/frame-9999");
  const int bad_norm = 17000;
  column(bad_norm, 1, "0.1");
  column(bad_norm, 2, "0.1");
  column(bad_norm, 3, "0.1");
  column(bad_norm, 4, "0.1");
  const int duplicate_first = 22222, duplicate_second = 22300;
  at(duplicate_second) = at(duplicate_first);
  const int bad_confidence = 30003;
  at(bad_confidence) += " -1";
  // Not fatal: counted or warned.
  const int non_finite = 12345;
  column(non_finite, 5, "nan");
  const int normalised = 25000;
  {
    std::vector<std::string> columns = Columns(at(normalised));
    for (int c = 1; c <= 4; ++c) columns[c] = std::to_string(std::stod(columns[c]) * 1.01);
    at(normalised) = JoinColumns(columns);
  }
  const int unknown = 33333;
  column(unknown, 0, "seq08_02/frame-999999");
  lines.push_back("seq01_03/frame-000000 1 0 0 0 0 0 0");  // a test frame: ignored
  const int ignored = static_cast<int>(lines.size());
  testing::WriteTextFile(dir_ / "PRED.txt", Join(lines));

  const CliRun run = RunRio10(dir_.path(), "validate --split val --ground-truth GT.txt PRED.txt");
  EXPECT_EQ(run.exit_code, 1) << run.output << run.errors;
  const auto listed = [&](int line, const std::string& severity) {
    return "PRED.txt:" + std::to_string(line) + ": " + severity + ": ";
  };
  EXPECT_THAT(run.output, HasSubstr(listed(column_count, "error") + "expected 8 or 9 columns"));
  EXPECT_THAT(run.output, HasSubstr(listed(bad_number, "error") + "column 7 (ty) \"1.2.3\""));
  EXPECT_THAT(run.output,
              HasSubstr(listed(bad_frame_id, "error") + "frame id \"seq03_02/frame-9999\""));
  EXPECT_THAT(run.output, HasSubstr(listed(bad_norm, "error") + "quaternion (qw qx qy qz) has "
                                                                "norm 0.2"));
  EXPECT_THAT(run.output, HasSubstr(listed(duplicate_second, "error") + "frame"));
  EXPECT_THAT(run.output, HasSubstr("appears twice: on line " + std::to_string(duplicate_first) +
                                    " and line " + std::to_string(duplicate_second)));
  EXPECT_THAT(run.output, HasSubstr(listed(bad_confidence, "error") + "confidence \"-1\""));
  EXPECT_THAT(run.output, HasSubstr(listed(non_finite, "warning") + "1 line holds NaN or Inf"));
  EXPECT_THAT(run.output, HasSubstr(listed(normalised, "warning") + "quaternion norm 1.01"));
  EXPECT_THAT(run.output, HasSubstr(listed(unknown, "warning") + "1 frame(s) of val sequences"));
  EXPECT_THAT(run.output,
              HasSubstr(listed(ignored, "warning") + "1 frame(s) of sequences outside"));
  EXPECT_THAT(run.output, HasSubstr("PRED.txt: warning: 8 of 40000 frames of the val split are "
                                    "not predicted (1 of them with NaN/Inf)"));
  EXPECT_THAT(run.output, HasSubstr("PRED.txt: NOT usable (6 error(s), "));
  // Every line of the text report that is an error names one of the planted lines.
  EXPECT_THAT(run.output, Not(HasSubstr("PRED.txt:1: ")));

  const CliRun json_run =
      RunRio10(dir_.path(), "validate --split val --ground-truth GT.txt --json PRED.txt");
  EXPECT_EQ(json_run.exit_code, 1) << json_run.errors;
  const nlohmann::json report = nlohmann::json::parse(json_run.output, nullptr, false);
  ASSERT_FALSE(report.is_discarded()) << "--json output does not parse:\n" << json_run.output;
  EXPECT_EQ(report["usable"], false);
  EXPECT_EQ(report["errors"], 6);
  EXPECT_EQ(report["counts"]["expected"], 40000);
  EXPECT_EQ(report["counts"]["missing"], 8);
  EXPECT_EQ(report["counts"]["non_finite"], 1);
  EXPECT_EQ(report["counts"]["normalised"], 1);
  EXPECT_EQ(report["counts"]["ignored"], 1);
  EXPECT_EQ(report["counts"]["unknown"], 1);
  std::map<int, std::string> errors;
  for (const auto& p : report["problems"]) {
    if (p["severity"] == "error") errors[p["line"].get<int>()] = p["code"];
  }
  EXPECT_EQ(errors, (std::map<int, std::string>{{column_count, "column-count"},
                                                {bad_number, "bad-number"},
                                                {bad_frame_id, "bad-frame-id"},
                                                {bad_norm, "quaternion-norm"},
                                                {duplicate_second, "duplicate-frame"},
                                                {bad_confidence, "bad-confidence"}}));
}

TEST_F(ValidateCli, InvertedPosesAreHinted) {
  // World-to-camera versions of the ground-truth poses, by the toolkit's own writer.
  const PoseFile truth = ParsePoseFile(Join(truth_), "GT.txt");
  ASSERT_TRUE(WritePoseFile(dir_ / "PRED.txt", truth.records, PoseConvention::kWorldToCamera));
  const CliRun run = RunRio10(dir_.path(), "validate --split val --ground-truth GT.txt PRED.txt");
  EXPECT_EQ(run.exit_code, 0) << run.output << run.errors;
  EXPECT_THAT(run.output, HasSubstr("the poses look inverted"));
  EXPECT_THAT(run.output, HasSubstr("--convention world-to-camera"));
  const CliRun fixed =
      RunRio10(dir_.path(),
               "validate --split val --ground-truth GT.txt --convention world-to-camera PRED.txt");
  EXPECT_EQ(fixed.exit_code, 0);
  EXPECT_THAT(fixed.output, Not(HasSubstr("the poses look inverted")));
}

TEST_F(ValidateCli, KaptureTrajectoriesAreRead) {
  const PoseFile truth = ParsePoseFile(Join(truth_), "GT.txt");
  ASSERT_TRUE(WritePoseFile(dir_ / "trajectories.txt", truth.records, PoseConvention::kKapture));
  const CliRun run =
      RunRio10(dir_.path(),
               "validate --split val --ground-truth GT.txt --convention kapture trajectories.txt");
  EXPECT_EQ(run.exit_code, 0) << run.output << run.errors;
  EXPECT_THAT(run.output, HasSubstr("40000 predicted, 0 not predicted"));
  EXPECT_THAT(run.output, Not(HasSubstr("the poses look inverted")));
}

TEST_F(ValidateCli, WrongSplitIsAnErrorWithHint) {
  const CliRun run = RunRio10(dir_.path(), "validate --split test --ground-truth GT.txt GT.txt");
  // GT.txt holds only val frames: no test frame to check against.
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.errors, HasSubstr("holds no frame of the test split"));
}

TEST_F(ValidateCli, NonFiniteGroundTruthIsUnusableNotDropped) {
  // A NaN ground-truth pose must not silently remove its frame from the expected frames.
  std::vector<std::string> truth = truth_;
  std::vector<std::string> columns = Columns(truth[7]);  // line 8
  columns[5] = "nan";
  truth[7] = JoinColumns(columns);
  testing::WriteTextFile(dir_ / "GT_NAN.txt", Join(truth));
  const CliRun run = RunRio10(dir_.path(), "validate --split val --ground-truth GT_NAN.txt GT.txt");
  EXPECT_EQ(run.exit_code, 1) << run.output << run.errors;
  EXPECT_THAT(run.errors, HasSubstr("GT_NAN.txt:8: error: ground-truth pose of " + columns[0] +
                                    " holds NaN or Inf"));
}

TEST_F(ValidateCli, BadArgumentsExitTwo) {
  testing::WriteTextFile(dir_ / "PRED.txt", Join(truth_));
  EXPECT_EQ(RunRio10(dir_.path(), "validate --split val PRED.txt").exit_code, 2);
  const CliRun both =
      RunRio10(dir_.path(), "validate --split val --ground-truth GT.txt --data . PRED.txt");
  EXPECT_EQ(both.exit_code, 2);
  const CliRun missing =
      RunRio10(dir_.path(), "validate --split val --ground-truth GT.txt NOPE.txt");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.errors, HasSubstr("NOPE.txt"));
  EXPECT_EQ(
      RunRio10(dir_.path(), "validate --split train --ground-truth GT.txt PRED.txt").exit_code, 2);
  EXPECT_EQ(
      RunRio10(dir_.path(), "validate --split val --ground-truth GT.txt --convention xyz PRED.txt")
          .exit_code,
      2);
  const CliRun help = RunRio10(dir_.path(), "validate --help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* option : {"--split", "--ground-truth", "--data", "--convention", "--json",
                             "--max-problems", "PRED"}) {
    EXPECT_THAT(help.output, HasSubstr(option));
  }
}

TEST_F(ValidateCli, DataRootGivesTheFrameList) {
  // A dataset tree with pose.txt files for two frames of each val sequence.
  const fs::path root = dir_ / "data";
  std::vector<std::string> lines;
  for (const SequenceId sequence : Benchmark::Official().Sequences(Split::kVal)) {
    for (int i = 0; i < 2; ++i) {
      const fs::path seq_dir =
          root / ("seq" + sequence.ToString().substr(3, 2)) / sequence.ToString();
      testing::WriteTextFile(seq_dir / (FrameId{sequence, i}.FileStem() + ".pose.txt"),
                             "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
      lines.push_back(FrameId{sequence, i}.ToString() + " 1 0 0 0 0 0 0");
    }
  }
  lines.pop_back();
  testing::WriteTextFile(dir_ / "PRED.txt", Join(lines));
  const CliRun run = RunRio10(dir_.path(), "validate --split val --data data PRED.txt");
  EXPECT_EQ(run.exit_code, 0) << run.output << run.errors;
  EXPECT_THAT(run.output,
              HasSubstr("split val: 20 frames expected, 19 predicted, 1 not predicted"));
}

}  // namespace
}  // namespace rio10
