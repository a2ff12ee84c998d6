#include "eval/scoring/evaluation_report.h"

#include <cstdio>
#include <string>
#include <vector>

#include "eval/scoring/object_aligned_summary.h"

namespace rio10 {
using nlohmann::json;

namespace {

// A summary metric as a report column: its key, the header (the name people know from the
// thesis and the RIO10 leaderboard, then the summary's symbol) and its fixed decimals.
struct MetricColumn {
  const char* key;
  const char* header;
  int decimals;
};

const std::vector<MetricColumn>& MetricColumns() {
  static const std::vector<MetricColumn> kColumns = {
      {"e_a_0.05m_5deg", "Pose(0.05 m, 5 deg)\ne_a", 4},
      {"median_dt_m", "median dt (m)", 3},
      {"median_dr_deg", "median dr (deg)", 2},
      {"e_f_0.05", "DCRE(0.05)\ne_f(0.05)", 4},
      {"e_f_0.15", "DCRE(0.15)\ne_f(0.15)", 4},
      {"na", "N/A", 4},
      {"outlier_a_0.5m_25deg", "Outlier(0.5 m, 25 deg)\noutlier_a", 4},
      {"outlier_f_0.5", "Outlier(0.5)\noutlier_f", 4}};
  return kColumns;
}

std::string Fixed4(const json& value) {
  if (!value.is_number()) return "N/A";
  char text[32];
  std::snprintf(text, sizeof text, "%.4f", value.get<double>());
  return text;
}

json Get(const json& object, const char* key) {
  return object.is_object() && object.contains(key) ? object.at(key) : json(nullptr);
}

json MetricsTable(const json& summary, const char* list_key, const char* name_key) {
  json columns = json::array({name_key, "frames"});
  json decimals = json::array({nullptr, 0});
  for (const MetricColumn& m : MetricColumns()) {
    columns.push_back(m.header);
    decimals.push_back(m.decimals);
  }
  json rows = json::array();
  // A public release's withheld values read "withheld" (schemas/summary.schema.json).
  auto add_row = [&](const json& name, const json& frames, const json& metrics,
                     const json& withheld) {
    json row = json::array({name, frames});
    const json reasons = Get(metrics, "withheld");
    for (const MetricColumn& m : MetricColumns()) {
      const bool hidden = withheld.is_string() || Get(reasons, m.key).is_string();
      row.push_back(hidden ? json("withheld") : Get(metrics, m.key));
    }
    rows.push_back(row);
  };
  if (std::string(list_key) == "per_scene") {
    add_row("all", Get(Get(summary, "frames"), "ground_truth"), Get(summary, "metrics"), nullptr);
  }
  const json list = Get(summary, list_key);
  if (list.is_array()) {
    for (const json& entry : list) {
      add_row(Get(entry, name_key), Get(entry, "frames"), Get(entry, "metrics"),
              Get(entry, "withheld"));
    }
  }
  return {{"columns", columns}, {"decimals", decimals}, {"rows", rows}};
}

json Series(const json& name, const json& x, const json& y) {
  return {{"name", name}, {"x", x}, {"y", y}};
}

// A line chart of fractions (y in [0, 1]).
json FractionLineChart(const std::string& x_label, const std::string& y_label, json series) {
  return {{"kind", "line"}, {"x_label", x_label}, {"y_label", y_label},
          {"y_min", 0},     {"y_max", 1},         {"series", std::move(series)}};
}

json CurveSection(const json& summary, const char* key, const std::string& title,
                  const std::string& x_label, double x_max) {
  const json curve = Get(Get(summary, "curves"), key);
  json chart = FractionLineChart(
      x_label, "fraction of ground-truth frames below x",
      json::array({Series(Get(summary, "prediction_file"), Get(curve, "x"), Get(curve, "y"))}));
  chart["x_min"] = 0;
  chart["x_max"] = x_max;
  if (std::string(key) == "dcre") {
    chart["x_markers"] = json::array(
        {{{"x", 0.05}, {"label", "DCRE(0.05)"}}, {{"x", 0.15}, {"label", "DCRE(0.15)"}}});
  }
  return {{"title", title}, {"chart", chart}};
}

json SummarySection(const json& summary) {
  const json frames = Get(summary, "frames");
  std::string counts =
      "Ground-truth frames: " + Get(frames, "ground_truth").dump() +
      ", predicted: " + Get(frames, "predicted").dump() +
      ", missing (count as failures): " + Get(frames, "missing").dump() +
      ", non-finite (not predicted): " + Get(frames, "non_finite").dump() +
      ", outside the split (ignored): " + Get(frames, "ignored_unknown").dump() +
      ". Every fraction divides by the number of ground-truth frames; medians "
      "are over predicted frames (docs/METRICS.md, thesis Tbl. 8.1). Pose(0.05 m, 5 deg): "
      "dt < 0.05 m and dr < 5 deg; DCRE(x): DCRE < x; Outlier(0.5 m, 25 deg): "
      "dt >= 0.5 m or dr >= 25 deg; Outlier(0.5): DCRE >= 0.5.";
  return {{"title", "Summary"},
          {"text", counts},
          {"table", MetricsTable(summary, "per_scene", "scene")}};
}

json ConfidenceSection(const json& summary, const json& confidence) {
  if (const json withheld = Get(confidence, "withheld"); withheld.is_string()) {
    return {{"title", "Precision / recall by confidence"},
            {"text", "Withheld (" + withheld.get<std::string>() + ")."}};
  }
  json chart = FractionLineChart(
      "recall", "precision",
      json::array({Series(Get(summary, "prediction_file"), Get(confidence, "recall"),
                          Get(confidence, "precision"))}));
  chart["x_min"] = 0;
  chart["x_max"] = 1;
  return {{"title", "Precision / recall by confidence"},
          {"text",
           "Predictions sorted by confidence; correct = dt < 0.05 m and dr < 5 deg; "
           "recall over all ground-truth frames. Area under the curve: " +
               Fixed4(Get(confidence, "auc")) + "."},
          {"chart", chart}};
}

json FiltersSection(const json& summary, const json& filters) {
  json categories = json::array(), values = json::array(), notes = json::array(),
       rows = json::array();
  for (const json& f : filters) {
    const bool withheld = Get(f, "withheld").is_string();
    categories.push_back(Get(f, "name"));
    values.push_back(Get(f, "e_f_0.15"));
    notes.push_back(withheld                      ? json("withheld")
                    : Get(f, "frames") == json(0) ? json("no frames")
                                                  : json(nullptr));
    rows.push_back(json::array(
        {Get(f, "name"), Get(f, "frames"), withheld ? json("withheld") : Get(f, "e_f_0.15")}));
  }
  return {{"title", "Challenge filters"},
          {"text",
           "DCRE(0.15) (e_f(0.15)): the fraction of each subset's frames with DCRE < 0.15 "
           "(docs/METRICS.md, thesis Tbl. 8.3 and 8.4); empty subsets have no score."},
          {"table",
           {{"columns", json::array({"filter", "frames", "DCRE(0.15)\ne_f(0.15)"})},
            {"decimals", json::array({nullptr, 0, 4})},
            {"rows", rows}}},
          {"chart",
           {{"kind", "bar"},
            {"x_label", "filter"},
            {"y_label", "DCRE(0.15) (e_f(0.15))"},
            {"y_min", 0},
            {"y_max", 1},
            {"value_decimals", 3},
            {"categories", categories},
            {"series", json::array({{{"name", Get(summary, "prediction_file")},
                                     {"values", values},
                                     {"notes", notes}}})}}}};
}

// One change statistic's bins: DCRE(0.15) per bin with frames, and the average over the frames
// of 10 neighbouring bins, which the chart code computes from each bin's frames (the summary's
// running_average, the official numpy.convolve value, counts empty bins as 0).
json CorrelationSection(const json& c) {
  json bins = json::array();
  int withheld = 0;
  if (const json list = Get(c, "bins"); list.is_array()) {
    for (const json& b : list) {
      if (Get(b, "withheld").is_string()) ++withheld;
      bins.push_back({{"lo", Get(b, "lo")},
                      {"hi", Get(b, "hi")},
                      {"frames", Get(b, "frames")},
                      {"value", Get(b, "e_f_0.15")}});
    }
  }
  const std::string statistic =
      Get(c, "statistic").is_string() ? c.at("statistic").get<std::string>() : "";
  char step[32];
  std::snprintf(step, sizeof step, "%g",
                Get(c, "step").is_number() ? c.at("step").get<double>() : 0.0);
  std::string text = "Frames binned by " + statistic + " into [lo, lo + " + step +
                     ") (thesis Fig. 8.5, docs/METRICS.md). Points: DCRE(0.15) of each bin that "
                     "has frames, at the bin centre. Dashed line: the average over the frames of "
                     "10 neighbouring bins (each bin weighted by its frames; empty bins add "
                     "nothing). summary.json's running_average is the official moving average, "
                     "which counts empty bins as 0.";
  if (withheld > 0) {
    text.append(" ").append(std::to_string(withheld));
    text.append(" bins are withheld (too few frames) and left out of the points and the average.");
  }
  return {{"title", "Change correlation: " + statistic},
          {"text", text},
          {"chart",
           {{"kind", "binned"},
            {"x_label", statistic == "GeometricChange" ? "GeometricChange (mm)" : statistic},
            {"y_label", "DCRE(0.15) of the bin"},
            {"y_min", 0},
            {"y_max", 1},
            {"window", 10},
            {"point_name", "DCRE(0.15) per bin"},
            {"average_name", "average over the frames of 10 bins"},
            {"bins", bins}}}};
}

// Thesis Fig. 8.7: one DCRE curve per sequence length and the metrics of each length.
json SequencesSection(const json& sequences) {
  json series = json::array();
  for (const json& entry : Get(sequences, "lengths")) {
    const json curve = Get(entry, "dcre");
    if (!curve.is_object()) continue;  // withheld in a public release
    series.push_back(
        Series("length " + Get(entry, "length").dump(), Get(curve, "x"), Get(curve, "y")));
  }
  json chart = FractionLineChart("DCRE", "fraction of ground-truth frames below x", series);
  chart["x_min"] = 0;
  chart["x_max"] = 0.25;
  chart["x_markers"] =
      json::array({{{"x", 0.05}, {"label", "DCRE(0.05)"}}, {{"x", 0.15}, {"label", "DCRE(0.15)"}}});
  return {{"title", "Sequences"},
          {"text",
           "Each frame's pose refined with the poses of the last S frames of its sequence, moved "
           "into it by the ground-truth camera motion, clustered (5 deg, 5 cm) and blended "
           "(docs/METRICS.md, thesis Fig. 8.7). Length 1: the predictions as they are."},
          {"table", MetricsTable(sequences, "lengths", "length")},
          {"chart", chart}};
}

std::string StringOr(const json& summary, const char* key, const std::string& fallback) {
  return Get(summary, key).is_string() ? summary.at(key).get<std::string>() : fallback;
}

}  // namespace

json EvaluationReportDocument(const json& summary) {
  json sections = json::array();
  sections.push_back(SummarySection(summary));
  sections.push_back(
      {{"title", "Per sequence"}, {"table", MetricsTable(summary, "per_sequence", "sequence")}});
  sections.push_back(CurveSection(summary, "dt_m", "Translation error", "dt (m)", 0.5));
  sections.push_back(CurveSection(summary, "dr_deg", "Rotation error", "dr (deg)", 20));
  sections.push_back(CurveSection(summary, "dcre", "DCRE", "DCRE", 0.25));
  if (const json confidence = Get(summary, "confidence"); confidence.is_object()) {
    sections.push_back(ConfidenceSection(summary, confidence));
  }
  if (const json filters = Get(summary, "filters"); filters.is_array()) {
    sections.push_back(FiltersSection(summary, filters));
  }
  if (const json correlation = Get(summary, "change_correlation"); correlation.is_array()) {
    for (const json& c : correlation) sections.push_back(CorrelationSection(c));
  }
  if (const json sequences = Get(summary, "sequences"); sequences.is_object()) {
    sections.push_back(SequencesSection(sequences));
  }
  for (const json& s : ObjectAlignedReportSections(summary)) sections.push_back(s);
  return {{"title",
           "RIO10 camera re-localization: " + StringOr(summary, "prediction_file", "evaluation")},
          {"subtitle", "split " + StringOr(summary, "split", "?")},
          {"sections", sections}};
}

}  // namespace rio10
