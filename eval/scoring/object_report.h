// Outputs of `rio10 objects` (docs/METRICS.md#object-re-localization): summary.json
// (schemas/objects_summary.schema.json), summary.txt, the report document for report.html
// (eval/scoring/report_html.h) and instances.txt (one line per evaluated instance).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "eval/scoring/object_relocalization.h"

namespace rio10 {

// Cumulative curves: fraction of all evaluated instances (not predicted = never below) with
// error < x, for x on [0, 0.5] m and [0, 45] deg, 51 points each.
struct ObjectErrorCurves {
  std::vector<double> translation_m, translation_fraction;
  std::vector<double> rotation_deg, rotation_fraction;
};
ObjectErrorCurves ComputeObjectErrorCurves(const ObjectEvaluation& evaluation);

// `options` is stored as given under "options" (the command line's inputs and choices).
nlohmann::json ObjectSummaryJson(const ObjectEvaluation& evaluation, const nlohmann::json& options);
std::string FormatObjectSummaryText(const ObjectEvaluation& evaluation);
nlohmann::json ObjectReportDocument(const ObjectEvaluation& evaluation,
                                    const std::string& subtitle);
// `rescan instance label category symmetry predicted rotation_deg translation_m matched`.
std::string FormatObjectInstances(const ObjectEvaluation& evaluation);

}  // namespace rio10
