#include "server/leaderboard_query.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace rio10 {
namespace {

using sql::Query;

constexpr const char* kSubmissionSelect =
    "SELECT s.id, s.user_id, u.name, s.split, s.method, s.description, s.paper_url, s.code_url, "
    "s.public, s.status, s.reason, s.attempts, s.file_name, s.content_sha256, s.created_at, "
    "s.started_at, s.finished_at, s.deleted_at IS NOT NULL, s.validation_json, r.summary_json, "
    "r.summary_text, r.errors_text IS NOT NULL, s.convention "
    "FROM submissions s JOIN users u ON u.id = s.user_id "
    "LEFT JOIN results r ON r.submission_id = s.id ";

// The same columns for the leaderboard, which needs only each summary's metrics and filters:
// the database cuts them out, so a rebuild neither copies nor parses the curves, tables and
// validation reports of every entry.
std::string BoardSelect(const sql::Database& db) {
  return "SELECT s.id, s.user_id, u.name, s.split, s.method, s.description, s.paper_url, "
         "s.code_url, s.public, s.status, s.reason, s.attempts, s.file_name, s.content_sha256, "
         "s.created_at, s.started_at, s.finished_at, s.deleted_at IS NOT NULL, '', " +
         db.connection().JsonSubset("r.summary_json", {"metrics", "filters"}) +
         ", NULL, r.errors_text IS NOT NULL, s.convention "
         "FROM submissions s JOIN users u ON u.id = s.user_id "
         "LEFT JOIN results r ON r.submission_id = s.id ";
}

SubmissionRow ReadRow(const Query& q) {
  SubmissionRow row;
  row.id = q.GetInt64(0);
  row.user_id = q.GetInt64(1);
  row.user_name = q.GetString(2);
  row.split = q.GetString(3);
  row.method = q.GetString(4);
  row.description = q.GetString(5);
  row.paper_url = q.GetString(6);
  row.code_url = q.GetString(7);
  row.is_public = q.GetInt64(8) != 0;
  row.status = q.GetString(9);
  row.reason = q.GetOptionalString(10);
  row.attempts = static_cast<int>(q.GetInt64(11));
  row.file_name = q.GetString(12);
  row.content_sha256 = q.GetString(13);
  row.created_at = q.GetInt64(14);
  row.started_at = q.GetOptionalInt64(15);
  row.finished_at = q.GetOptionalInt64(16);
  row.deleted = q.GetInt64(17) != 0;
  row.validation_json = q.GetString(18);
  row.summary_json = q.GetOptionalString(19);
  row.summary_text = q.GetOptionalString(20);
  row.has_errors = q.GetInt64(21) != 0;
  row.convention = q.GetString(22);
  return row;
}

nlohmann::json ParseOrNull(const std::optional<std::string>& text) {
  if (!text) return nullptr;
  nlohmann::json parsed = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  return parsed.is_discarded() ? nlohmann::json(nullptr) : parsed;
}

nlohmann::json OptionalInt(const std::optional<std::int64_t>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

std::optional<double> MetricOf(const nlohmann::json& summary, std::string_view key) {
  if (!summary.is_object() || !summary.contains("metrics")) return std::nullopt;
  const nlohmann::json& metrics = summary["metrics"];
  const std::string name(key);
  if (!metrics.is_object() || !metrics.contains(name) || !metrics[name].is_number()) {
    return std::nullopt;
  }
  const double value = metrics[name].get<double>();
  if (!std::isfinite(value)) return std::nullopt;
  return value;
}

}  // namespace

Expected<std::optional<SubmissionRow>> LoadSubmission(sql::Database& db, std::int64_t id) {
  Query q(db.Prepare(std::string(kSubmissionSelect) + "WHERE s.id = ?1 AND s.deleted_at IS NULL"));
  q.Bind(1, id);
  Expected<bool> row = q.Step();
  if (!row.ok()) return row.error();
  if (!*row) return std::optional<SubmissionRow>();
  return std::optional<SubmissionRow>(ReadRow(q));
}

Expected<std::vector<SubmissionRow>> ListUserSubmissions(sql::Database& db, std::int64_t user_id) {
  Query q(db.Prepare(std::string(kSubmissionSelect) +
                     "WHERE s.user_id = ?1 AND s.deleted_at IS NULL ORDER BY s.id DESC"));
  q.Bind(1, user_id);
  std::vector<SubmissionRow> rows;
  while (true) {
    Expected<bool> row = q.Step();
    if (!row.ok()) return row.error();
    if (!*row) break;
    rows.push_back(ReadRow(q));
  }
  return rows;
}

Expected<std::optional<std::string>> LoadErrorsText(sql::Database& db, std::int64_t id) {
  // The split check is repeated here so no caller can reach test errors even by mistake.
  Query q(
      db.Prepare("SELECT r.errors_text FROM results r JOIN submissions s ON s.id = r.submission_id "
                 "WHERE r.submission_id = ?1 AND s.split = 'val' AND s.deleted_at IS NULL"));
  q.Bind(1, id);
  Expected<bool> row = q.Step();
  if (!row.ok()) return row.error();
  if (!*row) return std::optional<std::string>();
  return q.GetOptionalString(0);
}

nlohmann::json SubmissionToJson(const SubmissionRow& row, bool detail) {
  nlohmann::json out = {
      {"id", row.id},
      {"user", row.user_name},
      {"split", row.split},
      {"method", row.method},
      {"description", row.description},
      {"paper_url", row.paper_url},
      {"code_url", row.code_url},
      {"public", row.is_public},
      {"status", row.status},
      {"reason", row.reason ? nlohmann::json(*row.reason) : nlohmann::json(nullptr)},
      {"attempts", row.attempts},
      {"file_name", row.file_name},
      {"convention", row.convention},
      {"content_sha256", row.content_sha256},
      {"created_at", row.created_at},
      {"started_at", OptionalInt(row.started_at)},
      {"finished_at", OptionalInt(row.finished_at)},
      {"errors_available", row.has_errors && row.split == "val"},
  };
  const nlohmann::json summary = ParseOrNull(row.summary_json);
  if (summary.is_object() && summary.contains("metrics")) {
    out["metrics"] = summary["metrics"];
  } else {
    out["metrics"] = nullptr;
  }
  if (detail) {
    out["summary"] = summary;
    out["summary_text"] = row.summary_text ? nlohmann::json(*row.summary_text) : nullptr;
    for (const char* key : {"per_scene", "per_sequence", "filters", "curves"}) {
      out[key] = summary.is_object() && summary.contains(key) ? summary[key] : nullptr;
    }
    out["validation"] = ParseOrNull(row.validation_json);
  }
  return out;
}

const std::vector<LeaderboardMetric>& LeaderboardMetrics() {
  static const std::vector<LeaderboardMetric> metrics = {
      {"e_a_0.05m_5deg", "e_a(0.05m,5deg)", true},
      {"e_f_0.05", "e_f(0.05)", true},
      {"e_f_0.15", "e_f(0.15)", true},
      {"median_dt_m", "median dt (m)", false},
      {"median_dr_deg", "median dr (deg)", false},
      {"na", "N/A", false},
      {"outlier_a_0.5m_25deg", "outlier_a(0.5m,25deg)", false},
      {"outlier_f_0.5", "outlier_f(0.5)", false},
  };
  return metrics;
}

const LeaderboardMetric* FindLeaderboardMetric(std::string_view key) {
  for (const LeaderboardMetric& metric : LeaderboardMetrics()) {
    if (metric.key == key) return &metric;
  }
  return nullptr;
}

Expected<nlohmann::json> BuildLeaderboard(sql::Database& db, std::string_view split,
                                          const LeaderboardMetric& sort) {
  Query q(db.Prepare(BoardSelect(db) +
                     "WHERE s.split = ?1 AND s.public = 1 AND s.status = 'finished' "
                     "AND s.deleted_at IS NULL AND r.summary_json IS NOT NULL ORDER BY s.id"));
  q.Bind(1, split);
  struct Candidate {
    SubmissionRow row;
    nlohmann::json summary;
    std::optional<double> value;
  };
  std::map<std::pair<std::int64_t, std::string>, Candidate> best;
  auto better = [&](const std::optional<double>& a, const std::optional<double>& b) {
    if (!a) return false;
    if (!b) return true;
    return sort.higher_is_better ? *a > *b : *a < *b;
  };
  while (true) {
    Expected<bool> row = q.Step();
    if (!row.ok()) return row.error();
    if (!*row) break;
    Candidate candidate{ReadRow(q), nullptr, std::nullopt};
    candidate.summary = ParseOrNull(candidate.row.summary_json);
    candidate.value = MetricOf(candidate.summary, sort.key);
    const auto key = std::make_pair(candidate.row.user_id, candidate.row.method);
    auto found = best.find(key);
    if (found == best.end()) {
      best.emplace(key, std::move(candidate));
    } else if (better(candidate.value, found->second.value)) {
      found->second = std::move(candidate);
    }
  }
  std::vector<Candidate*> ordered;
  for (auto& [key, candidate] : best) ordered.push_back(&candidate);
  std::stable_sort(ordered.begin(), ordered.end(), [&](const Candidate* a, const Candidate* b) {
    if (better(a->value, b->value)) return true;
    if (better(b->value, a->value)) return false;
    return a->row.id < b->row.id;  // earlier submission first on ties
  });
  nlohmann::json entries = nlohmann::json::array();
  int rank = 0;
  for (const Candidate* candidate : ordered) {
    nlohmann::json entry = SubmissionToJson(candidate->row, /*detail=*/false);
    entry.erase("content_sha256");
    entry.erase("file_name");
    entry.erase("attempts");
    entry.erase("reason");
    entry["rank"] = ++rank;
    entry["filters"] = candidate->summary.is_object() && candidate->summary.contains("filters")
                           ? candidate->summary["filters"]
                           : nullptr;
    entries.push_back(std::move(entry));
  }
  nlohmann::json metrics = nlohmann::json::array();
  for (const LeaderboardMetric& metric : LeaderboardMetrics()) {
    metrics.push_back({{"key", metric.key},
                       {"label", metric.label},
                       {"higher_is_better", metric.higher_is_better}});
  }
  return nlohmann::json{
      {"split", split}, {"sort", sort.key}, {"metrics", metrics}, {"entries", entries}};
}

Status UpdateSubmissionMetadata(sql::Database& db, std::int64_t id, const MetadataPatch& patch) {
  Query q(
      db.Prepare("UPDATE submissions SET method = COALESCE(?2, method), "
                 "description = COALESCE(?3, description), paper_url = COALESCE(?4, paper_url), "
                 "code_url = COALESCE(?5, code_url), public = COALESCE(?6, public) "
                 "WHERE id = ?1 AND deleted_at IS NULL"));
  q.Bind(1, id)
      .Bind(2, patch.method)
      .Bind(3, patch.description)
      .Bind(4, patch.paper_url)
      .Bind(5, patch.code_url);
  if (patch.is_public) {
    q.Bind(6, *patch.is_public ? 1 : 0);
  } else {
    q.BindNull(6);
  }
  return q.Run();
}

Status DeleteSubmission(sql::Database& db, std::int64_t id, std::int64_t now_s) {
  Query q(db.Prepare(
      "UPDATE submissions SET deleted_at = ?2, public = 0 WHERE id = ?1 AND deleted_at IS NULL"));
  q.Bind(1, id).Bind(2, now_s);
  return q.Run();
}

Expected<std::vector<std::pair<std::string, std::int64_t>>> CountSubmissionsByStatus(
    sql::Database& db) {
  Query q(db.Prepare(
      "SELECT status, COUNT(*) FROM submissions WHERE deleted_at IS NULL GROUP BY status"));
  std::vector<std::pair<std::string, std::int64_t>> counts;
  for (const char* status : {"queued", "running", "finished", "failed"}) {
    counts.emplace_back(status, 0);
  }
  while (true) {
    Expected<bool> row = q.Step();
    if (!row.ok()) return row.error();
    if (!*row) break;
    for (auto& [status, count] : counts) {
      if (status == q.GetString(0)) count = q.GetInt64(1);
    }
  }
  return counts;
}

}  // namespace rio10
