#include "eval/scoring/evaluation_report.h"

#include <gtest/gtest.h>

#include <string>
#include <tuple>

namespace rio10 {
namespace {

using nlohmann::json;

json Metrics(double e_f_015) {
  return {{"e_a_0.05m_5deg", 0.5},       {"median_dt_m", 0.02},
          {"median_dr_deg", 1.5},        {"e_f_0.05", 0.4},
          {"e_f_0.15", e_f_015},         {"na", 0.25},
          {"outlier_a_0.5m_25deg", 0.1}, {"outlier_f_0.5", 0.05}};
}

// A summary.json as Evaluate writes it, small: two scenes, confidence, stats.
json FullSummary() {
  json summary = {
      {"schema", "rio10.summary/1"},
      {"split", "val"},
      {"prediction_file", "pred.txt"},
      {"frames",
       {{"ground_truth", 4},
        {"predicted", 3},
        {"missing", 1},
        {"non_finite", 0},
        {"ignored_unknown", 2}}},
      {"metrics", Metrics(0.75)},
      {"per_scene", json::array({{{"scene", "seq01"}, {"frames", 2}, {"metrics", Metrics(1.0)}},
                                 {{"scene", "seq02"}, {"frames", 2}, {"metrics", Metrics(0.5)}}})},
      {"per_sequence",
       json::array({{{"sequence", "seq01_02"}, {"frames", 2}, {"metrics", Metrics(1.0)}},
                    {{"sequence", "seq02_02"}, {"frames", 2}, {"metrics", Metrics(0.5)}}})},
      {"curves",
       {{"dt_m", {{"x", {0.0, 0.5}}, {"y", {0.0, 0.75}}}},
        {"dr_deg", {{"x", {0.0, 20.0}}, {"y", {0.0, 0.5}}}},
        {"dcre", {{"x", {0.0, 0.25}}, {"y", {0.25, 0.75}}}}}},
      {"confidence", {{"precision", {1.0, 1.0, 0.5}}, {"recall", {0.0, 0.5, 1.0}}, {"auc", 0.75}}},
      {"filters", json::array()},
      {"change_correlation",
       json::array(
           {{{"statistic", "NSSD"},
             {"step", 0.5},
             {"bins",
              json::array({{{"lo", 0.0}, {"hi", 0.5}, {"frames", 3}, {"e_f_0.15", 1.0}},
                           {{"lo", 0.5}, {"hi", 1.0}, {"frames", 0}, {"e_f_0.15", nullptr}}})},
             {"running_average", {0.1, 0.1}}}})}};
  for (const char* name :
       {"well-textured", "texture-less", "high context", "medium context", "low context",
        "novel poses", "not novel poses", "easy changes", "hard changes"}) {
    summary["filters"].push_back({{"name", name}, {"frames", 1}, {"e_f_0.15", 0.5}});
  }
  summary["filters"][1]["frames"] = 0;
  summary["filters"][1]["e_f_0.15"] = nullptr;
  return summary;
}

const json* Section(const json& document, const std::string& title) {
  for (const json& section : document["sections"]) {
    if (section.value("title", "") == title) return &section;
  }
  return nullptr;
}

TEST(EvaluationReport, HasEveryTableAndChartOfTheSummary) {
  const json document = EvaluationReportDocument(FullSummary());
  EXPECT_EQ(document["title"], "RIO10 camera re-localization: pred.txt");
  EXPECT_EQ(document["subtitle"], "split val");

  // Summary: "all" row (N frames) then one row per scene, the columns of docs/METRICS.md.
  const json* summary = Section(document, "Summary");
  ASSERT_NE(summary, nullptr);
  const json& table = (*summary)["table"];
  EXPECT_EQ(table["columns"],
            json({"scene", "frames", "Pose(0.05 m, 5 deg)\ne_a", "median dt (m)", "median dr (deg)",
                  "DCRE(0.05)\ne_f(0.05)", "DCRE(0.15)\ne_f(0.15)", "N/A",
                  "Outlier(0.5 m, 25 deg)\noutlier_a", "Outlier(0.5)\noutlier_f"}));
  // Fixed decimals per column: fractions 4, dt (m) 3, dr (deg) 2.
  EXPECT_EQ(table["decimals"], json({nullptr, 0, 4, 3, 2, 4, 4, 4, 4, 4}));
  ASSERT_EQ(table["rows"].size(), 3u);
  EXPECT_EQ(table["rows"][0], json({"all", 4, 0.5, 0.02, 1.5, 0.4, 0.75, 0.25, 0.1, 0.05}));
  EXPECT_EQ(table["rows"][2][0], "seq02");
  EXPECT_EQ(table["rows"][2][6], 0.5);
  EXPECT_NE((*summary)["text"].get<std::string>().find("missing (count as failures): 1"),
            std::string::npos);
  const json* per_sequence = Section(document, "Per sequence");
  ASSERT_NE(per_sequence, nullptr);
  ASSERT_EQ((*per_sequence)["table"]["rows"].size(), 2u);  // no "all" row here
  EXPECT_EQ((*per_sequence)["table"]["rows"][0][0], "seq01_02");

  // The cumulative curves over the docs/METRICS.md ranges.
  for (const auto& [title, x_max, y_last] :
       {std::tuple{"Translation error", 0.5, 0.75}, std::tuple{"Rotation error", 20.0, 0.5},
        std::tuple{"DCRE", 0.25, 0.75}}) {
    const json* section = Section(document, title);
    ASSERT_NE(section, nullptr) << title;
    const json& chart = (*section)["chart"];
    EXPECT_EQ(chart["kind"], "line");
    EXPECT_EQ(chart["x_max"], x_max);
    EXPECT_EQ(chart["series"][0]["y"].back(), y_last) << title;
    // The DCRE curve marks the two thresholds of the summary's DCRE(x) fractions.
    EXPECT_EQ(chart.contains("x_markers"), std::string(title) == "DCRE") << title;
  }
  EXPECT_EQ((*Section(document, "DCRE"))["chart"]["x_markers"],
            json({{{"x", 0.05}, {"label", "DCRE(0.05)"}}, {{"x", 0.15}, {"label", "DCRE(0.15)"}}}));

  const json* pr = Section(document, "Precision / recall by confidence");
  ASSERT_NE(pr, nullptr);
  EXPECT_EQ((*pr)["chart"]["series"][0]["x"], json({0.0, 0.5, 1.0}));  // recall on x
  EXPECT_EQ((*pr)["chart"]["series"][0]["y"], json({1.0, 1.0, 0.5}));
  EXPECT_NE((*pr)["text"].get<std::string>().find("Area under the curve: 0.7500."),
            std::string::npos);

  const json* filters = Section(document, "Challenge filters");
  ASSERT_NE(filters, nullptr);
  EXPECT_EQ((*filters)["chart"]["kind"], "bar");
  ASSERT_EQ((*filters)["chart"]["categories"].size(), 9u);
  EXPECT_EQ((*filters)["chart"]["categories"][0], "well-textured");
  EXPECT_TRUE((*filters)["chart"]["series"][0]["values"][1].is_null());  // empty subset
  EXPECT_EQ((*filters)["chart"]["series"][0]["notes"][1], "no frames");  // its bar label
  EXPECT_TRUE((*filters)["chart"]["series"][0]["notes"][0].is_null());   // the value itself
  EXPECT_EQ((*filters)["table"]["rows"][1], json({"texture-less", 0, nullptr}));

  // The bins with their frames: the chart code draws points where a bin has frames and the
  // average over frames; the official running_average (empty bins as 0) is not drawn.
  const json* correlation = Section(document, "Change correlation: NSSD");
  ASSERT_NE(correlation, nullptr);
  const json& chart = (*correlation)["chart"];
  EXPECT_EQ(chart["kind"], "binned");
  EXPECT_EQ(chart["window"], 10);
  EXPECT_EQ(chart["bins"], json({{{"lo", 0.0}, {"hi", 0.5}, {"frames", 3}, {"value", 1.0}},
                                 {{"lo", 0.5}, {"hi", 1.0}, {"frames", 0}, {"value", nullptr}}}));
  EXPECT_FALSE(chart.contains("series"));
  const std::string caption = (*correlation)["text"];
  EXPECT_NE(caption.find("[lo, lo + 0.5)"), std::string::npos) << caption;
  EXPECT_NE(caption.find("average over the frames of 10 neighbouring bins"), std::string::npos)
      << caption;
}

TEST(EvaluationReport, WithheldFilterScoresAndBinsAreNamed) {
  json summary = FullSummary();
  summary["filters"][2]["e_f_0.15"] = nullptr;
  summary["filters"][2]["withheld"] = "fewer than 100 frames";
  summary["change_correlation"][0]["bins"][0]["e_f_0.15"] = nullptr;
  summary["change_correlation"][0]["bins"][0]["withheld"] = "fewer than 100 frames";
  const json document = EvaluationReportDocument(summary);
  const json& filters = *Section(document, "Challenge filters");
  EXPECT_EQ(filters["table"]["rows"][2][2], "withheld");
  EXPECT_EQ(filters["chart"]["series"][0]["notes"][2], "withheld");
  const std::string caption = (*Section(document, "Change correlation: NSSD"))["text"];
  EXPECT_NE(caption.find("1 bins are withheld"), std::string::npos) << caption;
}

TEST(EvaluationReport, WithoutConfidenceOrStatsThoseSectionsAreLeftOut) {
  json summary = FullSummary();
  summary["confidence"] = nullptr;
  summary["filters"] = nullptr;
  summary["change_correlation"] = nullptr;
  const json document = EvaluationReportDocument(summary);
  EXPECT_EQ(Section(document, "Precision / recall by confidence"), nullptr);
  EXPECT_EQ(Section(document, "Challenge filters"), nullptr);
  EXPECT_EQ(Section(document, "Change correlation: NSSD"), nullptr);
  EXPECT_NE(Section(document, "DCRE"), nullptr);
}

TEST(EvaluationReport, SequenceLengthsGiveATableAndOneDcreCurveEach) {
  json summary = FullSummary();
  EXPECT_EQ(Section(EvaluationReportDocument(summary), "Sequences"), nullptr);
  const json curve = {{"x", {0.0, 0.25}}, {"y", {0.5, 0.875}}};
  summary["sequences"] = {{"tracking", "ground truth"},
                          {"max_angle_deg", 5},
                          {"max_translation_m", 0.05},
                          {"lengths", json::array({{{"length", 1},
                                                    {"source", "predictions"},
                                                    {"frames", 3},
                                                    {"metrics", Metrics(0.75)},
                                                    {"dcre", summary["curves"]["dcre"]}},
                                                   {{"length", 10},
                                                    {"source", "refined"},
                                                    {"frames", 4},
                                                    {"metrics", Metrics(0.875)},
                                                    {"dcre", curve}},
                                                   {{"length", 30},
                                                    {"source", "refined"},
                                                    {"frames", 4},
                                                    {"metrics", Metrics(1.0)},
                                                    {"dcre", nullptr}}})}};
  const json document = EvaluationReportDocument(summary);
  const json* section = Section(document, "Sequences");
  ASSERT_NE(section, nullptr);
  const json& rows = (*section)["table"]["rows"];
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1][0], 10);
  EXPECT_EQ(rows[1][1], 4);
  EXPECT_EQ(rows[1][6], 0.875);  // e_f(0.15), after length, frames and four metrics
  const json& series = (*section)["chart"]["series"];
  ASSERT_EQ(series.size(), 2u);  // length 30's curve is withheld: no series
  EXPECT_EQ(series[0]["name"], "length 1");
  EXPECT_EQ(series[1]["name"], "length 10");
  EXPECT_EQ(series[1]["y"], curve["y"]);
}

TEST(EvaluationReport, AMalformedSummaryStillGivesADocument) {
  // The leaderboard may hold summaries of older versions: never throw, show what is there.
  for (const json& summary : {json(nullptr), json::object(), json({{"split", 3}}),
                              json({{"per_scene", "x"}, {"curves", 1}, {"filters", {1, 2}}})}) {
    json document;
    ASSERT_NO_THROW(document = EvaluationReportDocument(summary)) << summary.dump();
    EXPECT_TRUE(document["sections"].is_array()) << summary.dump();
    EXPECT_NE(Section(document, "Summary"), nullptr) << summary.dump();
  }
}

}  // namespace
}  // namespace rio10
