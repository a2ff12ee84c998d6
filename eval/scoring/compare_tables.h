// The tables of `rio10 compare` (docs/METRICS.md, "Comparing methods"), one row per method, from
// each method's summary.json: thesis Tbl. 8.1 (the summary metrics) and Tbl. 8.4 (e_f(0.15) of
// the nine challenge filters), each as LaTeX booktabs rows, CSV and Markdown. The LaTeX
// conventions (column order, headers, escaping, 4 decimals for fractions, 2 for medians, "--"
// for a value a summary lacks or withholds) are those of eval/python/rio10/plot.py's
// latex_table; the best value of each column is bold (the highest recall, the lowest median,
// N/A and outlier rate; every method that ties with it at the printed precision).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rio10 {

struct MethodSummary {
  std::string name;        // display name
  nlohmann::json summary;  // its summary.json (schemas/summary.schema.json)
};

struct ComparisonTable {
  std::string tex;  // \begin{tabular} ... \end{tabular} (needs \usepackage{booktabs})
  std::string csv;  // `method`, then full-precision values (JSON numbers), empty for null
  std::string md;   // the printed values of tex, bold as **x**
};

// Tbl. 8.1. CSV: a `method` column, then one column per key of the summaries' `metrics` with a
// number or null value (the union, in summary.json's key order).
ComparisonTable MetricsComparisonTable(const std::vector<MethodSummary>& methods);

// Tbl. 8.4: the methods against the filters (in summary.json's order), e_f(0.15) of each. A
// method without filters (scored without --stats) has "--" / empty cells.
ComparisonTable FiltersComparisonTable(const std::vector<MethodSummary>& methods);

// Tbl. 8.2: the object-aligned failures of each method (summary.json `object_aligned`), the
// fraction over all frames and per scene; "--" where a summary has none or it is not available;
// bold marks the fewest.
ComparisonTable ObjectAlignedComparisonTable(const std::vector<MethodSummary>& methods);

// `text` with LaTeX's special characters escaped (plot.py's table).
std::string LatexEscape(const std::string& text);

}  // namespace rio10
