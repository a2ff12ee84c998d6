// GET /api/v1/leaderboard (from the BoardCache, refreshed off the request path; gzip for
// clients that accept it), GET /healthz and GET /metrics.
#include <cstdio>
#include <string>

#include "server/http_answers.h"
#include "server/http_request.h"
#include "server/leaderboard_query.h"
#include "server/routes.h"
#include "server/server_state.h"
#include "submissions/leaderboard_db.h"

#include "eval/formats/json_file.h"
#include "server/http.h"

namespace rio10 {
namespace {

constexpr const char* kDefaultSort = "e_a_0.05m_5deg";

void SendBoard(const httplib::Request& req, httplib::Response& res,
               const BoardCache::Answer& answer) {
  res.set_header("Vary", "Accept-Encoding");
  if (!answer.gzip_body.empty() && AcceptsGzip(req)) {
    res.set_header("Content-Encoding", "gzip");
    res.set_content(answer.gzip_body, kJsonType);
  } else {
    res.set_content(answer.body, kJsonType);
  }
}

// The sort metric named by `sort` (default e_a_0.05m_5deg), or nullptr with the 400 set.
const LeaderboardMetric* SortOf(const httplib::Request& req, httplib::Response& res) {
  const std::string key = req.has_param("sort") ? req.get_param_value("sort") : kDefaultSort;
  const LeaderboardMetric* sort = FindLeaderboardMetric(key);
  if (sort != nullptr) return sort;
  std::string known;
  for (const LeaderboardMetric& metric : LeaderboardMetrics()) {
    known.append(known.empty() ? "" : ", ").append(metric.key);
  }
  SendError(res, 400, "bad_sort", "unknown sort metric '" + key + "'; use one of " + known);
  return nullptr;
}

void GetLeaderboard(ServerState& state, const httplib::Request& req, httplib::Response& res) {
  const std::string split = req.has_param("split") ? req.get_param_value("split") : "test";
  if (split != "val" && split != "test") {
    SendError(res, 400, "bad_split", "`split` must be `val` or `test`, not '" + split + "'");
    return;
  }
  const LeaderboardMetric* sort = SortOf(req, res);
  if (sort == nullptr) return;
  const Expected<std::shared_ptr<const BoardCache::Answer>> answer =
      state.board_cache.Get(split + "|" + std::string(sort->key));
  if (DatabaseFailed(res, answer)) return;
  SendBoard(req, res, **answer);
}

// The board of `key` ("split|sort"), built by the cache's refresher.
Expected<std::string> BuildBoard(ServerState& state, const std::string& key) {
  const std::size_t bar = key.find('|');
  const LeaderboardMetric* sort = FindLeaderboardMetric(key.substr(bar + 1));
  if (bar == std::string::npos || sort == nullptr) return Error{"no leaderboard " + key};
  Expected<DbPool::Lease> db = state.db_pool->Acquire();
  if (!db.ok()) return db.error();
  const Expected<nlohmann::json> board = BuildLeaderboard(**db, key.substr(0, bar), *sort);
  if (!board.ok()) return board.error();
  return DumpJson(*board);
}

// Changes when a result lands or a job starts or fails, whichever process recorded it.
Expected<std::string> BoardFingerprint(ServerState& state) {
  Expected<DbPool::Lease> db = state.db_pool->Acquire();
  if (!db.ok()) return db.error();
  const Expected<std::vector<std::pair<std::string, std::int64_t>>> counts =
      CountSubmissionsByStatus(**db);
  if (!counts.ok()) return counts.error();
  std::string text;
  for (const auto& [status, count] : *counts) {
    text.append(status).append("=").append(std::to_string(count)).append(";");
  }
  return text;
}

void Health(ServerState& state, const httplib::Request&, httplib::Response& res) {
  std::optional<DbPool::Lease> db = state.Db(res);
  if (!db) return;
  const Expected<int> version = ReadSchemaVersion(**db);
  if (DatabaseFailed(res, version)) return;
  SendJson(res, 200, {{"status", "ok"}, {"schema_version", *version}});
}

void Metrics(ServerState& state, const httplib::Request&, httplib::Response& res) {
  std::optional<DbPool::Lease> db = state.Db(res);
  if (!db) return;
  const Expected<std::vector<std::pair<std::string, std::int64_t>>> counts =
      CountSubmissionsByStatus(**db);
  res.status = 200;
  res.set_content(state.counters.Prometheus(counts.ok() ? &*counts : nullptr, state.workers.get()),
                  "text/plain; version=0.0.4");
}

}  // namespace

void AddBoardRoutes(httplib::Server& http, ServerState& state) {
  BoardCache::Options cache;
  cache.on_request_path = state.options.legacy_board_and_scoring;
  if (!state.options.quiet) {
    cache.log = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  }
  state.board_cache.Start([&state](const std::string& key) { return BuildBoard(state, key); },
                          [&state] { return BoardFingerprint(state); },
                          {std::string("val|") + kDefaultSort, std::string("test|") + kDefaultSort},
                          cache);
  http.Get("/api/v1/leaderboard", WithState(state, GetLeaderboard));
  http.Get("/healthz", WithState(state, Health));
  http.Get("/metrics", WithState(state, Metrics));
}

}  // namespace rio10
