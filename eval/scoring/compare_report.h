// The report document of `rio10 compare` (report.html, eval/scoring/report_html.h): every
// method's own report document (eval/scoring/evaluation_report.h) overlaid section by section:
// one series per method in each chart (the three cumulative curves, precision/recall, the
// per-filter bars, the change-correlation averages), the tables with a method column, and in
// front the Tbl. 8.1 rows of all methods and DCRE(0.15) per sequence as bars. A method that
// lacks a section (no confidence, no --stats) keeps its series, empty, so method k has the
// same colour in every chart.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "eval/scoring/compare_tables.h"

namespace rio10 {

nlohmann::json ComparisonReportDocument(const std::vector<MethodSummary>& methods);

}  // namespace rio10
