// Reading and editing submissions: GET /api/v1/submissions (mine), GET .../{id} and
// .../{id}/errors (the owner, or anyone for public finished ones), PATCH and DELETE (owner).
#include <sstream>
#include <string>

#include "server/http_answers.h"
#include "server/http_request.h"
#include "server/leaderboard_query.h"
#include "server/request_auth.h"
#include "server/routes.h"
#include "server/server_state.h"
#include "server/unix_time.h"
#include "submissions/upload_intake.h"

#include "server/http.h"

namespace rio10 {
namespace {

using Json = nlohmann::json;

struct Readable {
  SubmissionRow row;
  bool is_owner = false;
};

// The submission if the caller may read it: the owner always, others only public finished
// ones. Answers 404 otherwise (existence is not revealed).
std::optional<Readable> FindReadable(const httplib::Request& req, httplib::Response& res,
                                     sql::Database& db) {
  const AuthOutcome auth = Authenticate(req, res, db, Access::kAnyone);
  if (auth.refused) return std::nullopt;
  const std::optional<std::int64_t> id = ParseId(req.matches[1]);
  Expected<std::optional<SubmissionRow>> row =
      id ? LoadSubmission(db, *id) : Expected<std::optional<SubmissionRow>>(std::nullopt);
  if (DatabaseFailed(res, row)) return std::nullopt;
  const bool is_owner = row->has_value() && auth.caller && auth.caller->user.id == (*row)->user_id;
  if (!row->has_value() || (!is_owner && !((*row)->is_public && (*row)->status == "finished"))) {
    SendError(res, 404, "not_found",
              "no submission " + std::string(req.matches[1]) +
                  " that you may see (private submissions are visible to their owner only)");
    return std::nullopt;
  }
  return Readable{std::move(**row), is_owner};
}

// The submission of the path if it is the caller's; 404 for anyone else's.
std::optional<SubmissionRow> FindOwned(const httplib::Request& req, httplib::Response& res,
                                       sql::Database& db, const Caller& caller) {
  const std::optional<std::int64_t> id = ParseId(req.matches[1]);
  Expected<std::optional<SubmissionRow>> row =
      id ? LoadSubmission(db, *id) : Expected<std::optional<SubmissionRow>>(std::nullopt);
  if (DatabaseFailed(res, row)) return std::nullopt;
  if (!row->has_value() || (*row)->user_id != caller.user.id) {
    SendError(res, 404, "not_found", "no submission " + std::string(req.matches[1]) + " of yours");
    return std::nullopt;
  }
  return std::move(**row);
}

void GetSubmission(ServerState& state, const httplib::Request& req, httplib::Response& res) {
  std::optional<DbPool::Lease> db = state.Db(res);
  if (!db) return;
  const std::optional<Readable> found = FindReadable(req, res, **db);
  if (!found) return;
  Json body = SubmissionToJson(found->row, /*detail=*/true);
  body["owner"] = found->is_owner;
  if (!found->is_owner) {
    body.erase("validation");
    body.erase("content_sha256");
  }
  SendJson(res, 200, body);
}

Json FrameErrorsJson(const std::string& errors_text) {
  Json frames = Json::array();
  std::istringstream lines(errors_text);
  std::string frame;
  double dt = 0, dr = 0, dcre = 0;
  while (lines >> frame >> dt >> dr >> dcre) {
    frames.push_back({{"frame", frame}, {"dt_m", dt}, {"dr_deg", dr}, {"dcre", dcre}});
  }
  return frames;
}

void GetErrors(ServerState& state, const httplib::Request& req, httplib::Response& res) {
  std::optional<DbPool::Lease> db = state.Db(res);
  if (!db) return;
  const std::optional<Readable> found = FindReadable(req, res, **db);
  if (!found) return;
  const SubmissionRow& row = found->row;
  if (row.split != "val") {
    SendError(res, 403, "test_errors_hidden",
              "per-frame errors of test submissions are never published (the test ground "
              "truth stays hidden); the summary, per-scene and per-filter results are in "
              "GET /api/v1/submissions/" +
                  std::to_string(row.id));
    return;
  }
  if (row.status != "finished") {
    SendError(res, 409, "not_finished",
              "submission " + std::to_string(row.id) + " is " + row.status +
                  "; per-frame errors exist once it is finished");
    return;
  }
  const Expected<std::optional<std::string>> text = LoadErrorsText(**db, row.id);
  if (DatabaseFailed(res, text)) return;
  const std::string errors = text->value_or("");
  if (req.get_param_value("format") == "txt") {
    res.set_content(errors, "text/plain; charset=utf-8");
    return;
  }
  SendJson(res, 200, {{"id", row.id}, {"split", "val"}, {"errors", FrameErrorsJson(errors)}});
}

void ListMine(ServerState& state, const httplib::Request& req, httplib::Response& res) {
  std::optional<DbPool::Lease> db = state.Db(res);
  if (!db) return;
  const AuthOutcome auth = Authenticate(req, res, **db, Access::kUser);
  if (auth.refused) return;
  const Expected<std::vector<SubmissionRow>> rows = ListUserSubmissions(**db, auth.caller->user.id);
  if (DatabaseFailed(res, rows)) return;
  Json list = Json::array();
  for (const SubmissionRow& row : *rows) list.push_back(SubmissionToJson(row, false));
  SendJson(res, 200, {{"user", auth.caller->user.name}, {"submissions", list}});
}

// One edited field of a PATCH body, or the rule it breaks.
Status ApplyPatchField(const std::string& key, const Json& value, MetadataPatch* patch) {
  if (key == "public") {
    if (!value.is_boolean()) return Error{"`public` must be true or false"};
    patch->is_public = value.get<bool>();
    return OkStatus();
  }
  if (key != "method" && key != "description" && key != "paper_url" && key != "code_url") {
    return Error{"unknown field `" + key +
                 "`; editable: method, description, paper_url, code_url, public"};
  }
  if (!value.is_string()) return Error{"`" + key + "` must be a string"};
  const std::string text = value.get<std::string>();
  if (key == "method") {
    patch->method = text;
    return CheckMethodName(text);
  }
  if (key == "description") {
    patch->description = text;
    return CheckDescription(text);
  }
  (key == "paper_url" ? patch->paper_url : patch->code_url) = text;
  return CheckUrl(key, text);
}

struct OwnedWrite {
  DbPool::Lease db;
  SubmissionRow row;
};

// PATCH and DELETE: a connection and the caller's own submission, or nullopt with the
// answer (401, 403, 404 or 503) set.
std::optional<OwnedWrite> OpenOwnedForWrite(ServerState& state, const httplib::Request& req,
                                            httplib::Response& res) {
  std::optional<DbPool::Lease> db = state.Db(res);
  if (!db) return std::nullopt;
  const AuthOutcome auth = Authenticate(req, res, **db, Access::kUserWrite);
  if (auth.refused) return std::nullopt;
  std::optional<SubmissionRow> row = FindOwned(req, res, **db, *auth.caller);
  if (!row) return std::nullopt;
  return OwnedWrite{std::move(*db), std::move(*row)};
}

void PatchSubmission(ServerState& state, const httplib::Request& req, httplib::Response& res) {
  std::optional<OwnedWrite> owned = OpenOwnedForWrite(state, req, res);
  if (!owned) return;
  sql::Database& db = *owned->db;
  const SubmissionRow& row = owned->row;
  if (req.get_header_value("Content-Type").rfind("application/json", 0) != 0) {
    SendError(res, 415, "unsupported_media_type", "send the changes as application/json");
    return;
  }
  const Json body = Json::parse(req.body, nullptr, false);
  if (body.is_discarded() || !body.is_object()) {
    SendError(res, 400, "bad_json", "the body is not a JSON object");
    return;
  }
  MetadataPatch patch;
  for (const auto& [key, value] : body.items()) {
    const Status field = ApplyPatchField(key, value, &patch);
    if (!field.ok()) {
      SendError(res, 400, "bad_field", field.message());
      return;
    }
  }
  if (DatabaseFailed(res, UpdateSubmissionMetadata(db, row.id, patch))) return;
  state.board_cache.Invalidate();
  const Expected<std::optional<SubmissionRow>> fresh = LoadSubmission(db, row.id);
  if (!fresh.ok() || !fresh->has_value()) {
    SendDatabaseUnavailable(res, "cannot reload the submission");
    return;
  }
  SendJson(res, 200, SubmissionToJson(**fresh, false));
}

void DeleteOwn(ServerState& state, const httplib::Request& req, httplib::Response& res) {
  std::optional<OwnedWrite> owned = OpenOwnedForWrite(state, req, res);
  if (!owned) return;
  if (DatabaseFailed(res, DeleteSubmission(*owned->db, owned->row.id, NowSeconds()))) return;
  state.board_cache.Invalidate();
  res.status = 204;
}

}  // namespace

void AddSubmissionRoutes(httplib::Server& http, ServerState& state) {
  http.Get("/api/v1/submissions", WithState(state, ListMine));
  http.Get(R"(/api/v1/submissions/([^/]+))", WithState(state, GetSubmission));
  http.Get(R"(/api/v1/submissions/([^/]+)/errors)", WithState(state, GetErrors));
  http.Patch(R"(/api/v1/submissions/([^/]+))", WithState(state, PatchSubmission));
  http.Delete(R"(/api/v1/submissions/([^/]+))", WithState(state, DeleteOwn));
}

}  // namespace rio10
