#include "eval/scoring/object_report.h"

#include <cmath>
#include <cstdio>

namespace rio10 {
namespace {

using nlohmann::json;

json NumberOrNull(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

std::string Fixed(double value, const char* format) {
  if (!std::isfinite(value)) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

std::string ThresholdName(const RecallThreshold& t) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "(%g m, %g deg)", t.translation_m, t.rotation_deg);
  return buffer;
}

json RowJson(const ObjectRecallRow& row) {
  json recall = json::array(), recalled = json::array(), rotation = json::array(),
       translation = json::array();
  for (std::size_t i = 0; i < row.recall.size(); ++i) {
    recall.push_back(row.recall[i]);
    recalled.push_back(row.recalled[i]);
    rotation.push_back(NumberOrNull(row.mean_rotation_deg[i]));
    translation.push_back(NumberOrNull(row.mean_translation_m[i]));
  }
  return {{"name", row.name},
          {"instances", row.instances},
          {"predicted", row.predicted},
          {"recalled", recalled},
          {"recall", recall},
          {"mean_rotation_deg", rotation},
          {"mean_translation_m", translation}};
}

// Table rows: name, instances, predicted, then per threshold recall %, MRE, MTE.
json TableRow(const ObjectRecallRow& row) {
  json cells = {row.name, row.instances, row.predicted};
  for (std::size_t i = 0; i < row.recall.size(); ++i) {
    cells.push_back(Fixed(100.0 * row.recall[i], "%.2f"));
    cells.push_back(Fixed(row.mean_rotation_deg[i], "%.2f"));
    cells.push_back(Fixed(row.mean_translation_m[i], "%.4f"));
  }
  return cells;
}

json TableColumns(const ObjectEvaluation& evaluation, const std::string& first) {
  json columns = {first, "instances", "predicted"};
  for (const RecallThreshold& t : evaluation.thresholds) {
    columns.push_back("recall " + ThresholdName(t) + " (%)");
    columns.push_back("MRE (deg)");
    columns.push_back("MTE (m)");
  }
  return columns;
}

}  // namespace

ObjectErrorCurves ComputeObjectErrorCurves(const ObjectEvaluation& evaluation) {
  ObjectErrorCurves curves;
  const double n = static_cast<double>(evaluation.instances.size());
  for (int i = 0; i <= 50; ++i) {
    const double x_m = 0.5 * i / 50.0;
    const double x_deg = 45.0 * i / 50.0;
    std::size_t below_m = 0, below_deg = 0;
    for (const ObjectInstanceResult& r : evaluation.instances) {
      if (!r.predicted) continue;
      below_m += r.translation_m < x_m ? 1 : 0;
      below_deg += r.rotation_deg < x_deg ? 1 : 0;
    }
    curves.translation_m.push_back(x_m);
    curves.translation_fraction.push_back(n > 0 ? below_m / n : 0.0);
    curves.rotation_deg.push_back(x_deg);
    curves.rotation_fraction.push_back(n > 0 ? below_deg / n : 0.0);
  }
  return curves;
}

json ObjectSummaryJson(const ObjectEvaluation& evaluation, const json& options) {
  json thresholds = json::array();
  for (const RecallThreshold& t : evaluation.thresholds) {
    thresholds.push_back({{"translation_m", t.translation_m}, {"rotation_deg", t.rotation_deg}});
  }
  json categories = json::array();
  for (const ObjectRecallRow& row : evaluation.categories) categories.push_back(RowJson(row));
  const ObjectErrorCurves curves = ComputeObjectErrorCurves(evaluation);
  return {
      {"task", "object_relocalization"},
      {"options", options},
      {"counts",
       {{"scenes", evaluation.scenes},
        {"rescans", evaluation.rescans},
        {"instances", evaluation.instances.size()},
        {"predicted", evaluation.overall.predicted},
        {"not_predicted", evaluation.instances.size() - evaluation.overall.predicted},
        {"not_predicted_non_finite", evaluation.not_predicted_non_finite},
        {"unknown_predictions", evaluation.unknown_predictions},
        {"unknown_examples", evaluation.unknown_examples},
        {"look_alike_matches", evaluation.look_alike_matches}}},
      {"thresholds", thresholds},
      {"overall", RowJson(evaluation.overall)},
      {"categories", categories},
      {"curves",
       {{"translation", {{"x_m", curves.translation_m}, {"fraction", curves.translation_fraction}}},
        {"rotation", {{"x_deg", curves.rotation_deg}, {"fraction", curves.rotation_fraction}}}}}};
}

std::string FormatObjectSummaryText(const ObjectEvaluation& evaluation) {
  std::string out = "Object instance re-localization (docs/METRICS.md#object-re-localization)\n";
  char buffer[256];
  std::snprintf(buffer, sizeof buffer,
                "instances %zu in %zu re-scans of %zu scenes; predicted %zu, not predicted %zu "
                "(%zu NaN/null); unknown predictions ignored %zu; closest to a look-alike %zu\n\n",
                evaluation.instances.size(), evaluation.rescans, evaluation.scenes,
                evaluation.overall.predicted,
                evaluation.instances.size() - evaluation.overall.predicted,
                evaluation.not_predicted_non_finite, evaluation.unknown_predictions,
                evaluation.look_alike_matches);
  out += buffer;
  auto line = [&](const ObjectRecallRow& row) {
    std::snprintf(buffer, sizeof buffer, "%-14s %9zu %9zu", row.name.c_str(), row.instances,
                  row.predicted);
    out += buffer;
    for (std::size_t i = 0; i < row.recall.size(); ++i) {
      std::snprintf(buffer, sizeof buffer, "  %8s %8s %8s",
                    Fixed(100.0 * row.recall[i], "%.2f").c_str(),
                    Fixed(row.mean_rotation_deg[i], "%.2f").c_str(),
                    Fixed(row.mean_translation_m[i], "%.4f").c_str());
      out += buffer;
    }
    out += "\n";
  };
  std::snprintf(buffer, sizeof buffer, "%-14s %9s %9s", "category", "instances", "predicted");
  out += buffer;
  for (const RecallThreshold& t : evaluation.thresholds) {
    std::snprintf(buffer, sizeof buffer, "  %26s", ("recall% MRE MTE " + ThresholdName(t)).c_str());
    out += buffer;
  }
  out += "\n";
  line(evaluation.overall);
  for (const ObjectRecallRow& row : evaluation.categories) line(row);
  out +=
      "\nrecall: fraction of all annotated instances within both thresholds (strictly below);\n"
      "MRE/MTE: mean rotation (deg) / translation (m) error of the recalled ones.\n";
  if (!evaluation.unknown_examples.empty()) {
    out += "unknown (rescan, instance) predictions, first ones:";
    for (const std::string& e : evaluation.unknown_examples) out += "\n  " + e;
    out += "\n";
  }
  return out;
}

json ObjectReportDocument(const ObjectEvaluation& evaluation, const std::string& subtitle) {
  json rows = json::array({TableRow(evaluation.overall)});
  json category_rows = json::array();
  json names = json::array();
  json series = json::array();
  for (const ObjectRecallRow& row : evaluation.categories) {
    category_rows.push_back(TableRow(row));
    names.push_back(row.name);
  }
  for (std::size_t i = 0; i < evaluation.thresholds.size(); ++i) {
    json values = json::array();
    for (const ObjectRecallRow& row : evaluation.categories) values.push_back(row.recall[i]);
    series.push_back(
        {{"name", "recall " + ThresholdName(evaluation.thresholds[i])}, {"values", values}});
  }
  const ObjectErrorCurves curves = ComputeObjectErrorCurves(evaluation);
  char counts[256];
  std::snprintf(counts, sizeof counts,
                "%zu instances in %zu re-scans; %zu predicted, %zu not predicted (failures), "
                "%zu unknown predictions ignored.",
                evaluation.instances.size(), evaluation.rescans, evaluation.overall.predicted,
                evaluation.instances.size() - evaluation.overall.predicted,
                evaluation.unknown_predictions);
  return {{"title", "Object instance re-localization"},
          {"subtitle", subtitle},
          {"sections",
           json::array(
               {{{"title", "Recall"},
                 {"text", std::string(counts) +
                              " Errors are symmetry-aware (about the object's vertical axis) and "
                              "take the closest look-alike; MRE/MTE average the recalled ones."},
                 {"table", {{"columns", TableColumns(evaluation, "")}, {"rows", rows}}}},
                {{"title", "Per category"},
                 {"table",
                  {{"columns", TableColumns(evaluation, "category")}, {"rows", category_rows}}},
                 {"chart",
                  {{"kind", "bar"},
                   {"x_label", "category"},
                   {"y_label", "recall"},
                   {"y_min", 0},
                   {"y_max", 1},
                   {"categories", names},
                   {"series", series}}}},
                {{"title", "Cumulative translation error"},
                 {"chart",
                  {{"kind", "line"},
                   {"x_label", "translation error (m)"},
                   {"y_label", "fraction of instances below"},
                   {"x_min", 0},
                   {"x_max", 0.5},
                   {"y_min", 0},
                   {"y_max", 1},
                   {"series", json::array({{{"name", "translation"},
                                            {"x", curves.translation_m},
                                            {"y", curves.translation_fraction}}})}}}},
                {{"title", "Cumulative rotation error"},
                 {"chart",
                  {{"kind", "line"},
                   {"x_label", "rotation error (deg)"},
                   {"y_label", "fraction of instances below"},
                   {"x_min", 0},
                   {"x_max", 45},
                   {"y_min", 0},
                   {"y_max", 1},
                   {"series", json::array({{{"name", "rotation"},
                                            {"x", curves.rotation_deg},
                                            {"y", curves.rotation_fraction}}})}}}}})}};
}

std::string FormatObjectInstances(const ObjectEvaluation& evaluation) {
  std::string out =
      "# rescan instance label category symmetry predicted rotation_deg translation_m "
      "matched_instance\n";
  char buffer[128];
  for (const ObjectInstanceResult& r : evaluation.instances) {
    std::string label = r.label.empty() ? "-" : r.label;
    for (char& c : label) c = c == ' ' ? '_' : c;
    std::string category = r.category;
    for (char& c : category) c = c == ' ' ? '_' : c;
    out += r.rescan + " " + std::to_string(r.instance) + " " + label + " " + category + " " +
           std::string(ObjectSymmetryName(r.symmetry)) + " ";
    if (r.predicted) {
      std::snprintf(buffer, sizeof buffer, "1 %.6f %.6f %d\n", r.rotation_deg, r.translation_m,
                    r.matched_instance);
    } else {
      std::snprintf(buffer, sizeof buffer, "0 nan nan %d\n", r.matched_instance);
    }
    out += buffer;
  }
  return out;
}

}  // namespace rio10
