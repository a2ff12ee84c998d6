// `rio10 eval` / `rio10 filters` / `rio10 pack-depth` from the command line: exit codes and
// messages that name the file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "eval/cli/verbs.h"
#include "eval/dataset/dataset.h"
#include "metrics/base/gzip.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

int RunVerb(int (*verb)(int, char**), std::vector<std::string> args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  return verb(static_cast<int>(argv.size()), argv.data());
}

// The JSON Schema keywords schemas/summary.schema.json uses (draft 2020-12 subset: $ref to
// #/$defs, type, const, enum, oneOf, required, properties, items, minimum, maximum,
// exclusiveMinimum, minItems, maxItems, pattern); appends one message per violation.
void CheckSchema(const nlohmann::json& value, const nlohmann::json& schema,
                 const nlohmann::json& root, const std::string& where,
                 std::vector<std::string>* errors) {
  if (schema.contains("$ref")) {
    const std::string ref = schema["$ref"];
    ASSERT_EQ(ref.rfind("#/$defs/", 0), 0u) << ref;
    CheckSchema(value, root["$defs"][ref.substr(8)], root, where, errors);
  }
  if (schema.contains("type")) {
    const std::string type = schema["type"];
    const bool ok = type == "null"      ? value.is_null()
                    : type == "object"  ? value.is_object()
                    : type == "array"   ? value.is_array()
                    : type == "string"  ? value.is_string()
                    : type == "boolean" ? value.is_boolean()
                    : type == "integer" ? value.is_number_integer()
                    : type == "number"  ? value.is_number()
                                        : false;
    if (!ok) {
      errors->push_back(where + ": " + value.dump().substr(0, 60) + " is not of type " + type);
      return;
    }
  }
  if (schema.contains("const") && value != schema["const"]) {
    errors->push_back(where + ": not the const " + schema["const"].dump());
  }
  if (schema.contains("enum") &&
      std::find(schema["enum"].begin(), schema["enum"].end(), value) == schema["enum"].end()) {
    errors->push_back(where + ": " + value.dump() + " not in the enum");
  }
  if (value.is_number()) {
    const double x = value.get<double>();
    if (schema.contains("minimum") && x < schema["minimum"].get<double>()) {
      errors->push_back(where + ": " + value.dump() + " below the minimum");
    }
    if (schema.contains("maximum") && x > schema["maximum"].get<double>()) {
      errors->push_back(where + ": " + value.dump() + " above the maximum");
    }
    if (schema.contains("exclusiveMinimum") && x <= schema["exclusiveMinimum"].get<double>()) {
      errors->push_back(where + ": " + value.dump() + " not above the exclusive minimum");
    }
  }
  if (value.is_string() && schema.contains("pattern") &&
      !std::regex_search(value.get<std::string>(),
                         std::regex(schema["pattern"].get<std::string>()))) {
    errors->push_back(where + ": " + value.dump() + " does not match the pattern");
  }
  if (value.is_object()) {
    if (const auto required = schema.find("required"); required != schema.end()) {
      for (const auto& key : *required) {
        if (!value.contains(key.get<std::string>())) {
          errors->push_back(where + ": missing required key " + key.dump());
        }
      }
    }
    if (const auto properties = schema.find("properties"); properties != schema.end()) {
      for (const auto& [key, sub] : properties->items()) {
        if (value.contains(key)) CheckSchema(value[key], sub, root, where + "." + key, errors);
      }
    }
  }
  if (value.is_array()) {
    if (schema.contains("minItems") && value.size() < schema["minItems"].get<std::size_t>()) {
      errors->push_back(where + ": fewer items than minItems");
    }
    if (schema.contains("maxItems") && value.size() > schema["maxItems"].get<std::size_t>()) {
      errors->push_back(where + ": more items than maxItems");
    }
    if (schema.contains("items")) {
      for (std::size_t i = 0; i < value.size(); ++i) {
        CheckSchema(value[i], schema["items"], root, where + "[" + std::to_string(i) + "]", errors);
      }
    }
  }
  if (schema.contains("oneOf")) {
    int matched = 0;
    for (const auto& option : schema["oneOf"]) {
      std::vector<std::string> option_errors;
      CheckSchema(value, option, root, where, &option_errors);
      matched += option_errors.empty();
    }
    if (matched != 1) {
      errors->push_back(where + ": matches " + std::to_string(matched) + " of oneOf");
    }
  }
}

