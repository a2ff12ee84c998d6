#include "eval/scoring/compare_tables.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <optional>
#include <string_view>

namespace rio10 {
using nlohmann::json;

namespace {

// Joins the parts (GCC 12 raises a false -Wrestrict on `"literal" + string` chains at -O3).
std::string Cat(std::initializer_list<std::string_view> parts) {
  std::string out;
  for (const std::string_view p : parts) out += p;
  return out;
}

enum class Better { kHigher, kLower };

// A printed number of a table cell: its text and the value it prints (for bold, ties at the
// printed precision count as best too).
struct Cell {
  std::optional<double> value;  // the printed value; nullopt: "--"
  std::string text;
};

Cell Printed(const json& value, int decimals) {
  if (!value.is_number() || !std::isfinite(value.get<double>())) return {std::nullopt, "--"};
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value.get<double>());
  return {std::stod(text), text};
}

// Marks the best cell of each column (over the rows): bold[row][column].
std::vector<std::vector<bool>> BestCells(const std::vector<std::vector<Cell>>& rows,
                                         const std::vector<Better>& better) {
  std::vector<std::vector<bool>> bold(rows.size(), std::vector<bool>(better.size(), false));
  for (std::size_t c = 0; c < better.size(); ++c) {
    std::optional<double> best;
    for (const auto& row : rows) {
      const std::optional<double>& v = row[c].value;
      if (!v) continue;
      if (!best || (better[c] == Better::kHigher ? *v > *best : *v < *best)) best = v;
    }
    for (std::size_t r = 0; r < rows.size(); ++r) bold[r][c] = best && rows[r][c].value == best;
  }
  return bold;
}

std::string TexCell(const Cell& cell, bool bold) {
  return bold ? Cat({"\\textbf{", cell.text, "}"}) : cell.text;
}
std::string MdCell(const Cell& cell, bool bold) {
  return bold ? Cat({"**", cell.text, "**"}) : cell.text;
}

// Markdown: the characters that would end a cell or start markup.
std::string MarkdownEscape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '\n' || c == '\r') {
      out += ' ';
      continue;
    }
    if (std::string_view("\\`*_[]<>|").find(c) != std::string_view::npos) out += '\\';
    out += c;
  }
  return out;
}

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

json Get(const json& object, const std::string& key) {
  return object.is_object() && object.contains(key) ? object.at(key) : json(nullptr);
}

// A tabular from the header cells and each row's name and cells (a cell may hold several
// printed numbers, see the median).
struct TableText {
  std::vector<std::string> header;  // after "Method"
  std::vector<std::string> names;
  std::vector<std::vector<std::string>> tex_cells, md_cells;
};

std::string Tex(const TableText& t) {
  std::string out =
      Cat({"\\begin{tabular}{l", std::string(t.header.size(), 'c'), "}\n\\toprule\n"});
  out += "Method";
  for (const std::string& h : t.header) out += Cat({" & ", LatexEscape(h)});
  out += " \\\\\n\\midrule\n";
  for (std::size_t r = 0; r < t.names.size(); ++r) {
    out += LatexEscape(t.names[r]);
    for (const std::string& c : t.tex_cells[r]) out += Cat({" & ", c});
    out += " \\\\\n";
  }
  return out + "\\bottomrule\n\\end{tabular}\n";
}

std::string Md(const TableText& t) {
  std::string out = "| Method |";
  std::string rule = "|---|";
  for (const std::string& h : t.header) {
    out += Cat({" ", MarkdownEscape(h), " |"});
    rule += "---:|";
  }
  out += Cat({"\n", rule, "\n"});
  for (std::size_t r = 0; r < t.names.size(); ++r) {
    out += Cat({"| ", MarkdownEscape(t.names[r]), " |"});
    for (const std::string& c : t.md_cells[r]) out += Cat({" ", c, " |"});
    out += "\n";
  }
  return out;
}

