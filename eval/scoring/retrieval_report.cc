#include "eval/scoring/retrieval_report.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace rio10 {
namespace {

using nlohmann::json;

std::string Describe(const RetrievalOptions& options) {
  return std::string(options.queries == RetrievalQueries::kRescans ? "3D-3D (re-scan graphs)"
                                                                   : "2D-3D (frame graphs)") +
         ", " +
         (options.similarity == SetSimilarity::kJaccard ? "Jaccard" : "Szymkiewicz-Simpson") +
         ", " + (options.parts == GraphParts::kNodes ? "nodes only" : "full graph");
}

json TopKSection(const RetrievalEvaluation& evaluation, const RetrievalOptions& options) {
  const json top = {evaluation.top_k.at(1), evaluation.top_k.at(3), evaluation.top_k.at(5)};
  char counts[256];
  std::snprintf(counts, sizeof counts,
                "%zu queries against %zu reference graphs; the rank of the true reference is "
                "1 + the number of other references scoring at least as high.",
                evaluation.queries.size(), evaluation.pool.size());
  return {{"title", "Top-k accuracy"},
          {"text", counts},
          {"table",
           {{"columns", {"queries", "pool", "top-1", "top-3", "top-5"}},
            {"rows", json::array({{evaluation.queries.size(), evaluation.pool.size(), top[0],
                                   top[1], top[2]}})}}},
          {"chart",
           {{"kind", "bar"},
            {"x_label", "k"},
            {"y_label", "accuracy"},
            {"y_min", 0},
            {"y_max", 1},
            {"categories", {"top-1", "top-3", "top-5"}},
            {"series", json::array({{{"name", Describe(options)}, {"values", top}}})}}}};
}

// How many queries have each rank (1 .. pool size; ties make ranks pessimistic).
json RanksSection(const RetrievalEvaluation& evaluation) {
  std::map<int, std::size_t> by_rank;
  for (const RetrievalQueryResult& q : evaluation.queries) ++by_rank[q.rank];
  json rank_rows = json::array(), rank_names = json::array(), rank_counts = json::array();
  for (const auto& [rank, count] : by_rank) {
    rank_rows.push_back({rank, count, static_cast<double>(count) / evaluation.queries.size()});
    rank_names.push_back("rank " + std::to_string(rank));
    rank_counts.push_back(count);
  }
  return {{"title", "Ranks"},
          {"text",
           "Queries by the pessimistic rank of their true reference (ranks.txt "
           "lists every query)."},
          {"table", {{"columns", {"rank", "queries", "fraction"}}, {"rows", rank_rows}}},
          {"chart",
           {{"kind", "bar"},
            {"x_label", "rank of the true reference"},
            {"y_label", "queries"},
            {"y_min", 0},
            {"categories", rank_names},
            {"series", json::array({{{"name", "queries"}, {"values", rank_counts}}})}}}};
}

// The queries that missed top-1, worst first (capped: ranks.txt has them all).
json MissedTop1Section(const RetrievalEvaluation& evaluation) {
  constexpr std::size_t kMaxListed = 100;
  std::vector<const RetrievalQueryResult*> missed;
  for (const RetrievalQueryResult& q : evaluation.queries) {
    if (q.rank > 1) missed.push_back(&q);
  }
  std::stable_sort(missed.begin(), missed.end(),
                   [](const RetrievalQueryResult* a, const RetrievalQueryResult* b) {
                     return a->rank > b->rank;
                   });
  json missed_rows = json::array();
  for (std::size_t i = 0; i < missed.size() && i < kMaxListed; ++i) {
    const RetrievalQueryResult& q = *missed[i];
    missed_rows.push_back({q.query, q.truth, q.rank, q.best_match, q.best_score, q.truth_score});
  }
  std::string missed_text =
      missed.empty()
          ? "Every query ranks its true reference first."
          : std::to_string(missed.size()) + " of " + std::to_string(evaluation.queries.size()) +
                " queries do not rank their true reference first" +
                (missed.size() > kMaxListed
                     ? "; the " + std::to_string(kMaxListed) + " worst are listed"
                     : std::string()) +
                ". A best match equal to the truth means a tie.";
  json missed_section = {{"title", "Queries missing top-1"}, {"text", missed_text}};
  if (!missed.empty()) {
    missed_section["table"] = {
        {"columns", {"query", "truth", "rank", "best match", "best score", "truth score"}},
        {"rows", missed_rows}};
  }
  return missed_section;
}

json InputsSection(const RetrievalEvaluation& evaluation) {
  return {
      {"title", "Inputs and skipped scans"},
      {"text", "Re-scans that could not be queried and graphs that took no part (references from " +
                   evaluation.reference_source + ")."},
      {"table",
       {{"columns", {"count", "value"}},
        {"rows",
         json::array(
             {{"re-scans known", evaluation.rescans},
              {"re-scans without a graph", evaluation.rescans_without_graph},
              {"re-scans whose reference has no graph", evaluation.rescans_without_reference_graph},
              {"re-scans without instance images (2D-3D)", evaluation.rescans_without_frames},
              {"frames seeing no instance (2D-3D, still ranked)",
               evaluation.frames_without_instances},
              {"graphs neither reference nor re-scan", evaluation.unassigned_scans}})}}}};
}

}  // namespace

