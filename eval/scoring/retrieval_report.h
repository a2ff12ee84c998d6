// Outputs of `rio10 retrieval` (docs/METRICS.md#scene-retrieval): summary.json
// (schemas/retrieval_summary.schema.json), summary.txt, ranks.txt (`query truth rank
// best_match score`, score = the best match's similarity) and the report.html document.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "eval/scoring/retrieval_queries.h"

namespace rio10 {

std::string_view RetrievalQueriesName(RetrievalQueries queries);  // "rescans", "frames"
std::string_view SetSimilarityName(SetSimilarity similarity);     // "jaccard", "simpson"
std::string_view GraphPartsName(GraphParts parts);                // "nodes", "graph"
// The inverses of the names above; nothing for any other text.
std::optional<RetrievalQueries> ParseRetrievalQueries(std::string_view name);
std::optional<SetSimilarity> ParseSetSimilarity(std::string_view name);
std::optional<GraphParts> ParseGraphParts(std::string_view name);

// `options` is stored as given under "options".
nlohmann::json RetrievalSummaryJson(const RetrievalEvaluation& evaluation,
                                    const nlohmann::json& options);
std::string FormatRetrievalSummaryText(const RetrievalEvaluation& evaluation,
                                       const RetrievalOptions& options);
std::string FormatRetrievalRanks(const RetrievalEvaluation& evaluation);
nlohmann::json RetrievalReportDocument(const RetrievalEvaluation& evaluation,
                                       const RetrievalOptions& options);

}  // namespace rio10