// Thesis Tbl. 8.1 (plot.py's TABLE_COLUMNS): the metric key of each printed number, in order;
// the median cell prints two.
struct MetricNumber {
  const char* key;
  int decimals;
  Better better;
};
const std::vector<MetricNumber>& MetricNumbers() {
  static const std::vector<MetricNumber> kNumbers = {{"e_a_0.05m_5deg", 4, Better::kHigher},
                                                     {"median_dt_m", 2, Better::kLower},
                                                     {"median_dr_deg", 2, Better::kLower},
                                                     {"e_f_0.05", 4, Better::kHigher},
                                                     {"e_f_0.15", 4, Better::kHigher},
                                                     {"na", 4, Better::kLower},
                                                     {"outlier_a_0.5m_25deg", 4, Better::kLower},
                                                     {"outlier_f_0.5", 4, Better::kLower}};
  return kNumbers;
}

// The CSV of `methods`, one column per key, values from `value(method, key)`.
template <typename Value>
std::string Csv(const std::vector<MethodSummary>& methods, const std::vector<std::string>& keys,
                Value value) {
  std::string out = "method";
  for (const std::string& k : keys) out += Cat({",", CsvField(k)});
  out += "\n";
  for (const MethodSummary& m : methods) {
    out += CsvField(m.name);
    for (const std::string& k : keys) {
      const json v = value(m, k);
      out += ",";
      if (v.is_number()) out += v.dump();
    }
    out += "\n";
  }
  return out;
}

}  // namespace

std::string LatexEscape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '\\':
        out += "\\textbackslash{}";
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      case '&':
      case '%':
      case '$':
      case '#':
      case '_':
      case '{':
      case '}':
        out += '\\';
        out += c;
        break;
      default:
        out += c;
    }
  }
  return out;
}

ComparisonTable MetricsComparisonTable(const std::vector<MethodSummary>& methods) {
  const std::vector<MetricNumber>& numbers = MetricNumbers();
  std::vector<std::vector<Cell>> cells;
  std::vector<Better> better;
  for (const MetricNumber& n : numbers) better.push_back(n.better);
  for (const MethodSummary& m : methods) {
    std::vector<Cell> row;
    for (const MetricNumber& n : numbers) {
      row.push_back(Printed(Get(Get(m.summary, "metrics"), n.key), n.decimals));
    }
    cells.push_back(std::move(row));
  }
  const std::vector<std::vector<bool>> bold = BestCells(cells, better);
  TableText t;
  t.header = {"Pose(0.05 m, 5 deg)",    "median (dt, dr)", "DCRE(0.05)", "DCRE(0.15)", "N/A",
              "Outlier(0.5 m, 25 deg)", "Outlier(0.5)"};
  for (std::size_t r = 0; r < methods.size(); ++r) {
    t.names.push_back(methods[r].name);
    std::vector<std::string> tex, md;
    for (std::size_t c = 0; c < numbers.size(); ++c) {
      if (c == 1) {  // (median dt, median dr)
        tex.push_back(std::string("(") + TexCell(cells[r][1], bold[r][1]) + ", " +
                      TexCell(cells[r][2], bold[r][2]) + ")");
        md.push_back(std::string("(") + MdCell(cells[r][1], bold[r][1]) + ", " +
                     MdCell(cells[r][2], bold[r][2]) + ")");
        ++c;
        continue;
      }
      tex.push_back(TexCell(cells[r][c], bold[r][c]));
      md.push_back(MdCell(cells[r][c], bold[r][c]));
    }
    t.tex_cells.push_back(std::move(tex));
    t.md_cells.push_back(std::move(md));
  }
  std::vector<std::string> keys;
  for (const MethodSummary& m : methods) {
    const json metrics = Get(m.summary, "metrics");
    if (!metrics.is_object()) continue;
    for (const auto& [key, value] : metrics.items()) {
      if ((value.is_number() || value.is_null()) &&
          std::find(keys.begin(), keys.end(), key) == keys.end()) {
        keys.push_back(key);
      }
    }
  }
  // summary.json's key order (sorted).
  std::sort(keys.begin(), keys.end());
  const std::string csv = Csv(methods, keys, [](const MethodSummary& m, const std::string& k) {
    return Get(Get(m.summary, "metrics"), k);
  });
  return {Tex(t), csv, Md(t)};
}

