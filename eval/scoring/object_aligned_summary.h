// The object-aligned failures (eval/scoring/object_aligned_failures.h) in summary.json (key
// `object_aligned`, and `metrics.object_aligned_failures`: the fraction over N or null when not
// available), the line of summary.txt and the report sections (schemas/summary.schema.json).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "eval/scoring/object_aligned_failures.h"
#include "eval/scoring/public_release.h"

namespace rio10 {

inline constexpr char kObjectAlignedMetricKey[] = "object_aligned_failures";

// Adds summary["object_aligned"], summary["metrics"]["object_aligned_failures"] and a line to
// `text`. A public release lists no frame and withholds the scenes the per-scene table
// withholds (same rule, same groups).
void AddObjectAlignedSummary(const ObjectAlignedResult& result, const ObjectAlignedOptions& options,
                             const std::optional<PublicRelease>& release, nlohmann::json& summary,
                             std::string& text);

// The report sections (eval/scoring/evaluation_report.h) of summary["object_aligned"]: the
// figure per scene, and the frames that count; none when the summary has no such key.
nlohmann::json ObjectAlignedReportSections(const nlohmann::json& summary);

}  // namespace rio10
