#include "submissions/validation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <string>

#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;

// Split frames: seq01_02 frames 0..9 and seq02_02 frames 0..4 (15 frames).
std::vector<FrameId> SplitFrames() {
  std::vector<FrameId> frames;
  for (int i = 0; i < 10; ++i) frames.push_back(FrameId{SequenceId{1, 2}, i});
  for (int i = 0; i < 5; ++i) frames.push_back(FrameId{SequenceId{2, 2}, i});
  return frames;
}

// Ground truth for the split frames: identity rotation turned a bit, centres spread out.
std::vector<PoseRecord> GroundTruth() {
  std::vector<PoseRecord> truth;
  int i = 0;
  for (const FrameId& frame : SplitFrames()) {
    PoseRecord record;
    record.frame = frame;
    record.world_from_cam.rotation =
        Eigen::Quaterniond(Eigen::AngleAxisd(0.4 * i, Eigen::Vector3d(0.2, 1, 0.1).normalized()));
    record.world_from_cam.translation = {1.0 + 0.3 * i, -2.0 + 0.1 * i, 1.5};
    truth.push_back(record);
    ++i;
  }
  return truth;
}

std::string Line(const std::string& frame) { return frame + " 1 0 0 0 0 0 0\n"; }

const PoseFileProblem* Find(const ValidationReport& report, std::string_view code) {
  for (const PoseFileProblem& p : report.problems) {
    if (p.code == code) return &p;
  }
  return nullptr;
}

TEST(Validation, CompleteFileIsUsableWithFullCoverage) {
  const PoseFile file = ParsePoseFile(FormatPoseFile(GroundTruth()), "PRED.txt");
  const auto truth = GroundTruth();
  const ValidationReport report = ValidatePoseFile(file, Split::kVal, SplitFrames(), &truth);
  EXPECT_TRUE(report.usable);
  EXPECT_EQ(report.errors, 0u);
  EXPECT_EQ(report.warnings, 0u);
  EXPECT_EQ(report.expected, 15u);
  EXPECT_EQ(report.predicted, 15u);
  EXPECT_EQ(report.missing, 0u);
  ASSERT_EQ(report.coverage.size(), 2u);
  EXPECT_EQ(report.coverage[0].sequence, (SequenceId{1, 2}));
  EXPECT_EQ(report.coverage[0].expected, 10u);
  EXPECT_EQ(report.coverage[1].predicted, 5u);
  ASSERT_TRUE(report.inversion);
  EXPECT_EQ(report.inversion->frames, 15u);
  EXPECT_NEAR(report.inversion->median_dt_m_as_given, 0.0, 1e-12);
  EXPECT_FALSE(report.inversion->looks_inverted);
  EXPECT_THAT(FormatValidationText(report),
              HasSubstr("PRED.txt: usable (0 error(s), 0 warning(s))"));
}

TEST(Validation, IgnoredAndUnknownFramesAreCountedWithExamples) {
  std::string text;
  for (const FrameId& frame : SplitFrames()) text += Line(frame.ToString());
  text += Line("seq01_03/frame-000000");  // line 16: a test sequence
  text += Line("seq01_03/frame-000001");  // line 17
  text += Line("seq01_02/frame-000500");  // line 18: val sequence, not a split frame
  const PoseFile file = ParsePoseFile(text, "PRED.txt");
  ValidationOptions options;
  options.max_examples = 1;
  options.benchmark = &Benchmark::Official();
  const ValidationReport report =
      ValidatePoseFile(file, Split::kVal, SplitFrames(), nullptr, options);
  EXPECT_TRUE(report.usable);
  EXPECT_EQ(report.ignored, 2u);
  EXPECT_EQ(report.unknown, 1u);
  ASSERT_EQ(report.ignored_examples.size(), 1u);
  EXPECT_EQ(report.ignored_examples[0].line, 16);
  EXPECT_EQ(report.ignored_examples[0].frame.ToString(), "seq01_03/frame-000000");
  const PoseFileProblem* ignored = Find(report, "ignored-frames");
  ASSERT_NE(ignored, nullptr);
  EXPECT_FALSE(ignored->is_error());
  EXPECT_EQ(ignored->line, 16);
  EXPECT_THAT(ignored->message, HasSubstr("2 frame(s)"));
  EXPECT_THAT(ignored->message, HasSubstr("seq01_03/frame-000000 (line 16), ..."));
  EXPECT_THAT(ignored->hint, HasSubstr("--split test"));
  const PoseFileProblem* unknown = Find(report, "unknown-frames");
  ASSERT_NE(unknown, nullptr);
  EXPECT_EQ(unknown->line, 18);
  EXPECT_THAT(unknown->message, HasSubstr("seq01_02/frame-000500"));
  EXPECT_EQ(report.warnings, 2u);
}