std::vector<std::string> SummarySchemaErrors(const nlohmann::json& summary) {
  std::ifstream in(testing::SourceDir() / "schemas" / "summary.schema.json");
  EXPECT_TRUE(in) << "schemas/summary.schema.json not found under " << testing::SourceDir()
                  << " (set RIO10_SOURCE_DIR)";
  if (!in) return {"no schema"};
  const nlohmann::json schema = nlohmann::json::parse(in);
  std::vector<std::string> errors;
  CheckSchema(summary, schema, schema, "summary", &errors);
  return errors;
}

class VerbEvalTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = dir_ / "root";
    testing::WriteTextFile(root_ / "metadata.json",
                           R"([{"train": "seq01_01", "val": "seq01_02", "test": ["seq01_03"]}])");
    testing::WriteTextFile(root_ / "intrinsics.txt", "seq01_02 756 756 270 480\n");
    for (int i = 0; i < 2; ++i) {
      const fs::path base = root_ / "seq01" / "seq01_02" / ("frame-00000" + std::to_string(i));
      Pose pose;
      pose.translation = {0.5 * i, 0, 0};
      ASSERT_TRUE(WritePoseMatrixFile(base.string() + ".pose.txt", pose));
      testing::WriteDepthPngFixture(base.string() + ".rendered.depth.png",
                                    DepthImage(54, 96, 2000));
    }
    testing::WriteTextFile(dir_ / "pred.txt",
                           "# predictions\n"
                           "seq01_02/frame-000000 1 0 0 0 0 0 0\n"
                           "seq01_02/frame-000001 1 0 0 0 0.6 0 0\n");
  }
  fs::path Depth(int i) const {
    return root_ / "seq01" / "seq01_02" /
           ("frame-00000" + std::to_string(i) + ".rendered.depth.png");
  }
  std::vector<std::string> EvalArgs() const {
    return {"eval",
            "--data",
            root_.string(),
            "--split",
            "val",
            "--quiet",
            (dir_ / "pred.txt").string(),
            "--out",
            (dir_ / "out").string()};
  }
  testing::TempDir dir_;
  fs::path root_;
};

TEST_F(VerbEvalTest, WritesOutputs) {
  EXPECT_EQ(RunVerb(RunEval, EvalArgs()), 0);
  const std::string errors = testing::ReadTextFile(dir_ / "out" / "errors.txt");
  EXPECT_EQ(errors.substr(0, errors.find('\n')), "seq01_02/frame-000000 0 0 0");
  EXPECT_TRUE(fs::exists(dir_ / "out" / "summary.json"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "report.html"));
}

TEST_F(VerbEvalTest, MissingDepthPngNamesTheFile) {
  fs::remove(Depth(1));
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunVerb(RunEval, EvalArgs()), 1);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find(Depth(1).string()), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "errors.txt"));  // nothing half-written
}

TEST_F(VerbEvalTest, AllZeroDepthNamesTheFile) {
  testing::WriteDepthPngFixture(Depth(0), DepthImage(54, 96, 0));
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunVerb(RunEval, EvalArgs()), 1);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find(Depth(0).string()), std::string::npos) << err;
  EXPECT_NE(err.find("no valid pixel"), std::string::npos) << err;
}

TEST_F(VerbEvalTest, ParseProblemsAreReportedByLine) {
  testing::WriteTextFile(dir_ / "pred.txt",
                         "seq01_02/frame-000000 1 0 0 0 0 0 0\nseq01_02/frame-000001 1 0 0\n");
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunVerb(RunEval, EvalArgs()), 1);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("pred.txt:2: error:"), std::string::npos) << err;
}

