#include "eval/scoring/evaluation_report.h"

#include <string>
#include <vector>

namespace rio10 {
using nlohmann::json;

namespace {

const std::vector<std::pair<std::string, std::string>>& MetricColumns() {
  static const std::vector<std::pair<std::string, std::string>> kColumns = {
      {"e_a_0.05m_5deg", "e_a(0.05m,5deg)"},
      {"median_dt_m", "median dt (m)"},
      {"median_dr_deg", "median dr (deg)"},
      {"e_f_0.05", "e_f(0.05)"},
      {"e_f_0.15", "e_f(0.15)"},
      {"na", "N/A"},
      {"outlier_a_0.5m_25deg", "outlier_a(0.5m,25deg)"},
      {"outlier_f_0.5", "outlier_f(0.5)"}};
  return kColumns;
}

json Get(const json& object, const char* key) {
  return object.is_object() && object.contains(key) ? object.at(key) : json(nullptr);
}

json MetricsTable(const json& summary, const char* list_key, const char* name_key) {
  json columns = json::array({name_key, "frames"});
  for (const auto& [key, label] : MetricColumns()) columns.push_back(label);
  json rows = json::array();
  // A public release's withheld values read "withheld" (schemas/summary.schema.json).
  auto add_row = [&](const json& name, const json& frames, const json& metrics,
                     const json& withheld) {
    json row = json::array({name, frames});
    const json reasons = Get(metrics, "withheld");
    for (const auto& [key, label] : MetricColumns()) {
      const bool hidden = withheld.is_string() || Get(reasons, key.c_str()).is_string();
      row.push_back(hidden ? json("withheld") : Get(metrics, key.c_str()));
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
  return {{"columns", columns}, {"rows", rows}};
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
  return {{"title", title}, {"chart", chart}};
}

json SummarySection(const json& summary) {
  const json frames = Get(summary, "frames");
  std::string counts = "Ground-truth frames: " + Get(frames, "ground_truth").dump() +
                       ", predicted: " + Get(frames, "predicted").dump() +
                       ", missing (count as failures): " + Get(frames, "missing").dump() +
                       ", non-finite (not predicted): " + Get(frames, "non_finite").dump() +
                       ", outside the split (ignored): " + Get(frames, "ignored_unknown").dump() +
                       ". Every fraction divides by the number of ground-truth frames; medians "
                       "are over predicted frames (docs/METRICS.md, thesis Tbl. 8.1).";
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
               Get(confidence, "auc").dump()},
          {"chart", chart}};
}

json FiltersSection(const json& summary, const json& filters) {
  json categories = json::array(), values = json::array(), rows = json::array();
  for (const json& f : filters) {
    categories.push_back(Get(f, "name"));
    values.push_back(Get(f, "e_f_0.15"));
    rows.push_back(json::array({Get(f, "name"), Get(f, "frames"), Get(f, "e_f_0.15")}));
  }
  return {{"title", "Challenge filters"},
          {"text",
           "Fraction of each subset's frames with DCRE < 0.15 (docs/METRICS.md, thesis "
           "Tbl. 8.3 and 8.4); empty subsets have no score."},
          {"table", {{"columns", json::array({"filter", "frames", "e_f(0.15)"})}, {"rows", rows}}},
          {"chart",
           {{"kind", "bar"},
            {"x_label", "filter"},
            {"y_label", "e_f(0.15)"},
            {"y_min", 0},
            {"y_max", 1},
            {"categories", categories},
            {"series",
             json::array({{{"name", Get(summary, "prediction_file")}, {"values", values}}})}}}};
}

// One change statistic's bins: e_f(0.15) per bin and its running average.
json CorrelationSection(const json& c) {
  json x = json::array(), y = json::array();
  const json bins = Get(c, "bins");
  if (bins.is_array()) {
    for (const json& b : bins) {
      x.push_back(Get(b, "lo"));
      y.push_back(Get(b, "e_f_0.15"));
    }
  }
  const std::string statistic =
      Get(c, "statistic").is_string() ? c.at("statistic").get<std::string>() : "";
  return {{"title", "Change correlation: " + statistic},
          {"text", "Frames binned by " + statistic + " into [x, x + " + Get(c, "step").dump() +
                       "); per bin the fraction with DCRE < 0.15, and its running average over "
                       "10 bins (thesis Fig. 8.5)."},
          {"chart", FractionLineChart(statistic, "fraction with DCRE < 0.15",
                                      json::array({Series("per bin", x, y),
                                                   Series("running average (10 bins)", x,
                                                          Get(c, "running_average"))}))}};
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
  return {{"title",
           "RIO10 camera re-localization: " + StringOr(summary, "prediction_file", "evaluation")},
          {"subtitle", "split " + StringOr(summary, "split", "?")},
          {"sections", sections}};
}

}  // namespace rio10