TEST(Validation, IgnoredHintNamesTheSplitAlsoBesideUnknownSequences) {
  // One test frame and one frame of a sequence outside the benchmark (a tie): the hint names
  // the test split and counts the other apart, instead of calling all of them non-benchmark.
  std::string text;
  for (const FrameId& frame : SplitFrames()) text += Line(frame.ToString());
  text += Line("seq01_03/frame-000000");
  text += Line("seq99_02/frame-000000");
  ValidationOptions options;
  options.benchmark = &Benchmark::Official();
  const ValidationReport report = ValidatePoseFile(ParsePoseFile(text, "PRED.txt"), Split::kVal,
                                                   SplitFrames(), nullptr, options);
  const PoseFileProblem* ignored = Find(report, "ignored-frames");
  ASSERT_NE(ignored, nullptr);
  EXPECT_THAT(ignored->hint, HasSubstr("most belong to the test split"));
  EXPECT_THAT(ignored->hint, HasSubstr("use --split test"));
  EXPECT_THAT(ignored->hint, HasSubstr("1 are of sequences that are not part of the benchmark"));

  // Only test frames: "they belong", no word about other sequences.
  std::string only_test;
  for (const FrameId& frame : SplitFrames()) only_test += Line(frame.ToString());
  only_test += Line("seq01_03/frame-000000");
  const ValidationReport test_only = ValidatePoseFile(ParsePoseFile(only_test, "PRED.txt"),
                                                      Split::kVal, SplitFrames(), nullptr, options);
  const PoseFileProblem* hint = Find(test_only, "ignored-frames");
  ASSERT_NE(hint, nullptr);
  EXPECT_THAT(hint->hint, HasSubstr("they belong to the test split"));
  EXPECT_THAT(hint->hint, ::testing::Not(HasSubstr("not part of the benchmark")));
}

TEST(Validation, MissingFramesAreFailuresPerSequence) {
  std::string text;
  for (int i = 0; i < 10; ++i) {
    if (i == 3 || i == 7) continue;
    text += Line("seq01_02/frame-00000" + std::to_string(i));
  }
  text += "seq01_02/frame-000007 nan 0 0 0 0 0 0\n";
  const PoseFile file = ParsePoseFile(text, "PRED.txt");
  const ValidationReport report = ValidatePoseFile(file, Split::kVal, SplitFrames());
  EXPECT_TRUE(report.usable);
  EXPECT_EQ(report.expected, 15u);
  EXPECT_EQ(report.predicted, 8u);
  EXPECT_EQ(report.missing, 7u);
  EXPECT_EQ(report.non_finite, 1u);
  EXPECT_EQ(report.coverage[0].expected, 10u);
  EXPECT_EQ(report.coverage[0].predicted, 8u);
  EXPECT_EQ(report.coverage[0].non_finite, 1u);
  EXPECT_EQ(report.coverage[0].missing, 2u);
  EXPECT_EQ(report.coverage[1].missing, 5u);
  const PoseFileProblem* missing = Find(report, "missing-frames");
  ASSERT_NE(missing, nullptr);
  EXPECT_FALSE(missing->is_error());
  EXPECT_THAT(
      missing->message,
      HasSubstr("7 of 15 frames of the val split are not predicted (1 of them with NaN/Inf)"));
  const std::string text_report = FormatValidationText(report);
  EXPECT_THAT(text_report, HasSubstr("  seq01_02          10          8           1        2\n"));
}