// The line bound of a split and the one gzip layer apply to `rio10 eval` as to uploads: a gzip
// of many newlines and a gzip file inside a gzip file are refused before parsing.
TEST_F(VerbEvalTest, FarMoreLinesThanTheSplitHasFramesOrNestedGzipAreRefused) {
  testing::WriteTextFile(dir_ / "pred.txt", Gzip(std::string(1u << 20, '\n'), 9));
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunVerb(RunEval, EvalArgs()), 1);
  std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(err, ::testing::HasSubstr((dir_ / "pred.txt").string() +
                                        " has 1048576 lines, more than the 1004 allowed for "
                                        "2 frames"));
  testing::WriteTextFile(dir_ / "pred.txt", Gzip(Gzip("seq01_02/frame-000000 1 0 0 0 0 0 0\n")));
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunVerb(RunEval, EvalArgs()), 1);
  err = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(
      err, ::testing::HasSubstr((dir_ / "pred.txt").string() + ": a gzip file inside a gzip file"));
  EXPECT_FALSE(fs::exists(dir_ / "out" / "errors.txt"));
}

TEST_F(VerbEvalTest, BadArgumentsExitTwo) {
  std::vector<std::string> args = EvalArgs();
  args[4] = "train";
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunVerb(RunEval, args), 2);
  ::testing::internal::GetCapturedStderr();
  // Files that do not exist are bad arguments too, named in the message.
  for (const auto& [index, value] : std::vector<std::pair<std::size_t, std::string>>{
           {2, (dir_ / "no-root").string()}, {6, (dir_ / "no-pred.txt").string()}}) {
    args = EvalArgs();
    args[index] = value;
    ::testing::internal::CaptureStderr();
    EXPECT_EQ(RunVerb(RunEval, args), 2) << value;
    EXPECT_THAT(::testing::internal::GetCapturedStderr(), ::testing::HasSubstr(value));
  }
  args = EvalArgs();
  args.push_back("--stats");
  args.push_back((dir_ / "no-stats.txt").string());
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunVerb(RunEval, args), 2);
  EXPECT_THAT(::testing::internal::GetCapturedStderr(), ::testing::HasSubstr("no-stats.txt"));
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunVerb(RunFilters, {"filters", "--stats", (dir_ / "no-stats.txt").string()}), 2);
  EXPECT_THAT(::testing::internal::GetCapturedStderr(), ::testing::HasSubstr("no-stats.txt"));
}

TEST_F(VerbEvalTest, FiltersAndPackDepth) {
  testing::WriteTextFile(
      dir_ / "stats.txt",
      "frame\tNSSD\tNCCOEFF\tSemanticChange\tGeometricChange\tVoL\tContext\tPoseNovelity\n"
      "seq01_02/frame-000000\t0.1\t0.9\t0.05\t10.0\t40.0\t3.0\t100.0\n"
      "seq01_02/frame-000001\t0.1\t0.9\t0.05\t10.0\t20.0\t3.0\t100.0\n");
  testing::WriteTextFile(dir_ / "errors.txt", "seq01_02/frame-000000 0 0 0.01\n");
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(RunVerb(RunFilters, {"filters", "--stats", (dir_ / "stats.txt").string(), "--errors",
                                 (dir_ / "errors.txt").string()}),
            0);
  const std::string out = ::testing::internal::GetCapturedStdout();
  // One line per filter: name (as in docs/METRICS.md), frames, score ("-" for an empty subset).
  auto line_of = [&](const std::string& name) {
    const std::size_t at = out.find("\n" + name + " ");
    return at == std::string::npos ? std::string()
                                   : out.substr(at + 1, out.find('\n', at + 1) - at - 1);
  };
  EXPECT_THAT(line_of("well-textured"), ::testing::MatchesRegex("well-textured +1  1\\.000"));
  EXPECT_THAT(line_of("texture-less"), ::testing::MatchesRegex("texture-less +1  0\\.000"));
  EXPECT_THAT(line_of("novel poses"), ::testing::MatchesRegex("novel poses +0  -"));

  EXPECT_EQ(RunVerb(RunPackDepth, {"pack-depth", "--data", root_.string(), "--split", "val",
                                   "--out", (dir_ / "val.depth").string(), "--quiet"}),
            0);
  std::vector<std::string> args = EvalArgs();
  args.push_back("--depth-store");
  args.push_back((dir_ / "val.depth").string());
  EXPECT_EQ(RunVerb(RunEval, args), 0);
  EXPECT_EQ(testing::ReadTextFile(dir_ / "out" / "errors.txt").substr(0, 27),
            "seq01_02/frame-000000 0 0 0");
}

