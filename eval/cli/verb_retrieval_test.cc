// `rio10 retrieval` on small real JSON files written into a TempDir.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "eval/cli/verbs.h"
#include "tests/testing/json_schema_check.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;

int RunVerb(std::vector<std::string> args) {
  args.insert(args.begin(), "retrieval");
  args.push_back("--quiet");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  return RunRetrieval(static_cast<int>(argv.size()), argv.data());
}

// Problems of DIR/summary.json against schemas/retrieval_summary.schema.json ("" when valid).
std::string SchemaProblems(const nlohmann::json& summary) {
  testing::JsonSchemaChecker checker;
  return testing::JsonSchemaChecker::Join(
      checker.Check(summary, testing::SourceDir() / "schemas/retrieval_summary.schema.json"));
}

// The report document embedded in report.html.
nlohmann::json ReportDocument(const std::filesystem::path& html_path) {
  const std::string html = testing::ReadTextFile(html_path);
  const std::string open = "id=\"rio10-report\">";
  const std::size_t start = html.find(open);
  if (start == std::string::npos) return nullptr;
  const std::size_t end = html.find("</script>", start);
  return nlohmann::json::parse(html.substr(start + open.size(), end - start - open.size()), nullptr,
                               false);
}

// Two RIO10 scenes; each re-scan's graph is its reference's (ground truth against itself),
// except seq02_03 which lost its lamp.
void WriteGraphs(const testing::TempDir& dir) {
  testing::WriteTextFile(dir / "objects.json", R"({"scans": [
    {"scan": "seq01_01", "objects": [{"id": "1", "label": "floor"}, {"id": "2", "label": "chair"},
                                     {"id": "3", "label": "table"}]},
    {"scan": "seq01_02", "objects": [{"id": "1", "label": "floor"}, {"id": "2", "label": "chair"},
                                     {"id": "3", "label": "table"}]},
    {"scan": "seq02_01", "objects": [{"id": "1", "label": "floor"}, {"id": "5", "label": "bed"},
                                     {"id": "6", "label": "lamp"}]},
    {"scan": "seq02_03", "objects": [{"id": "1", "label": "floor"}, {"id": "5", "label": "bed"}]}]})");
  testing::WriteTextFile(dir / "relationships.json", R"({"scans": [
    {"scan": "seq01_01", "relationships": [[2, 1, 15, "standing on"], [3, 1, 15, "standing on"],
                                           [2, 3, 2, "left"]]},
    {"scan": "seq01_02", "relationships": [[2, 1, 15, "standing on"], [3, 1, 15, "standing on"],
                                           [2, 3, 2, "left"]]},
    {"scan": "seq02_01", "relationships": [[5, 1, 15, "standing on"], [6, 5, 7, "close by"]]},
    {"scan": "seq02_03", "relationships": [[5, 1, 15, "standing on"]]}]})");
}

TEST(RetrievalVerb, RescanQueriesWriteAllOutputs) {
  testing::TempDir dir;
  WriteGraphs(dir);
  ASSERT_EQ(RunVerb({"--objects", (dir / "objects.json").string(), "--relationships",
                     (dir / "relationships.json").string(), "--out", (dir / "out").string()}),
            0);
  for (const char* name : {"summary.json", "summary.txt", "ranks.txt", "report.html"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / name)) << name;
  }
  const auto summary = nlohmann::json::parse(testing::ReadTextFile(dir / "out/summary.json"));
  EXPECT_EQ(summary["top_k"]["top1"], 1.0);
  EXPECT_EQ(summary["counts"]["queries"], 2);
  EXPECT_EQ(summary["counts"]["pool"], 2);
  EXPECT_EQ(summary["reference_source"], "rio10-ids");
  EXPECT_EQ(summary["options"]["similarity"], "jaccard");
  const std::string ranks = testing::ReadTextFile(dir / "out/ranks.txt");
  EXPECT_THAT(ranks, HasSubstr("seq01_02 seq01_01 1 seq01_01 1.000000\n"));
  EXPECT_THAT(ranks, HasSubstr("seq02_03 seq02_01 1 seq02_01 "));
  EXPECT_EQ(SchemaProblems(summary), "");
  const nlohmann::json report = ReportDocument(dir / "out/report.html");
  ASSERT_TRUE(report.is_object());
  EXPECT_EQ(report["title"], "Scene retrieval");
  std::vector<std::string> titles;
  for (const auto& section : report["sections"]) titles.push_back(section["title"]);
  EXPECT_EQ(titles, (std::vector<std::string>{"Top-k accuracy", "Ranks", "Queries missing top-1",
                                              "Inputs and skipped scans"}));
  EXPECT_EQ(report["sections"][1]["table"]["rows"], nlohmann::json::parse("[[1, 2, 1.0]]"));
  EXPECT_EQ(report["sections"][2]["text"], "Every query ranks its true reference first.");
}