TEST(Validation, NoMatchingFrameIsAnErrorWithSplitHint) {
  const PoseFile file =
      ParsePoseFile(Line("seq01_03/frame-000000") + Line("seq01_04/frame-000001"), "PRED.txt");
  ValidationOptions options;
  options.benchmark = &Benchmark::Official();
  const ValidationReport report =
      ValidatePoseFile(file, Split::kVal, SplitFrames(), nullptr, options);
  EXPECT_FALSE(report.usable);
  EXPECT_EQ(report.errors, 1u);
  const PoseFileProblem* none = Find(report, "no-matching-frame");
  ASSERT_NE(none, nullptr);
  EXPECT_TRUE(none->is_error());
  EXPECT_EQ(none->line, 0);
  EXPECT_THAT(none->message, HasSubstr("none of the 2 pose lines"));
  EXPECT_THAT(none->hint, HasSubstr("use --split test"));
  EXPECT_EQ(Find(report, "missing-frames"), nullptr);
  EXPECT_THAT(FormatValidationText(report), HasSubstr("PRED.txt: error: none of the 2 pose lines"));
}

TEST(Validation, ParserErrorsMakeTheReportUnusableAndKeepLineOrder) {
  std::string text;
  for (const FrameId& frame : SplitFrames()) text += Line(frame.ToString());
  text += "seq09_02/frame-000001 1 0 0 0 0 0 x\n";  // line 16: bad number
  text += Line("seq01_02/frame-000002");            // line 17: duplicate of line 3
  const PoseFile file = ParsePoseFile(text, "PRED.txt");
  const ValidationReport report = ValidatePoseFile(file, Split::kVal, SplitFrames());
  EXPECT_FALSE(report.usable);
  EXPECT_EQ(report.errors, 2u);
  ASSERT_EQ(report.problems.size(), 2u);
  EXPECT_EQ(report.problems[0].line, 16);
  EXPECT_EQ(report.problems[1].code, "duplicate-frame");
  const std::string out = FormatValidationText(report);
  EXPECT_THAT(out, HasSubstr("PRED.txt:16: error: column 8 (tz) \"x\" is not a number"));
  EXPECT_THAT(out, HasSubstr("  | seq09_02/frame-000001 1 0 0 0 0 0 x\n  hint: "));
  EXPECT_THAT(out, HasSubstr("PRED.txt:17: error: frame seq01_02/frame-000002 appears twice: on "
                             "line 3 and line 17"));
  EXPECT_THAT(out, HasSubstr("PRED.txt: NOT usable (2 error(s), 0 warning(s))"));
}

TEST(Validation, InvertedPosesGiveAConventionHint) {
  const auto truth = GroundTruth();
  const PoseFile file =
      ParsePoseFile(FormatPoseFile(truth, PoseConvention::kWorldToCamera), "PRED.txt");
  const ValidationReport report = ValidatePoseFile(file, Split::kVal, SplitFrames(), &truth);
  EXPECT_TRUE(report.usable);  // a warning, not an error
  ASSERT_TRUE(report.inversion);
  EXPECT_TRUE(report.inversion->looks_inverted);
  EXPECT_NEAR(report.inversion->median_dt_m_inverted, 0.0, 1e-9);
  EXPECT_GT(report.inversion->median_dt_m_as_given, 1.0);
  const PoseFileProblem* hint = Find(report, "inverted-poses");
  ASSERT_NE(hint, nullptr);
  EXPECT_FALSE(hint->is_error());
  EXPECT_THAT(hint->hint, HasSubstr("--convention world-to-camera"));

  // Read with the right convention, the same file is fine.
  PoseFileOptions options;
  options.convention = PoseConvention::kWorldToCamera;
  const PoseFile right =
      ParsePoseFile(FormatPoseFile(truth, PoseConvention::kWorldToCamera), "PRED.txt", options);
  const ValidationReport fixed = ValidatePoseFile(right, Split::kVal, SplitFrames(), &truth);
  EXPECT_FALSE(fixed.inversion->looks_inverted);
  EXPECT_EQ(Find(fixed, "inverted-poses"), nullptr);
}

TEST(Validation, NoInversionHintForMerelyBadPredictions) {
  auto predictions = GroundTruth();
  for (PoseRecord& record : predictions) record.world_from_cam.translation.x() += 0.5;
  const auto truth = GroundTruth();
  const PoseFile file = ParsePoseFile(FormatPoseFile(predictions), "PRED.txt");
  const ValidationReport report = ValidatePoseFile(file, Split::kVal, SplitFrames(), &truth);
  ASSERT_TRUE(report.inversion);
  EXPECT_NEAR(report.inversion->median_dt_m_as_given, 0.5, 1e-9);
  EXPECT_FALSE(report.inversion->looks_inverted);
}