TEST_F(VerbEvalTest, FiltersScoreTheSplitOfTheErrorsFile) {
  // stats.txt with val and test rows (as the official one): val errors must not count the
  // test frames as failures.
  testing::WriteTextFile(
      dir_ / "stats.txt",
      "frame\tNSSD\tNCCOEFF\tSemanticChange\tGeometricChange\tVoL\tContext\tPoseNovelity\n"
      "seq01_02/frame-000000\t0.1\t0.9\t0.05\t10.0\t40.0\t3.0\t100.0\n"
      "seq01_02/frame-000001\t0.1\t0.9\t0.05\t10.0\t20.0\t3.0\t100.0\n"
      "seq01_03/frame-000000\t0.1\t0.9\t0.05\t10.0\t40.0\t3.0\t100.0\n");
  testing::WriteTextFile(dir_ / "errors.txt", "seq01_02/frame-000000 0 0 0.01\n");
  const std::vector<std::string> args = {"filters",
                                         "--stats",
                                         (dir_ / "stats.txt").string(),
                                         "--errors",
                                         (dir_ / "errors.txt").string(),
                                         "--json"};
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunVerb(RunFilters, args), 0);
  const std::string err = ::testing::internal::GetCapturedStderr();
  const nlohmann::json out = nlohmann::json::parse(::testing::internal::GetCapturedStdout());
  EXPECT_THAT(err, ::testing::HasSubstr("scoring the rows of the val split"));
  ASSERT_EQ(out.size(), 9u);
  EXPECT_EQ(out[0]["name"], "well-textured");
  EXPECT_EQ(out[0]["frames"], 1);  // the test row is not counted
  EXPECT_DOUBLE_EQ(out[0]["e_f_0.15"].get<double>(), 1.0);

  // An explicit --split wins: the test row alone, unpredicted.
  std::vector<std::string> test_args = args;
  test_args.push_back("--split");
  test_args.push_back("test");
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(RunVerb(RunFilters, test_args), 0);
  const nlohmann::json test_out = nlohmann::json::parse(::testing::internal::GetCapturedStdout());
  EXPECT_EQ(test_out[0]["frames"], 1);
  EXPECT_DOUBLE_EQ(test_out[0]["e_f_0.15"].get<double>(), 0.0);
}

TEST_F(VerbEvalTest, SchemaCheckerCatchesViolations) {
  // The checker below must fail on what the schema forbids, or the next tests prove nothing.
  ASSERT_EQ(RunVerb(RunEval, EvalArgs()), 0);
  nlohmann::json summary =
      nlohmann::json::parse(testing::ReadTextFile(dir_ / "out" / "summary.json"));
  EXPECT_THAT(SummarySchemaErrors(summary), ::testing::IsEmpty());
  nlohmann::json broken = summary;
  broken["metrics"]["e_f_0.15"] = 1.5;
  broken["frames"].erase("predicted");
  broken["split"] = "train";
  broken["per_scene"][0]["scene"] = "scene01";
  broken["confidence"] = {{"precision", {1.0}}};
  EXPECT_EQ(SummarySchemaErrors(broken).size(), 5u)
      << ::testing::PrintToString(SummarySchemaErrors(broken));
}

