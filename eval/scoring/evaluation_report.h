// The report document (eval/scoring/report_html.h, docs/FORMATS.md "Report documents") of one
// evaluation, built from its summary.json (schemas/summary.schema.json): the summary,
// per-scene and per-sequence tables, the cumulative dt/dr/DCRE curves, precision/recall by
// confidence, per-filter bars and change-correlation curves. The leaderboard renders the same
// document with the same chart code.
#pragma once

#include <nlohmann/json.hpp>

namespace rio10 {

nlohmann::json EvaluationReportDocument(const nlohmann::json& summary);

}  // namespace rio10