// The file as scipy's as_quat() or Eigen's coeffs() would write it: `qx qy qz qw` in the
// columns of `qw qx qy qz`.
std::string XyzwFile(const std::vector<PoseRecord>& truth) {
  std::string text;
  char line[256];
  for (const PoseRecord& r : truth) {
    const Eigen::Quaterniond& q = r.world_from_cam.rotation;
    const Eigen::Vector3d& t = r.world_from_cam.translation;
    std::snprintf(line, sizeof line, "%s %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                  r.frame.ToString().c_str(), q.x(), q.y(), q.z(), q.w(), t.x(), t.y(), t.z());
    text += line;
  }
  return text;
}

TEST(Validation, QuaternionsInXyzwOrderGiveAHint) {
  const auto truth = GroundTruth();
  const PoseFile file = ParsePoseFile(XyzwFile(truth), "PRED.txt");
  const ValidationReport report = ValidatePoseFile(file, Split::kVal, SplitFrames(), &truth);
  EXPECT_TRUE(report.usable);
  ASSERT_TRUE(report.quaternion_order);
  EXPECT_TRUE(report.quaternion_order->looks_xyzw);
  EXPECT_NEAR(report.quaternion_order->median_dr_deg_reordered, 0.0, 1e-6);
  EXPECT_GT(report.quaternion_order->median_dr_deg_as_read, 20.0);
  EXPECT_FALSE(report.inversion->looks_inverted);
  const PoseFileProblem* hint = Find(report, "quaternion-order");
  ASSERT_NE(hint, nullptr);
  EXPECT_FALSE(hint->is_error());
  EXPECT_THAT(hint->message, HasSubstr("qx qy qz qw"));
  EXPECT_THAT(hint->hint, HasSubstr("qw qx qy qz"));
  EXPECT_THAT(FormatValidationText(report), HasSubstr("quaternion-order check:"));
  EXPECT_EQ(ValidationReportToJson(report)["quaternion_order_check"]["looks_xyzw"], true);

  // Control: the same poses in the right order raise nothing.
  const PoseFile right = ParsePoseFile(FormatPoseFile(truth), "PRED.txt");
  const ValidationReport fine = ValidatePoseFile(right, Split::kVal, SplitFrames(), &truth);
  EXPECT_FALSE(fine.quaternion_order->looks_xyzw);
  EXPECT_EQ(Find(fine, "quaternion-order"), nullptr);
  EXPECT_EQ(fine.warnings, 0u);
}

TEST(Validation, XyzwInAWorldToCameraFileIsFoundInTheColumnsAsWritten) {
  const auto truth = GroundTruth();
  std::vector<PoseRecord> inverted = truth;
  for (PoseRecord& r : inverted) r.world_from_cam = r.world_from_cam.Inverse();
  PoseFileOptions options;
  options.convention = PoseConvention::kWorldToCamera;
  const PoseFile file = ParsePoseFile(XyzwFile(inverted), "PRED.txt", options);
  const ValidationReport report = ValidatePoseFile(file, Split::kVal, SplitFrames(), &truth);
  ASSERT_TRUE(report.quaternion_order);
  EXPECT_TRUE(report.quaternion_order->looks_xyzw);
  EXPECT_NEAR(report.quaternion_order->median_dr_deg_reordered, 0.0, 1e-6);
}

TEST(Validation, HiddenGroundTruthGivesTheHintsWithoutNumbers) {
  const auto truth = GroundTruth();
  ValidationOptions options;
  options.withhold_check_numbers = true;
  for (const std::string& text :
       {XyzwFile(truth), FormatPoseFile(truth, PoseConvention::kWorldToCamera)}) {
    const PoseFile file = ParsePoseFile(text, "PRED.txt");
    const ValidationReport report =
        ValidatePoseFile(file, Split::kVal, SplitFrames(), &truth, options);
    EXPECT_FALSE(report.inversion);
    EXPECT_FALSE(report.quaternion_order);
    ASSERT_EQ(report.problems.size(), 1u);
    EXPECT_TRUE(report.problems[0].code == "inverted-poses" ||
                report.problems[0].code == "quaternion-order");
    EXPECT_EQ(report.problems[0].message.find_first_of("0123456789"), std::string::npos)
        << report.problems[0].message;
    const nlohmann::json json = ValidationReportToJson(report);
    EXPECT_TRUE(json["inversion_check"].is_null());
    EXPECT_TRUE(json["quaternion_order_check"].is_null());
  }
}

// The JSON has every key the schema requires, at every level, and only known problem codes.
void ExpectRequiredKeys(const nlohmann::json& value, const nlohmann::json& schema,
                        const nlohmann::json& root_schema, const std::string& where) {
  if (schema.contains("$ref")) {
    const std::string ref = schema["$ref"];  // "#/$defs/NAME"
    ExpectRequiredKeys(value, root_schema["$defs"][ref.substr(8)], root_schema, where);
    return;
  }
  if (schema.contains("required")) {
    ASSERT_TRUE(value.is_object()) << where;
    for (const auto& key : schema["required"]) {
      EXPECT_TRUE(value.contains(key.get<std::string>())) << where << " lacks " << key;
    }
    if (schema.value("additionalProperties", true) == false) {
      for (const auto& [key, unused] : value.items()) {
        EXPECT_TRUE(schema["properties"].contains(key)) << where << " has unknown key " << key;
      }
    }
  }
  if (schema.contains("enum")) {
    EXPECT_NE(std::find(schema["enum"].begin(), schema["enum"].end(), value), schema["enum"].end())
        << where << ": " << value << " not in the schema's enum";
  }
  if (schema.contains("properties") && value.is_object()) {
    for (const auto& [key, sub] : schema["properties"].items()) {
      if (value.contains(key)) ExpectRequiredKeys(value[key], sub, root_schema, where + "." + key);
    }
  }
  if (schema.contains("items") && value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) {
      ExpectRequiredKeys(value[i], schema["items"], root_schema,
                         where + "[" + std::to_string(i) + "]");
    }
  }
}

