#include "eval/scoring/compare_report.h"

#include <algorithm>
#include <string>

#include "eval/scoring/evaluation_report.h"

namespace rio10 {
using nlohmann::json;

namespace {

json Get(const json& object, const char* key) {
  return object.is_object() && object.contains(key) ? object.at(key) : json(nullptr);
}

// The sections of every method's document under one title, in the order titles first appear.
struct SectionGroup {
  std::string title;
  std::vector<json> of_method;  // null where the method's document lacks it
};

std::vector<SectionGroup> GroupSections(const std::vector<json>& documents) {
  std::vector<SectionGroup> groups;
  for (std::size_t k = 0; k < documents.size(); ++k) {
    const json sections = Get(documents[k], "sections");
    if (!sections.is_array()) continue;
    for (const json& section : sections) {
      const std::string title = Get(section, "title").is_string() ? section["title"] : "";
      auto it = std::find_if(groups.begin(), groups.end(),
                             [&](const SectionGroup& g) { return g.title == title; });
      if (it == groups.end()) {
        groups.push_back({title, std::vector<json>(documents.size(), nullptr)});
        it = groups.end() - 1;
      }
      it->of_method[k] = section;
    }
  }
  return groups;
}

const json& FirstPresent(const std::vector<json>& sections) {
  for (const json& s : sections) {
    if (!s.is_null()) return s;
  }
  return sections.front();
}

// The rows of each method's table, keyed by their first cell, with a method column after it;
// rows in the order their keys first appear, methods in order within a key.
json MergeTables(const std::vector<MethodSummary>& methods, const std::vector<json>& tables,
                 bool (*keep)(const json& key)) {
  const json first = FirstPresent(tables);
  json columns = Get(first, "columns"), decimals = Get(first, "decimals");
  if (columns.is_array() && !columns.empty()) columns.insert(columns.begin() + 1, "method");
  if (decimals.is_array() && !decimals.empty()) decimals.insert(decimals.begin() + 1, nullptr);
  std::vector<std::string> keys;
  for (const json& t : tables) {
    const json rows = Get(t, "rows");
    if (!rows.is_array()) continue;
    for (const json& row : rows) {
      if (!row.is_array() || row.empty() || !keep(row[0])) continue;
      const std::string key = row[0].dump();
      if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
    }
  }
  json merged = json::array();
  for (const std::string& key : keys) {
    for (std::size_t k = 0; k < tables.size(); ++k) {
      const json rows = Get(tables[k], "rows");
      if (!rows.is_array()) continue;
      for (const json& row : rows) {
        if (!row.is_array() || row.empty() || row[0].dump() != key) continue;
        json with_method = row;
        with_method.insert(with_method.begin() + 1, methods[k].name);
        merged.push_back(with_method);
      }
    }
  }
  json table = {{"rows", merged}};
  if (!columns.is_null()) table["columns"] = columns;
  if (!decimals.is_null()) table["decimals"] = decimals;
  return table;
}

bool AnyRow(const json&) { return true; }
bool NotTheAllRow(const json& key) { return key != json("all"); }

// Line charts: each method's series under its name (with the series' own name after it when
// a method draws several); an empty series for a method without the chart.
json MergeLineCharts(const std::vector<MethodSummary>& methods, const std::vector<json>& charts) {
  json chart = FirstPresent(charts);
  json series = json::array();
  for (std::size_t k = 0; k < charts.size(); ++k) {
    const json list = Get(charts[k], "series");
    if (!list.is_array() || list.empty()) {
      series.push_back({{"name", methods[k].name}, {"x", json::array()}, {"y", json::array()}});
      continue;
    }
    for (const json& s : list) {
      json named = s;
      const json own = Get(s, "name");
      named["name"] =
          list.size() == 1
              ? methods[k].name
              : methods[k].name + ": " + (own.is_string() ? own.get<std::string>() : own.dump());
      series.push_back(named);
    }
  }
  chart["series"] = series;
  return chart;
}

// Bar charts: the union of the categories; a method's value per category (null with a note
// where it has none).
json MergeBarCharts(const std::vector<MethodSummary>& methods, const std::vector<json>& charts) {
  json chart = FirstPresent(charts);
  json categories = json::array();
  for (const json& c : charts) {
    for (const json& name : Get(c, "categories").is_array() ? c["categories"] : json::array()) {
      if (std::find(categories.begin(), categories.end(), name) == categories.end()) {
        categories.push_back(name);
      }
    }
  }
  json series = json::array();
  for (std::size_t k = 0; k < charts.size(); ++k) {
    const json own = Get(charts[k], "categories");
    const json list = Get(charts[k], "series");
    const json s = list.is_array() && !list.empty() ? list[0] : json(nullptr);
    json values = json::array(), notes = json::array();
    for (const json& name : categories) {
      const auto at = own.is_array() ? std::find(own.begin(), own.end(), name) : own.end();
      if (s.is_null() || at == own.end()) {
        values.push_back(nullptr);
        notes.push_back("not scored");
        continue;
      }
      const auto i = static_cast<std::size_t>(at - own.begin());
      const json v = Get(s, "values"), n = Get(s, "notes");
      values.push_back(v.is_array() && i < v.size() ? v[i] : json(nullptr));
      notes.push_back(n.is_array() && i < n.size() ? n[i] : json(nullptr));
    }
    series.push_back({{"name", methods[k].name}, {"values", values}, {"notes", notes}});
  }
  chart["categories"] = categories;
  chart["series"] = series;
  return chart;
}

// Binned charts: one series of bins per method (charts.js draws each method's average line).
json MergeBinnedCharts(const std::vector<MethodSummary>& methods, const std::vector<json>& charts) {
  json chart = FirstPresent(charts);
  chart.erase("bins");
  chart.erase("point_name");
  chart.erase("average_name");
  json series = json::array();
  for (std::size_t k = 0; k < charts.size(); ++k) {
    const json bins = Get(charts[k], "bins");
    series.push_back({{"name", methods[k].name}, {"bins", bins.is_array() ? bins : json::array()}});
  }
  chart["series"] = series;
  return chart;
}

json MergeCharts(const std::vector<MethodSummary>& methods, const std::vector<json>& charts) {
  const json kind = Get(FirstPresent(charts), "kind");
  if (kind == "line") return MergeLineCharts(methods, charts);
  if (kind == "bar") return MergeBarCharts(methods, charts);
  if (kind == "binned") return MergeBinnedCharts(methods, charts);
  return FirstPresent(charts);
}

// One text when the methods' texts agree, else each method's under its name.
json MergeTexts(const std::vector<MethodSummary>& methods, const std::vector<json>& texts) {
  const json first = FirstPresent(texts);
  if (std::all_of(texts.begin(), texts.end(),
                  [&](const json& t) { return t.is_null() || t == first; })) {
    return first;
  }
  std::string merged;
  for (std::size_t k = 0; k < texts.size(); ++k) {
    if (!texts[k].is_string()) continue;
    if (!merged.empty()) merged += "\n\n";
    merged += methods[k].name + ": " + texts[k].get<std::string>();
  }
  return merged;
}

json MergeSection(const std::vector<MethodSummary>& methods, const SectionGroup& group,
                  const std::string& title, bool (*keep_row)(const json& key)) {
  std::vector<json> texts, tables, charts;
  for (const json& s : group.of_method) {
    texts.push_back(Get(s, "text"));
    tables.push_back(Get(s, "table"));
    charts.push_back(Get(s, "chart"));
  }
  json section = {{"title", title}};
  if (const json t = MergeTexts(methods, texts); !t.is_null()) section["text"] = t;
  if (!FirstPresent(tables).is_null()) section["table"] = MergeTables(methods, tables, keep_row);
  if (!FirstPresent(charts).is_null()) section["chart"] = MergeCharts(methods, charts);
  return section;
}

// Tbl. 8.1: the "all" row of each method's summary table, the method first.
json MethodsSection(const std::vector<MethodSummary>& methods, const SectionGroup& summary) {
  const json first = Get(FirstPresent(summary.of_method), "table");
  json columns = Get(first, "columns"), decimals = Get(first, "decimals");
  if (columns.is_array() && !columns.empty()) columns[0] = "method";
  json rows = json::array();
  std::string counts;
  for (std::size_t k = 0; k < methods.size(); ++k) {
    const json frames = Get(methods[k].summary, "frames");
    counts += std::string("\n") + methods[k].name + ": " + Get(frames, "predicted").dump() +
              " of " + Get(frames, "ground_truth").dump() + " frames predicted (" +
              Get(frames, "non_finite").dump() + " non-finite, " +
              Get(frames, "ignored_unknown").dump() + " outside the split ignored); " +
              Get(methods[k].summary, "prediction_file").dump();
    const json table_rows = Get(Get(summary.of_method[k], "table"), "rows");
    if (!table_rows.is_array()) continue;
    for (const json& row : table_rows) {
      if (!row.is_array() || row.empty() || row[0] != json("all")) continue;
      json named = row;
      named[0] = methods[k].name;
      rows.push_back(named);
    }
  }
  json table = {{"rows", rows}};
  if (columns.is_array()) table["columns"] = columns;
  if (decimals.is_array()) table["decimals"] = decimals;
  return {{"title", "Methods"},
          {"text",
           "One row per method (thesis Tbl. 8.1; table.tex, table.csv and table.md hold the "
           "same rows). Every fraction divides by the number of ground-truth frames; medians "
           "are over predicted frames (docs/METRICS.md). Pose(0.05 m, 5 deg): dt < 0.05 m and "
           "dr < 5 deg; DCRE(x): DCRE < x; Outlier(0.5 m, 25 deg): dt >= 0.5 m or dr >= 25 deg; "
           "Outlier(0.5): DCRE >= 0.5." +
               counts},
          {"table", table}};
}

// DCRE(0.15) per sequence, a bar per method (the official plot's per-sequence figure).
json SequenceBarsChart(const std::vector<MethodSummary>& methods) {
  json categories = json::array();
  for (const MethodSummary& m : methods) {
    const json list = Get(m.summary, "per_sequence");
    if (!list.is_array()) continue;
    for (const json& q : list) {
      const json name = Get(q, "sequence");
      if (std::find(categories.begin(), categories.end(), name) == categories.end()) {
        categories.push_back(name);
      }
    }
  }
  json series = json::array();
  for (const MethodSummary& m : methods) {
    json values = json::array(), notes = json::array();
    const json list = Get(m.summary, "per_sequence");
    for (const json& name : categories) {
      json value = nullptr, note = "not scored";
      if (list.is_array()) {
        for (const json& q : list) {
          if (Get(q, "sequence") != name) continue;
          value = Get(Get(q, "metrics"), "e_f_0.15");
          note = Get(q, "withheld").is_string() ? json("withheld") : json(nullptr);
        }
      }
      values.push_back(value);
      notes.push_back(note);
    }
    series.push_back({{"name", m.name}, {"values", values}, {"notes", notes}});
  }
  return {{"kind", "bar"},
          {"x_label", "sequence"},
          {"y_label", "DCRE(0.15) (e_f(0.15))"},
          {"y_min", 0},
          {"y_max", 1},
          {"value_decimals", 3},
          {"categories", categories},
          {"series", series}};
}

}  // namespace

json ComparisonReportDocument(const std::vector<MethodSummary>& methods) {
  std::vector<json> documents;
  for (const MethodSummary& m : methods) documents.push_back(EvaluationReportDocument(m.summary));
  json sections = json::array();
  for (const SectionGroup& group : GroupSections(documents)) {
    if (group.title == "Summary") {
      sections.push_back(MethodsSection(methods, group));
      sections.push_back(MergeSection(methods, group, "Per scene", NotTheAllRow));
      sections.back().erase("text");
      continue;
    }
    json section = MergeSection(methods, group, group.title, AnyRow);
    if (group.title == "Per sequence") section["chart"] = SequenceBarsChart(methods);
    sections.push_back(section);
  }
  std::string names;
  for (const MethodSummary& m : methods) names += (names.empty() ? "" : ", ") + m.name;
  const json split = methods.empty() ? json(nullptr) : Get(methods.front().summary, "split");
  return {{"title",
           "RIO10 camera re-localization: " + std::to_string(methods.size()) + " methods compared"},
          {"subtitle", std::string("split ") +
                           (split.is_string() ? split.get<std::string>() : "?") + ": " + names},
          {"sections", sections}};
}

}  // namespace rio10