std::string_view RetrievalQueriesName(RetrievalQueries queries) {
  return queries == RetrievalQueries::kRescans ? "rescans" : "frames";
}
std::string_view SetSimilarityName(SetSimilarity similarity) {
  return similarity == SetSimilarity::kJaccard ? "jaccard" : "simpson";
}
std::string_view GraphPartsName(GraphParts parts) {
  return parts == GraphParts::kNodes ? "nodes" : "graph";
}

std::optional<RetrievalQueries> ParseRetrievalQueries(std::string_view name) {
  for (const RetrievalQueries q : {RetrievalQueries::kRescans, RetrievalQueries::kFrames}) {
    if (RetrievalQueriesName(q) == name) return q;
  }
  return std::nullopt;
}
std::optional<SetSimilarity> ParseSetSimilarity(std::string_view name) {
  for (const SetSimilarity s : {SetSimilarity::kJaccard, SetSimilarity::kSzymkiewiczSimpson}) {
    if (SetSimilarityName(s) == name) return s;
  }
  return std::nullopt;
}
std::optional<GraphParts> ParseGraphParts(std::string_view name) {
  for (const GraphParts p : {GraphParts::kNodes, GraphParts::kGraph}) {
    if (GraphPartsName(p) == name) return p;
  }
  return std::nullopt;
}

json RetrievalSummaryJson(const RetrievalEvaluation& evaluation, const json& options) {
  double truth_score_sum = 0;
  for (const RetrievalQueryResult& q : evaluation.queries) truth_score_sum += q.truth_score;
  return {{"task", "scene_retrieval"},
          {"options", options},
          {"reference_source", evaluation.reference_source},
          {"top_k",
           {{"top1", evaluation.top_k.at(1)},
            {"top3", evaluation.top_k.at(3)},
            {"top5", evaluation.top_k.at(5)}}},
          {"counts",
           {{"queries", evaluation.queries.size()},
            {"pool", evaluation.pool.size()},
            {"rescans", evaluation.rescans},
            {"rescans_without_graph", evaluation.rescans_without_graph},
            {"rescans_without_reference_graph", evaluation.rescans_without_reference_graph},
            {"rescans_without_frames", evaluation.rescans_without_frames},
            {"frames_without_instances", evaluation.frames_without_instances},
            {"unassigned_scans", evaluation.unassigned_scans}}},
          {"mean_truth_score", truth_score_sum / evaluation.queries.size()},
          {"pool", evaluation.pool}};
}

std::string FormatRetrievalSummaryText(const RetrievalEvaluation& evaluation,
                                       const RetrievalOptions& options) {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer,
                "Scene retrieval (docs/METRICS.md#scene-retrieval): %s\n"
                "queries %zu against a pool of %zu reference graphs (references from %s)\n"
                "top-1 %.4f   top-3 %.4f   top-5 %.4f   (ties counted pessimistically)\n"
                "skipped re-scans: %zu without a graph, %zu whose reference has no graph, %zu "
                "without instance images; frames seeing no instance %zu; scans neither "
                "reference nor re-scan %zu\n",
                Describe(options).c_str(), evaluation.queries.size(), evaluation.pool.size(),
                evaluation.reference_source.c_str(), evaluation.top_k.at(1), evaluation.top_k.at(3),
                evaluation.top_k.at(5), evaluation.rescans_without_graph,
                evaluation.rescans_without_reference_graph, evaluation.rescans_without_frames,
                evaluation.frames_without_instances, evaluation.unassigned_scans);
  return buffer;
}

std::string FormatRetrievalRanks(const RetrievalEvaluation& evaluation) {
  std::string out = "# query truth rank best_match score (score: similarity of best_match)\n";
  char buffer[64];
  for (const RetrievalQueryResult& q : evaluation.queries) {
    std::snprintf(buffer, sizeof buffer, " %d ", q.rank);
    out += q.query + " " + q.truth + buffer + q.best_match;
    std::snprintf(buffer, sizeof buffer, " %.6f\n", q.best_score);
    out += buffer;
  }
  return out;
}

json RetrievalReportDocument(const RetrievalEvaluation& evaluation,
                             const RetrievalOptions& options) {
  json sections = json::array();
  sections.push_back(TopKSection(evaluation, options));
  sections.push_back(RanksSection(evaluation));
  sections.push_back(MissedTop1Section(evaluation));
  sections.push_back(InputsSection(evaluation));
  return {{"title", "Scene retrieval"}, {"subtitle", Describe(options)}, {"sections", sections}};
}

}  // namespace rio10