TEST(Validation, JsonReportHasTheSchemaKeys) {
  std::ifstream in(testing::SourceDir() / "schemas" / "validation_report.schema.json");
  ASSERT_TRUE(in) << "schemas/validation_report.schema.json not found under "
                  << testing::SourceDir() << " (set RIO10_SOURCE_DIR)";
  const nlohmann::json schema = nlohmann::json::parse(in);
  ASSERT_EQ(schema["$schema"], "https://json-schema.org/draft/2020-12/schema");

  std::string text;
  for (const FrameId& frame : SplitFrames()) {
    if (frame.index != 4) text += Line(frame.ToString());
  }
  text += "seq01_02/frame-000004 1 0 0 0 0 0\n";      // column count
  text += Line("seq01_03/frame-000000");              // ignored
  text += "seq01_02/frame-000009 nan 0 0 0 0 0 0\n";  // duplicate of a line above
  text += "seq01_02/frame-000050 0 0 0 1.1 0 0 0\n";  // unknown, normalised
  const auto truth = GroundTruth();
  const PoseFile file = ParsePoseFile(text, "PRED.txt");
  const ValidationReport report = ValidatePoseFile(file, Split::kVal, SplitFrames(), &truth);
  const nlohmann::json json = ValidationReportToJson(report);
  ExpectRequiredKeys(json, schema, schema, "report");
  EXPECT_EQ(json["schema"], schema["$id"]);
  EXPECT_EQ(json["schema"], kValidationReportSchemaId);
  EXPECT_EQ(json["usable"], false);
  EXPECT_EQ(json["split"], "val");
  EXPECT_EQ(json["counts"]["ignored"], 1);
  EXPECT_EQ(json["counts"]["unknown"], 1);
  EXPECT_EQ(json["counts"]["normalised"], 1);
  EXPECT_EQ(json["counts"]["missing"], 2);  // seq01_02 and seq02_02 frame 4
  EXPECT_EQ(json["errors"], 2);
  std::set<std::string> codes;
  for (const auto& p : json["problems"]) codes.insert(p["code"].get<std::string>());
  EXPECT_EQ(codes,
            (std::set<std::string>{"column-count", "duplicate-frame", "ignored-frames",
                                   "unknown-frames", "missing-frames", "quaternion-normalised"}));
  // Round trip through text: what the server sends is what a client parses.
  EXPECT_EQ(nlohmann::json::parse(json.dump()), json);
}

}  // namespace
}  // namespace rio10
