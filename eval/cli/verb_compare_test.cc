// `rio10 compare` on a synthetic world against `rio10 eval` of the same files: every method's
// summary.json equals its own eval's byte for byte (files, a folder of them, eval outputs reused
// without a depth map), the tables mark the best values, and bad inputs are refused with the
// file and line and nothing written.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "eval/cli/verbs.h"
#include "eval/synth/synth_dataset.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

int RunVerb(int (*verb)(int, char**), std::vector<std::string> args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  return verb(static_cast<int>(argv.size()), argv.data());
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] != '#') lines.push_back(line);
  }
  return lines;
}

// One synthetic world for the suite (1 scene, val 24 frames at 96 x 170), its stats.txt and
// three methods: "near" (every frame 2 cm off), "partial" (exact, every third frame missing),
// "far" (every frame 40 cm and a few degrees off, with a confidence).
class VerbCompareTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir("rio10-compare-test");
    SynthOptions synth;
    synth.root = *dir_ / "world";
    synth.hidden_gt_dir = *dir_ / "hidden";
    synth.scenes = 1;
    synth.rescans = 2;
    synth.frames = 24;
    synth.width_px = 96;
    synth.height_px = 170;
    synth.quiet = true;
    ASSERT_TRUE(GenerateSynthDataset(synth));
    const std::vector<std::string> gt =
        Lines(testing::ReadTextFile(*dir_ / "hidden" / "val_gt.txt"));
    ASSERT_EQ(gt.size(), 24u);
    std::string near, partial, far,
        stats =
            "frame\tNSSD\tNCCOEFF\tSemanticChange\tGeometricChange\tVoL\tContext\tPoseNovelity\n";
    for (std::size_t i = 0; i < gt.size(); ++i) {
      std::istringstream in(gt[i]);
      std::string frame;
      double q[4], t[3];
      in >> frame >> q[0] >> q[1] >> q[2] >> q[3] >> t[0] >> t[1] >> t[2];
      char line[400];
      std::snprintf(line, sizeof line, "%s %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                    frame.c_str(), q[0], q[1], q[2], q[3], t[0] + 0.02, t[1], t[2]);
      near += line;
      if (i % 3 != 1) partial += gt[i] + "\n";
      const double norm =
          std::sqrt((q[0] + 0.05) * (q[0] + 0.05) + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      std::snprintf(line, sizeof line, "%s %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.3f\n",
                    frame.c_str(), (q[0] + 0.05) / norm, q[1] / norm, q[2] / norm, q[3] / norm,
                    t[0] + 0.4, t[1], t[2] - 0.1, 1.0 - 0.03 * static_cast<double>(i));
      far += line;
      std::snprintf(line, sizeof line, "%s\t%.3f\t%.3f\t%.3f\t%.1f\t%.1f\t%.1f\t%.1f\n",
                    frame.c_str(), 0.05 * static_cast<double>(i % 5), 0.2 + 0.03 * i,
                    0.02 * static_cast<double>(i % 7), 10.0 + 30 * (i % 4), 5.0 + 10 * (i % 6),
                    1.0 + i % 5, 100.0 + 40 * i);
      stats += line;
    }
    testing::WriteTextFile(*dir_ / "preds" / "near.txt", near);
    testing::WriteTextFile(*dir_ / "preds" / "partial.txt", partial);
    testing::WriteTextFile(*dir_ / "preds" / "far.txt", far);
    testing::WriteTextFile(*dir_ / "stats.txt", stats);
    for (const char* m : {"near", "partial", "far"}) {
      ASSERT_EQ(RunVerb(RunEval, {"eval", "--data", World().string(), "--split", "val", "--stats",
                                  Stats().string(), "--quiet", Pred(m).string(), "--out",
                                  (*dir_ / "eval" / m).string()}),
                0)
          << m;
    }
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path World() { return *dir_ / "world"; }
  static fs::path Stats() { return *dir_ / "stats.txt"; }
  static fs::path Pred(const std::string& m) { return *dir_ / "preds" / (m + ".txt"); }
  static fs::path Eval(const std::string& m) { return *dir_ / "eval" / m; }

  // `rio10 compare --data WORLD --split val --stats STATS --quiet EXTRA... --out OUT`.
  int Compare(std::vector<std::string> extra, const fs::path& out,
              const fs::path& world = World()) {
    std::vector<std::string> args = {"compare", "--data",  world.string(),   "--split",
                                     "val",     "--stats", Stats().string(), "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    args.push_back("--out");
    args.push_back(out.string());
    return RunVerb(RunCompare, args);
  }
  fs::path Out(const std::string& name) const { return *dir_ / "compare" / name; }

  static testing::TempDir* dir_;
};
testing::TempDir* VerbCompareTest::dir_ = nullptr;

TEST_F(VerbCompareTest, ThreeMethodsEqualThreeEvalsExactly) {
  const fs::path out = Out("three");
  // "partial" first: the frames it lacks must still be read for the others.
  ASSERT_EQ(Compare({Pred("partial").string(), Pred("near").string(), Pred("far").string()}, out),
            0);
  for (const char* m : {"near", "partial", "far"}) {
    const std::string compared = testing::ReadTextFile(out / "methods" / m / "summary.json");
    const std::string evaluated = testing::ReadTextFile(Eval(m) / "summary.json");
    EXPECT_EQ(json::parse(compared), json::parse(evaluated)) << m;
    EXPECT_EQ(compared, evaluated) << m;  // the same bytes
    EXPECT_EQ(testing::ReadTextFile(out / "methods" / m / "errors.txt"),
              testing::ReadTextFile(Eval(m) / "errors.txt"));
  }
  // The world makes the methods differ where the tables and report need them to.
  const json near = json::parse(testing::ReadTextFile(Eval("near") / "summary.json"));
  const json partial = json::parse(testing::ReadTextFile(Eval("partial") / "summary.json"));
  EXPECT_GT(partial["metrics"]["na"].get<double>(), 0.3);
  EXPECT_EQ(near["metrics"]["na"].get<double>(), 0.0);
  ASSERT_TRUE(near["filters"].is_array());
  for (const char* file : {"report.html", "table.tex", "table.csv", "table.md", "filters.tex",
                           "filters.csv", "filters.md", "compare.json"}) {
    EXPECT_TRUE(fs::is_regular_file(out / file)) << file;
  }
  const json manifest = json::parse(testing::ReadTextFile(out / "compare.json"));
  EXPECT_EQ(manifest["methods"].size(), 3u);
  EXPECT_EQ(manifest["methods"][0]["name"], "partial");
  // Tbl. 8.2: one row per method with its object-aligned failures, over all frames and per scene.
  const std::vector<std::string> aligned = Lines(testing::ReadTextFile(out / "object_aligned.csv"));
  ASSERT_EQ(aligned.size(), 4u);
  EXPECT_EQ(aligned[0].rfind("method,all", 0), 0u) << aligned[0];
  const json all = near["object_aligned"]["fraction"];
  const std::string near_row = "near," + (all.is_null() ? std::string() : all.dump());
  EXPECT_EQ(aligned[2].rfind(near_row, 0), 0u) << aligned[2];
  EXPECT_THAT(testing::ReadTextFile(out / "object_aligned.tex"), HasSubstr("\\toprule"));
}

TEST_F(VerbCompareTest, AFolderOfFilesIsOneMethodPerFileByName) {
  const fs::path out = Out("folder");
  ASSERT_EQ(Compare({(*dir_ / "preds").string()}, out), 0);
  const json manifest = json::parse(testing::ReadTextFile(out / "compare.json"));
  std::vector<std::string> names;
  for (const json& m : manifest["methods"]) names.push_back(m["name"]);
  EXPECT_EQ(names, (std::vector<std::string>{"far", "near", "partial"}));
  for (const char* m : {"near", "partial", "far"}) {
    EXPECT_EQ(testing::ReadTextFile(out / "methods" / m / "summary.json"),
              testing::ReadTextFile(Eval(m) / "summary.json"))
        << m;
  }
}

TEST_F(VerbCompareTest, EvalOutputsAreReusedWithoutReadingDepth) {
  // A copy of the world without its depth maps: a prediction file cannot be scored there, an
  // eval output folder needs none.
  const fs::path depthless = *dir_ / "depthless";
  fs::copy(World(), depthless, fs::copy_options::recursive);
  int removed = 0;
  for (const auto& e : fs::recursive_directory_iterator(depthless)) {
    if (e.path().string().find("depth") != std::string::npos && e.is_regular_file()) {
      fs::remove(e.path());
      ++removed;
    }
  }
  ASSERT_GT(removed, 24);
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(Compare({Pred("near").string()}, Out("depthless-file"), depthless), 1);
  EXPECT_THAT(::testing::internal::GetCapturedStderr(), HasSubstr("depth"));
  ASSERT_EQ(Compare({Eval("near").string(), Eval("far").string(), "--name", "N", "--name", "F"},
                    Out("reused"), depthless),
            0);
  EXPECT_EQ(testing::ReadTextFile(Out("reused") / "methods" / "N" / "summary.json"),
            testing::ReadTextFile(Eval("near") / "summary.json"));
  EXPECT_EQ(testing::ReadTextFile(Out("reused") / "methods" / "F" / "errors.txt"),
            testing::ReadTextFile(Eval("far") / "errors.txt"));
  // --name takes one value each, wherever it stands among the PRED.
  ASSERT_EQ(Compare({"--name", "A", Eval("near").string(), "--name", "B", Eval("far").string()},
                    Out("names"), depthless),
            0);
  EXPECT_TRUE(fs::exists(Out("names") / "methods" / "A" / "summary.json"));
  EXPECT_EQ(testing::ReadTextFile(Out("names") / "methods" / "B" / "summary.json"),
            testing::ReadTextFile(Eval("far") / "summary.json"));
  const std::string csv = testing::ReadTextFile(Out("reused") / "table.csv");
  EXPECT_THAT(csv, HasSubstr("\nN,"));
  // An eval output's summary.json names its folder too.
  ASSERT_EQ(Compare({(Eval("near") / "summary.json").string()}, Out("reused-json"), depthless), 0);
  EXPECT_EQ(testing::ReadTextFile(Out("reused-json") / "methods" / "near" / "summary.json"),
            testing::ReadTextFile(Eval("near") / "summary.json"));
  // A mix: one reused, one scored (on the full world); the order is PRED's.
  ASSERT_EQ(Compare({Eval("far").string(), Pred("partial").string()}, Out("mixed")), 0);
  const json manifest = json::parse(testing::ReadTextFile(Out("mixed") / "compare.json"));
  EXPECT_EQ(manifest["methods"][0]["reused_eval_output"], true);
  EXPECT_EQ(manifest["methods"][1]["reused_eval_output"], false);
  EXPECT_EQ(testing::ReadTextFile(Out("mixed") / "methods" / "partial" / "summary.json"),
            testing::ReadTextFile(Eval("partial") / "summary.json"));
}

// The cells of a tabular row of table.tex after the method name ("(dt, dr)" split in two);
// cells are separated by " & " (an escaped "\&" in a name has no space before the "&").
std::vector<std::string> TexCells(const std::string& row) {
  std::vector<std::string> parts;
  const std::string body = row.substr(0, row.rfind(" \\\\"));
  for (std::size_t at = 0;;) {
    const std::size_t next = body.find(" & ", at);
    parts.push_back(body.substr(at, next - at));
    if (next == std::string::npos) break;
    at = next + 3;
  }
  std::vector<std::string> cells;
  const std::regex pair(R"(\((.*), (.*)\))");
  for (std::size_t k = 1; k < parts.size(); ++k) {
    std::smatch m;
    if (std::regex_match(parts[k], m, pair)) {
      cells.push_back(m[1]);
      cells.push_back(m[2]);
    } else {
      cells.push_back(parts[k]);
    }
  }
  return cells;
}

TEST_F(VerbCompareTest, TexBoldsTheBestValueOfEachColumnAndCsvHasEveryMetric) {
  const fs::path out = Out("tables");
  ASSERT_EQ(Compare({Pred("near").string(), Pred("partial").string(), Pred("far").string(),
                     "--name", "near_2cm", "--name", "50% & more", "--name", "far"},
                    out),
            0);
  const std::string tex = testing::ReadTextFile(out / "table.tex");
  std::vector<std::string> rows;
  for (const std::string& line : Lines(tex)) {
    if (line.find(" & ") != std::string::npos && line.rfind("Method", 0) != 0) rows.push_back(line);
  }
  ASSERT_EQ(rows.size(), 3u) << tex;
  EXPECT_EQ(rows[0].rfind("near\\_2cm & ", 0), 0u) << rows[0];  // names LaTeX-escaped
  EXPECT_EQ(rows[1].rfind("50\\% \\& more & ", 0), 0u) << rows[1];
  // Columns: e_a, median dt, median dr, e_f(.05), e_f(.15), N/A, outlier_a, outlier_f.
  const std::vector<bool> higher = {true, false, false, true, true, false, false, false};
  std::vector<std::vector<std::string>> cells;
  for (const std::string& r : rows) {
    cells.push_back(TexCells(r));
    ASSERT_EQ(cells.back().size(), 8u) << r;
  }
  for (std::size_t c = 0; c < higher.size(); ++c) {
    auto value = [&](std::size_t r) {
      std::string text = cells[r][c];
      const bool bold = text.rfind("\\textbf{", 0) == 0;
      if (bold) text = text.substr(8, text.size() - 9);
      return std::make_pair(bold, std::stod(text));
    };
    double best = value(0).second;
    for (std::size_t r = 1; r < rows.size(); ++r) {
      best = higher[c] ? std::max(best, value(r).second) : std::min(best, value(r).second);
    }
    for (std::size_t r = 0; r < rows.size(); ++r) {
      EXPECT_EQ(value(r).first, value(r).second == best) << "row " << r << " column " << c;
    }
  }
  // Hand-checked: "near" has the best e_a (every frame within 5 cm), "partial" the best median
  // dt (exact), "near" and "far" tie on N/A (0).
  EXPECT_EQ(cells[0][0], "\\textbf{1.0000}");
  EXPECT_EQ(cells[1][1], "\\textbf{0.00}");
  EXPECT_EQ(cells[0][5], "\\textbf{0.0000}");
  EXPECT_EQ(cells[2][5], "\\textbf{0.0000}");
  EXPECT_THAT(cells[1][5], ::testing::Not(HasSubstr("textbf")));

  // table.csv: method, then every metrics key of summary.json at full precision.
  const json near = json::parse(testing::ReadTextFile(Eval("near") / "summary.json"));
  std::string header = "method";
  std::vector<std::string> keys;
  for (const auto& [key, value] : near["metrics"].items()) {
    if (value.is_number() || value.is_null()) {
      header += ',';
      header += key;
      keys.push_back(key);
    }
  }
  const std::vector<std::string> csv = Lines(testing::ReadTextFile(out / "table.csv"));
  ASSERT_EQ(csv.size(), 4u);
  EXPECT_EQ(csv[0], header);
  EXPECT_EQ(csv[2].rfind("50% & more,", 0), 0u) << csv[2];
  std::istringstream fields(csv[1]);
  std::string field;
  std::getline(fields, field, ',');
  EXPECT_EQ(field, "near_2cm");
  for (const std::string& key : keys) {
    std::getline(fields, field, ',');
    EXPECT_EQ(std::stod(field), near["metrics"][key].get<double>()) << key;  // exact
  }
  // Markdown: the same printed values, bold as **x**.
  const std::string md = testing::ReadTextFile(out / "table.md");
  EXPECT_THAT(md, HasSubstr("| near\\_2cm | **1.0000** |"));
  // filters: Tbl. 8.4, the nine filters of summary.json in its order.
  const std::vector<std::string> filters_csv = Lines(testing::ReadTextFile(out / "filters.csv"));
  std::string filter_header = "method";
  for (const json& f : near["filters"]) {
    filter_header += ',';
    filter_header += f["name"].get<std::string>();
  }
  EXPECT_EQ(filters_csv[0], filter_header);
  const std::string filters_tex = testing::ReadTextFile(out / "filters.tex");
  EXPECT_THAT(filters_tex, HasSubstr("\\toprule\nMethod & well-textured & texture-less & "));
  EXPECT_THAT(filters_tex, HasSubstr("\\textbf{"));
}

TEST_F(VerbCompareTest, DuplicateNamesAreRefused) {
  fs::create_directories(*dir_ / "other");
  fs::copy_file(Pred("near"), *dir_ / "other" / "near.txt", fs::copy_options::overwrite_existing);
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(Compare({Pred("near").string(), (*dir_ / "other" / "near.txt").string()}, Out("dup")),
            2);
  std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(err, HasSubstr("rio10 compare: two methods are named 'near'"));
  EXPECT_THAT(err, HasSubstr((*dir_ / "other" / "near.txt").string()));
  EXPECT_THAT(err, HasSubstr("--name"));
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(Compare({Pred("near").string(), Pred("far").string(), "--name", "x", "--name", "x"},
                    Out("dup")),
            2);
  EXPECT_THAT(::testing::internal::GetCapturedStderr(), HasSubstr("two methods are named 'x'"));
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(Compare({Pred("near").string(), Pred("far").string(), "--name", "x"}, Out("dup")), 2);
  EXPECT_THAT(::testing::internal::GetCapturedStderr(), HasSubstr("1 --name for 2 methods"));
  EXPECT_FALSE(fs::exists(Out("dup")));
}

TEST_F(VerbCompareTest, ABadFileIsNamedWithItsLineAndNothingIsWritten) {
  std::string bad = testing::ReadTextFile(Pred("near"));
  const std::size_t second = bad.find('\n', bad.find('\n') + 1);
  bad.insert(second + 1, "seq01_02/frame-000002 1 0 0\n");  // line 3: too few columns
  testing::WriteTextFile(*dir_ / "bad" / "bad.txt", bad);
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(Compare({Pred("far").string(), (*dir_ / "bad" / "bad.txt").string()}, Out("bad")), 1);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(err, HasSubstr("bad.txt:3: error:"));
  EXPECT_THAT(err, HasSubstr("rio10 compare: "));
  EXPECT_FALSE(fs::exists(Out("bad")));
  // Beside the output folder nothing is left either (the temporary sibling is removed).
  if (fs::exists(*dir_ / "compare")) {
    for (const auto& e : fs::directory_iterator(*dir_ / "compare")) {
      EXPECT_EQ(e.path().filename().string().find("bad"), std::string::npos) << e.path();
    }
  }
}

TEST_F(VerbCompareTest, AnEarlierOutputIsReplacedAnyOtherFolderRefused) {
  const fs::path out = Out("again");
  ASSERT_EQ(Compare({Pred("near").string(), Pred("far").string()}, out), 0);
  ASSERT_EQ(Compare({Pred("partial").string()}, out), 0);
  EXPECT_FALSE(fs::exists(out / "methods" / "near"));
  EXPECT_TRUE(fs::exists(out / "methods" / "partial" / "summary.json"));
  testing::WriteTextFile(Out("mine") / "notes.txt", "my own file\n");
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(Compare({Pred("near").string()}, Out("mine")), 1);
  EXPECT_THAT(::testing::internal::GetCapturedStderr(), HasSubstr("choose a new --out"));
  EXPECT_EQ(testing::ReadTextFile(Out("mine") / "notes.txt"), "my own file\n");
}

}  // namespace
}  // namespace rio10