TEST(RetrievalVerb, FrameQueriesWithAnnotations) {
  testing::TempDir dir;
  WriteGraphs(dir);
  testing::WriteTextFile(dir / "3RScan.json", R"([
    {"reference": "seq01_01", "scans": [{"reference": "seq01_02"}]},
    {"reference": "seq02_01", "scans": [{"reference": "seq02_03"}]}])");
  InstanceImage image(2, 2, 0);
  image.pixels = {1, 2, 3, 0};  // floor, chair, table of seq01_02
  testing::WriteInstancePngFixture(dir / "data/semantics/seq01_02/frame-000004.instances.png",
                                   image);
  ASSERT_EQ(
      RunVerb({"--objects", (dir / "objects.json").string(), "--relationships",
               (dir / "relationships.json").string(), "--annotations",
               (dir / "3RScan.json").string(), "--frames", (dir / "data").string(), "--queries",
               "frames", "--similarity", "simpson", "--out", (dir / "out").string()}),
      0);
  const auto summary = nlohmann::json::parse(testing::ReadTextFile(dir / "out/summary.json"));
  EXPECT_EQ(summary["counts"]["queries"], 1);
  EXPECT_EQ(summary["counts"]["rescans_without_frames"], 1);
  EXPECT_EQ(summary["top_k"]["top1"], 1.0);
  EXPECT_EQ(summary["reference_source"], "annotations");
  EXPECT_THAT(testing::ReadTextFile(dir / "out/ranks.txt"), HasSubstr("seq01_02/frame-000004 seq01_01 1 seq01_01"));
  EXPECT_EQ(SchemaProblems(summary), "");
}

TEST(RetrievalVerb, ReportListsTiedQueriesWithTheirRank) {
  // Two identical reference graphs: the re-scan scores 1 against both, so its truth (seq02_01)
  // ties with seq01_01 and ranks 2 (pessimistic), and the best match is the first of the pool.
  testing::TempDir dir;
  testing::WriteTextFile(dir / "objects.json", R"({"scans": [
    {"scan": "seq01_01", "objects": [{"id": "1", "label": "floor"}]},
    {"scan": "seq02_01", "objects": [{"id": "1", "label": "floor"}]},
    {"scan": "seq02_02", "objects": [{"id": "1", "label": "floor"}]}]})");
  testing::WriteTextFile(dir / "relationships.json", R"({"scans": []})");
  ASSERT_EQ(RunVerb({"--objects", (dir / "objects.json").string(), "--relationships",
                     (dir / "relationships.json").string(), "--parts", "nodes", "--out",
                     (dir / "out").string()}),
            0);
  const auto summary = nlohmann::json::parse(testing::ReadTextFile(dir / "out/summary.json"));
  EXPECT_EQ(summary["top_k"]["top1"], 0.0);
  EXPECT_EQ(summary["top_k"]["top3"], 1.0);
  EXPECT_EQ(SchemaProblems(summary), "");
  const nlohmann::json report = ReportDocument(dir / "out/report.html");
  ASSERT_TRUE(report.is_object());
  EXPECT_EQ(report["sections"][1]["table"]["rows"], nlohmann::json::parse("[[2, 1, 1.0]]"));
  EXPECT_EQ(report["sections"][2]["table"]["rows"],
            nlohmann::json::parse(R"([["seq02_02", "seq02_01", 2, "seq01_01", 1.0, 1.0]])"));
}

TEST(RetrievalVerb, ExitCodes) {
  testing::TempDir dir;
  WriteGraphs(dir);
  const std::string objects = (dir / "objects.json").string();
  const std::string relationships = (dir / "relationships.json").string();
  const std::string out = (dir / "out").string();
  EXPECT_EQ(RunVerb({"--objects", objects, "--out", out}), 2);  // --relationships missing
  EXPECT_EQ(RunVerb({"--objects", (dir / "nope.json").string(), "--relationships", relationships,
                     "--out", out}),
            2);
  EXPECT_EQ(RunVerb({"--objects", objects, "--relationships", relationships, "--similarity",
                     "cosine", "--out", out}),
            2);
  EXPECT_EQ(RunVerb({"--objects", objects, "--relationships", relationships, "--queries", "frames",
                     "--out", out}),
            2);  // frames without --frames
  testing::WriteTextFile(dir / "bad.json",
                         R"({"scans": [{"scan": "seq01_01", "objects": [{"id": "1"}]}]})");
  EXPECT_EQ(RunVerb({"--objects", (dir / "bad.json").string(), "--relationships", relationships,
                     "--out", out}),
            1);
  EXPECT_FALSE(std::filesystem::exists(dir / "out/summary.json"));
}

}  // namespace
}  // namespace rio10