TEST_F(VerbEvalTest, ConfidenceAndStatsGiveSchemaValidOutputs) {
  // Frame 0 is exact (correct), frame 1 is 0.1 m off (dt >= 0.05: not correct). Sorted by
  // confidence: (recall 0.5, precision 1), (recall 1, precision 0.5): area 0.5 + 0.25.
  testing::WriteTextFile(dir_ / "pred.txt",
                         "seq01_02/frame-000000 1 0 0 0 0 0 0 0.9\n"
                         "seq01_02/frame-000001 1 0 0 0 0.6 0 0 0.3\n");
  // stats.txt lacks frame 1: eval warns that the filters count one of the two frames.
  testing::WriteTextFile(
      dir_ / "stats.txt",
      "frame\tNSSD\tNCCOEFF\tSemanticChange\tGeometricChange\tVoL\tContext\tPoseNovelity\n"
      "seq01_02/frame-000000\t0.1\t0.9\t0.05\t10.0\t40.0\t3.0\t100.0\n");
  std::vector<std::string> args = EvalArgs();
  args.push_back("--stats");
  args.push_back((dir_ / "stats.txt").string());
  ::testing::internal::CaptureStderr();
  ASSERT_EQ(RunVerb(RunEval, args), 0);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(err, ::testing::HasSubstr("stats.txt: 1 of 2 ground-truth frames have no row"));

  const nlohmann::json summary =
      nlohmann::json::parse(testing::ReadTextFile(dir_ / "out" / "summary.json"));
  EXPECT_THAT(SummarySchemaErrors(summary), ::testing::IsEmpty());
  ASSERT_TRUE(summary["confidence"].is_object()) << summary.dump();
  EXPECT_DOUBLE_EQ(summary["confidence"]["auc"].get<double>(), 0.75);
  EXPECT_EQ(summary["confidence"]["recall"], nlohmann::json({0.0, 0.5, 1.0}));
  EXPECT_EQ(summary["confidence"]["precision"], nlohmann::json({1.0, 1.0, 0.5}));
  EXPECT_DOUBLE_EQ(summary["metrics"]["e_a_0.05m_5deg"].get<double>(), 0.5);
  ASSERT_TRUE(summary["filters"].is_array());
  EXPECT_EQ(summary["filters"].size(), 9u);
  EXPECT_EQ(summary["filters"][0]["name"], "well-textured");
  EXPECT_EQ(summary["filters"][0]["frames"], 1);
  EXPECT_DOUBLE_EQ(summary["filters"][0]["e_f_0.15"].get<double>(), 1.0);

  const std::string text = testing::ReadTextFile(dir_ / "out" / "summary.txt");
  EXPECT_THAT(text, ::testing::HasSubstr("AUC 0.7500"));
  EXPECT_THAT(text, ::testing::HasSubstr("Challenge filters"));  // thesis Tbl. 8.4
  EXPECT_THAT(text, ::testing::ContainsRegex("\nwell-textured +1 +1\\.000\n"));
  const std::string html = testing::ReadTextFile(dir_ / "out" / "report.html");
  EXPECT_THAT(html, ::testing::HasSubstr("Precision / recall by confidence"));
  EXPECT_THAT(html, ::testing::HasSubstr("Area under the curve: 0.75"));
  EXPECT_THAT(html, ::testing::HasSubstr("Challenge filters"));
}

TEST_F(VerbEvalTest, WithoutConfidenceOrStatsTheirEntriesAreNull) {
  ASSERT_EQ(RunVerb(RunEval, EvalArgs()), 0);
  const nlohmann::json summary =
      nlohmann::json::parse(testing::ReadTextFile(dir_ / "out" / "summary.json"));
  EXPECT_THAT(SummarySchemaErrors(summary), ::testing::IsEmpty());
  EXPECT_TRUE(summary["confidence"].is_null());
  EXPECT_TRUE(summary["filters"].is_null());
  EXPECT_TRUE(summary["change_correlation"].is_null());
  EXPECT_THAT(testing::ReadTextFile(dir_ / "out" / "report.html"),
              ::testing::Not(::testing::HasSubstr("Precision / recall by confidence")));
}

// A --data folder that does not exist is a bad argument (exit 2) in every verb that reads a
// dataset; one that exists but is no dataset is unusable input (exit 1).
TEST_F(VerbEvalTest, MissingDataFolderIsABadArgument) {
  const std::string missing = (dir_ / "no-such-root").string();
  const std::string out = (dir_ / "out.txt").string();
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunVerb(RunPackDepth, {"pack-depth", "--data", missing, "--out", out, "--quiet"}), 2);
  EXPECT_EQ(RunVerb(RunBaseline, {"baseline", "--data", missing, "--out", out, "--quiet"}), 2);
  std::vector<std::string> eval_args = EvalArgs();
  eval_args[2] = missing;
  EXPECT_EQ(RunVerb(RunEval, eval_args), 2);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(err, ::testing::HasSubstr("no-such-root: dataset folder not found"));

  testing::WriteTextFile(dir_ / "not-a-dataset" / "metadata.json", "{");
  const std::string broken = (dir_ / "not-a-dataset").string();
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunVerb(RunPackDepth, {"pack-depth", "--data", broken, "--out", out, "--quiet"}), 1);
  EXPECT_EQ(RunVerb(RunBaseline, {"baseline", "--data", broken, "--out", out, "--quiet"}), 1);
  ::testing::internal::GetCapturedStderr();
}

}  // namespace
}  // namespace rio10
