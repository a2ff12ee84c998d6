// GET /api/v1/leaderboard (through the one-second BoardCache, gzip for clients that accept
// it), GET /healthz and GET /metrics.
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
  const std::string key = req.has_param("sort") ? req.get_param_value("sort") : "e_a_0.05m_5deg";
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
  bool answered = false;  // the pool failed and answered 503 itself
  const Expected<BoardCache::Answer> answer =
      state.board_cache.Get(split + "|" + std::string(sort->key), [&]() -> Expected<std::string> {
        std::optional<DbPool::Lease> db = state.Db(res);
        if (!db) {
          answered = true;
          return Error{"no database"};
        }
        const Expected<nlohmann::json> board = BuildLeaderboard(**db, split, *sort);
        if (!board.ok()) return board.error();
        return DumpJson(*board);
      });
  if (answered || DatabaseFailed(res, answer)) return;
  SendBoard(req, res, *answer);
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
  http.Get("/api/v1/leaderboard", WithState(state, GetLeaderboard));
  http.Get("/healthz", WithState(state, Health));
  http.Get("/metrics", WithState(state, Metrics));
}

}  // namespace rio10
