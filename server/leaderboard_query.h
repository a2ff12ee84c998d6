// Reads and edits of submissions for the HTTP API and the pages: one submission with its
// result, a user's submissions, the leaderboard (best public entry per user and method), and
// the owner's metadata edits. Results are JSON (nlohmann) ready to send; never includes test
// per-frame errors (they are not stored, see job_queue.h).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "metrics/base/expected.h"
#include "submissions/sql_db.h"

namespace rio10 {

struct SubmissionRow {
  std::int64_t id = 0;
  std::int64_t user_id = 0;
  std::string user_name;
  std::string split;
  std::string method;
  std::string description;
  std::string paper_url;
  std::string code_url;
  bool is_public = false;
  std::string status;
  std::optional<std::string> reason;
  int attempts = 0;
  std::string file_name;
  std::string content_sha256;
  std::string convention;  // the pose convention of the upload: "camera-to-world", ...
  std::int64_t created_at = 0;
  std::optional<std::int64_t> started_at;
  std::optional<std::int64_t> finished_at;
  bool deleted = false;
  std::string validation_json;
  std::optional<std::string> summary_json;  // when finished
  std::optional<std::string> summary_text;
  bool has_errors = false;  // per-frame errors stored (val only)
};

// nullopt when no such submission or it was deleted.
Expected<std::optional<SubmissionRow>> LoadSubmission(sql::Database& db, std::int64_t id);
Expected<std::vector<SubmissionRow>> ListUserSubmissions(sql::Database& db,
                                                         std::int64_t user_id);
// Per-frame errors text (`frame_id dt dr dcre` lines) of a val submission.
Expected<std::optional<std::string>> LoadErrorsText(sql::Database& db, std::int64_t id);

// `detail`: add the summary (metrics, per_scene, per_sequence, filters, curves) and the
// validation report; else only the metrics.
nlohmann::json SubmissionToJson(const SubmissionRow& row, bool detail);

struct LeaderboardMetric {
  std::string_view key;    // key in summary.json "metrics"
  std::string_view label;  // column header
  bool higher_is_better;
};
// e_a_0.05m_5deg (the default sort), e_f_0.05, e_f_0.15, median_dt_m, median_dr_deg, na,
// outlier_a_0.5m_25deg, outlier_f_0.5.
const std::vector<LeaderboardMetric>& LeaderboardMetrics();
const LeaderboardMetric* FindLeaderboardMetric(std::string_view key);

// {"split", "sort", "metrics": [...], "entries": [{rank, id, user, method, ..., metrics,
// filters}]}: finished public submissions, best per (user, method) by `sort`, ranked.
Expected<nlohmann::json> BuildLeaderboard(sql::Database& db, std::string_view split,
                                          const LeaderboardMetric& sort);

struct MetadataPatch {
  std::optional<std::string> method;
  std::optional<std::string> description;
  std::optional<std::string> paper_url;
  std::optional<std::string> code_url;
  std::optional<bool> is_public;
};
Status UpdateSubmissionMetadata(sql::Database& db, std::int64_t id, const MetadataPatch& patch);
Status DeleteSubmission(sql::Database& db, std::int64_t id, std::int64_t now_s);

// Counts per status for /metrics.
Expected<std::vector<std::pair<std::string, std::int64_t>>> CountSubmissionsByStatus(
    sql::Database& db);

}  // namespace rio10