ComparisonTable FiltersComparisonTable(const std::vector<MethodSummary>& methods) {
  std::vector<std::string> filters;
  for (const MethodSummary& m : methods) {
    const json list = Get(m.summary, "filters");
    if (!list.is_array()) continue;
    for (const json& f : list) {
      const json name = Get(f, "name");
      if (name.is_string() &&
          std::find(filters.begin(), filters.end(), name.get<std::string>()) == filters.end()) {
        filters.push_back(name.get<std::string>());
      }
    }
  }
  auto value_of = [](const MethodSummary& m, const std::string& filter) {
    const json list = Get(m.summary, "filters");
    if (list.is_array()) {
      for (const json& f : list) {
        if (Get(f, "name") == json(filter)) return Get(f, "e_f_0.15");
      }
    }
    return json(nullptr);
  };
  std::vector<std::vector<Cell>> cells;
  for (const MethodSummary& m : methods) {
    std::vector<Cell> row;
    for (const std::string& f : filters) row.push_back(Printed(value_of(m, f), 4));
    cells.push_back(std::move(row));
  }
  const std::vector<std::vector<bool>> bold =
      BestCells(cells, std::vector<Better>(filters.size(), Better::kHigher));
  TableText t;
  t.header = filters;
  for (std::size_t r = 0; r < methods.size(); ++r) {
    t.names.push_back(methods[r].name);
    std::vector<std::string> tex, md;
    for (std::size_t c = 0; c < filters.size(); ++c) {
      tex.push_back(TexCell(cells[r][c], bold[r][c]));
      md.push_back(MdCell(cells[r][c], bold[r][c]));
    }
    t.tex_cells.push_back(std::move(tex));
    t.md_cells.push_back(std::move(md));
  }
  return {Tex(t), Csv(methods, filters, value_of), Md(t)};
}

ComparisonTable ObjectAlignedComparisonTable(const std::vector<MethodSummary>& methods) {
  std::vector<std::string> columns = {"all"};
  for (const MethodSummary& m : methods) {
    const json scenes = Get(Get(m.summary, "object_aligned"), "per_scene");
    if (!scenes.is_array()) continue;
    for (const json& s : scenes) {
      const json scene = Get(s, "scene");
      if (scene.is_string() &&
          std::find(columns.begin(), columns.end(), scene.get<std::string>()) == columns.end()) {
        columns.push_back(scene.get<std::string>());
      }
    }
  }
  auto value_of = [](const MethodSummary& m, const std::string& column) {
    const json aligned = Get(m.summary, "object_aligned");
    if (column == "all") return Get(aligned, "fraction");
    const json scenes = Get(aligned, "per_scene");
    if (scenes.is_array()) {
      for (const json& s : scenes) {
        if (Get(s, "scene") == json(column)) return Get(s, "fraction");
      }
    }
    return json(nullptr);
  };
  std::vector<std::vector<Cell>> cells;
  for (const MethodSummary& m : methods) {
    std::vector<Cell> row;
    for (const std::string& c : columns) row.push_back(Printed(value_of(m, c), 4));
    cells.push_back(std::move(row));
  }
  // Bold marks the fewest object-aligned failures.
  const std::vector<std::vector<bool>> bold =
      BestCells(cells, std::vector<Better>(columns.size(), Better::kLower));
  TableText t;
  t.header = columns;
  for (std::size_t r = 0; r < methods.size(); ++r) {
    t.names.push_back(methods[r].name);
    std::vector<std::string> tex, md;
    for (std::size_t c = 0; c < columns.size(); ++c) {
      tex.push_back(TexCell(cells[r][c], bold[r][c]));
      md.push_back(MdCell(cells[r][c], bold[r][c]));
    }
    t.tex_cells.push_back(std::move(tex));
    t.md_cells.push_back(std::move(md));
  }
  return {Tex(t), Csv(methods, columns, value_of), Md(t)};
}

}  // namespace rio10
