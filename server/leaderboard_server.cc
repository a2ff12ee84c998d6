#include "server/leaderboard_server.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <unordered_map>

#include "eval/dataset/dataset.h"
#include "eval/formats/pose_file.h"
#include "metrics/base/gzip.h"
#include "server/accounts.h"
#include "server/leaderboard_query.h"
#include "submissions/crypto.h"
#include "submissions/leaderboard_db.h"
#include "submissions/upload_store.h"
#include "submissions/validation.h"

// After Eigen (via eval/): <resolv.h>, which httplib includes, defines a macro `_res`.
#include <httplib.h>

namespace rio10 {
namespace {

using Json = nlohmann::json;
constexpr const char* kSessionCookie = "rio10_session";
constexpr const char* kAnonCsrfCookie = "rio10_csrf";
// The pages (web/src/pages) load only /static/<page>.js and .css and call the API: nothing
// inline, nothing from elsewhere, no plugins, no framing.
constexpr const char* kPageCsp =
    "default-src 'none'; script-src 'self'; style-src 'self'; connect-src 'self'; "
    "img-src 'self'; form-action 'self'; base-uri 'none'; frame-ancestors 'none'";

std::int64_t NowSeconds() {
  return std::chrono::duration_cast<std::chrono::seconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string ReadFileOrEmpty(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// Every error answer: {"error": {"code", "message"}} plus optional extra members.
void SendError(httplib::Response& res, int status, std::string_view code, std::string_view message,
               Json extra = Json::object()) {
  Json body = std::move(extra);
  body["error"] = {{"code", code}, {"message", message}};
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

// httplib 0.11 compresses every answer whose type is exactly "application/json" (or text/*)
// for a client that accepts it, brotli first at quality 11: 360 ms for a 57 KB leaderboard,
// on every request of every browser. With the charset parameter it leaves the body alone;
// the leaderboard sends a gzip body it compressed once per rebuild instead.
constexpr const char* kJsonType = "application/json; charset=utf-8";

void SendJson(httplib::Response& res, int status, const Json& body) {
  res.status = status;
  res.set_content(body.dump(), kJsonType);
}

bool AcceptsGzip(const httplib::Request& req) {
  return req.get_header_value("Accept-Encoding").find("gzip") != std::string::npos;
}

std::map<std::string, std::string> ParseCookies(const httplib::Request& req) {
  std::map<std::string, std::string> cookies;
  const std::string header = req.get_header_value("Cookie");
  std::size_t start = 0;
  while (start < header.size()) {
    std::size_t end = header.find(';', start);
    if (end == std::string::npos) end = header.size();
    std::string item = header.substr(start, end - start);
    const std::size_t eq = item.find('=');
    if (eq != std::string::npos) {
      std::string name = item.substr(0, eq);
      name.erase(0, name.find_first_not_of(' '));
      cookies[name] = item.substr(eq + 1);
    }
    start = end + 1;
  }
  return cookies;
}

bool ParseBool(std::string_view text, bool* value) {
  if (text == "1" || text == "true" || text == "yes" || text == "on") {
    *value = true;
    return true;
  }
  if (text == "0" || text == "false" || text == "no" || text == "off" || text.empty()) {
    *value = false;
    return true;
  }
  return false;
}

std::optional<std::int64_t> ParseId(const std::string& text) {
  if (text.empty() || text.size() > 18) return std::nullopt;
  std::int64_t value = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return std::nullopt;
    value = value * 10 + (c - '0');
  }
  return value;
}

// One SQLite connection per concurrent request (connections are not shared across threads).
class DbPool {
 public:
  explicit DbPool(std::filesystem::path path) : path_(std::move(path)) {}
  class Lease {
   public:
    Lease(DbPool& pool, std::unique_ptr<sqlite::Database> db) : pool_(pool), db_(std::move(db)) {}
    ~Lease() {
      if (db_) pool_.Return(std::move(db_));
    }
    Lease(Lease&&) = default;
    sqlite::Database& operator*() { return *db_; }
    sqlite::Database* operator->() { return db_.get(); }

   private:
    DbPool& pool_;
    std::unique_ptr<sqlite::Database> db_;
  };
  Expected<Lease> Acquire() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!free_.empty()) {
        std::unique_ptr<sqlite::Database> db = std::move(free_.back());
        free_.pop_back();
        return Lease(*this, std::move(db));
      }
    }
    Expected<sqlite::Database> db = OpenLeaderboardDatabase(path_);
    if (!db.ok()) return db.error();
    return Lease(*this, std::make_unique<sqlite::Database>(std::move(*db)));
  }

 private:
  void Return(std::unique_ptr<sqlite::Database> db) {
    std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(std::move(db));
  }
  std::filesystem::path path_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<sqlite::Database>> free_;
};

// Failed logins per key in a sliding window.
class LoginLimiter {
 public:
  LoginLimiter(int max_failures, int window_s) : max_(max_failures), window_s_(window_s) {}
  // Seconds to wait when blocked, else 0.
  std::int64_t BlockedFor(const std::string& key, std::int64_t now) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::deque<std::int64_t>& times = failures_[key];
    while (!times.empty() && times.front() <= now - window_s_) times.pop_front();
    if (static_cast<int>(times.size()) < max_) return 0;
    return times.front() + window_s_ - now;
  }
  void RecordFailure(const std::string& key, std::int64_t now) {
    std::lock_guard<std::mutex> lock(mutex_);
    failures_[key].push_back(now);
  }
  void Clear(const std::string& key) {
    std::lock_guard<std::mutex> lock(mutex_);
    failures_.erase(key);
  }

 private:
  int max_;
  int window_s_;
  std::mutex mutex_;
  std::unordered_map<std::string, std::deque<std::int64_t>> failures_;
};

struct Caller {
  User user;
  bool via_session = false;
  std::string csrf_token;  // of the session
};

struct UploadFields {
  std::string file_name = "upload.txt";
  std::string file;
  std::map<std::string, std::string> fields;
  bool saw_file = false;
};

}  // namespace

struct LeaderboardServer::Impl {
  ServerOptions options;
  Scorer scorer;
  httplib::Server http;
  std::unique_ptr<DbPool> db_pool;
  std::optional<UploadStore> store;
  std::optional<Dataset> dataset;
  std::vector<FrameId> val_frames;
  std::vector<FrameId> test_frames;
  std::vector<PoseRecord> val_ground_truth;  // public: used for the inverted-poses hint
  std::unique_ptr<WorkerPool> workers;
  std::unique_ptr<LoginLimiter> login_limiter;
  int bound_port = 0;

  // Leaderboard answers cached for a second per (split, sort). One request rebuilds an
  // expired answer while the others keep getting the previous one, and requests that find no
  // answer yet wait for the one being built: concurrent readers never rebuild in parallel.
  struct CachedBoard {
    std::chrono::steady_clock::time_point built;
    std::string body;         // empty until built
    std::string gzip_body;    // the same, gzip-compressed (empty if compression failed)
    bool refreshing = false;  // a request is building a new body
  };
  std::mutex cache_mutex;
  std::condition_variable cache_built;
  std::map<std::string, CachedBoard> cache;
  std::uint64_t cache_generation = 0;  // bumped by InvalidateCache

  // Gzipped script bundles, keyed by file, rebuilt when the file's time or size changes.
  struct GzippedBundle {
    std::filesystem::file_time_type written;
    std::uintmax_t size_bytes = 0;
    std::string gzip;
  };
  std::mutex bundle_mutex;
  std::map<std::filesystem::path, GzippedBundle> gzipped_bundles;

  // /metrics counters.
  std::mutex metrics_mutex;
  std::map<std::pair<std::string, int>, std::int64_t> requests;  // (method, status)
  std::atomic<std::int64_t> uploads_accepted{0};
  std::atomic<std::int64_t> uploads_rejected{0};
  std::atomic<std::int64_t> upload_validate_us_total{0};

  void InvalidateCache() {
    std::lock_guard<std::mutex> lock(cache_mutex);
    cache.clear();
    ++cache_generation;
    cache_built.notify_all();
  }

  // --- authentication -------------------------------------------------------------------
  // The caller from a Bearer token or a session cookie; nullopt when anonymous. A wrong token
  // is reported (401) rather than treated as anonymous.
  Expected<std::optional<Caller>> Identify(const httplib::Request& req, sqlite::Database& db,
                                           bool* bad_token) {
    *bad_token = false;
    const std::string authorization = req.get_header_value("Authorization");
    if (!authorization.empty()) {
      if (authorization.rfind("Bearer ", 0) != 0) {
        *bad_token = true;
        return std::optional<Caller>();
      }
      Expected<std::optional<User>> user = AuthenticateToken(db, authorization.substr(7));
      if (!user.ok()) return user.error();
      if (!user->has_value()) {
        *bad_token = true;
        return std::optional<Caller>();
      }
      return std::optional<Caller>(Caller{**user, false, ""});
    }
    const auto cookies = ParseCookies(req);
    const auto session_cookie = cookies.find(kSessionCookie);
    if (session_cookie == cookies.end()) return std::optional<Caller>();
    Expected<std::optional<Session>> session =
        LookupSession(db, session_cookie->second, NowSeconds());
    if (!session.ok()) return session.error();
    if (!session->has_value()) return std::optional<Caller>();
    return std::optional<Caller>(Caller{(*session)->user, true, (*session)->csrf_token});
  }

  // For routes that need a user: answers 401 and returns nullopt when there is none.
  std::optional<Caller> RequireCaller(const httplib::Request& req, httplib::Response& res,
                                      sqlite::Database& db, bool state_changing,
                                      const std::string& form_csrf = "") {
    bool bad_token = false;
    Expected<std::optional<Caller>> caller = Identify(req, db, &bad_token);
    if (!caller.ok()) {
      SendError(res, 503, "database_unavailable", caller.message());
      return std::nullopt;
    }
    if (bad_token) {
      SendError(res, 401, "invalid_token",
                "the API token is not valid (revoked, mistyped or the account is disabled); "
                "send `Authorization: Bearer rio10_...` with the token `rio10 admin` printed");
      return std::nullopt;
    }
    if (!caller->has_value()) {
      SendError(res, 401, "unauthorized",
                "sign in at /login or send `Authorization: Bearer TOKEN`");
      return std::nullopt;
    }
    if (state_changing && (*caller)->via_session) {
      std::string sent = req.get_header_value("X-CSRF-Token");
      if (sent.empty()) sent = form_csrf;
      if (!SecretsEqual(sent, (*caller)->csrf_token)) {
        SendError(res, 403, "csrf_failed",
                  "missing or wrong CSRF token: reload the page and submit the form again");
        return std::nullopt;
      }
    }
    return **caller;
  }

  std::optional<DbPool::Lease> Db(httplib::Response& res) {
    Expected<DbPool::Lease> lease = db_pool->Acquire();
    if (!lease.ok()) {
      SendError(res, 503, "database_unavailable", lease.message());
      return std::nullopt;
    }
    return std::move(*lease);
  }

  // --- limits ---------------------------------------------------------------------------
  bool IsUploadRoute(const httplib::Request& req) const {
    return req.method == "POST" && req.path == "/api/v1/submissions";
  }

  httplib::Server::HandlerResponse PreRouting(const httplib::Request& req, httplib::Response& res) {
    const bool body_method = req.method == "POST" || req.method == "PUT" || req.method == "PATCH" ||
                             req.method == "DELETE";
    if (!body_method) return httplib::Server::HandlerResponse::Unhandled;
    const bool upload = IsUploadRoute(req);
    const std::size_t cap = upload ? options.max_upload_bytes : options.max_small_body_bytes;
    const std::string length = req.get_header_value("Content-Length");
    const std::string encoding = req.get_header_value("Transfer-Encoding");
    if (!length.empty()) {
      const std::optional<std::int64_t> bytes = ParseId(length);
      if (!bytes) {
        SendError(res, 400, "bad_content_length", "Content-Length is not a number");
      } else if (static_cast<std::uint64_t>(*bytes) > cap) {
        SendError(res, 413, "payload_too_large",
                  "the request body has " + length + " bytes; the limit is " + std::to_string(cap) +
                      (upload ? " (gzip the file: it is accepted)" : ""));
      } else {
        return httplib::Server::HandlerResponse::Unhandled;
      }
    } else if (encoding.find("chunked") != std::string::npos) {
      // httplib 0.11 applies its payload limit only with a Content-Length: uploads count the
      // bytes themselves (content receiver), every other route refuses chunked bodies.
      if (upload) return httplib::Server::HandlerResponse::Unhandled;
      SendError(res, 411, "length_required",
                "send a Content-Length header (chunked bodies are accepted only for uploads)");
    } else if (req.method == "DELETE") {
      return httplib::Server::HandlerResponse::Unhandled;  // no body expected (RFC 9110)
    } else {
      SendError(res, 411, "length_required", "send a Content-Length header (0 for an empty body)");
    }
    res.set_header("Connection", "close");  // the unread body must not be parsed as a request
    return httplib::Server::HandlerResponse::Handled;
  }

  // Reads the upload body (multipart or raw), counting bytes against the cap whatever the
  // framing. False (with the answer set) when too large or malformed.
  bool ReadUpload(const httplib::Request& req, httplib::Response& res,
                  const httplib::ContentReader& reader, UploadFields* upload) {
    std::size_t total = 0;
    bool too_large = false;
    auto count = [&](std::size_t n) {
      total += n;
      if (total > options.max_upload_bytes) too_large = true;
      return !too_large;
    };
    bool ok = true;
    if (req.is_multipart_form_data()) {
      std::string current;
      ok = reader(
          [&](const httplib::MultipartFormData& part) {
            current = part.name;
            if (current == "file") {
              upload->saw_file = true;
              if (!part.filename.empty()) upload->file_name = part.filename;
            }
            return true;
          },
          [&](const char* data, std::size_t n) {
            if (!count(n)) return false;
            if (current == "file") {
              upload->file.append(data, n);
            } else {
              std::string& field = upload->fields[current];
              if (field.size() + n > options.max_small_body_bytes) {
                too_large = true;
                return false;
              }
              field.append(data, n);
            }
            return true;
          });
    } else {
      upload->saw_file = true;
      ok = reader([&](const char* data, std::size_t n) {
        if (!count(n)) return false;
        upload->file.append(data, n);
        return true;
      });
      for (const auto& [key, value] : req.params) upload->fields[key] = value;
      if (req.has_param("file_name")) upload->file_name = req.get_param_value("file_name");
    }
    if (too_large) {
      SendError(res, 413, "payload_too_large",
                "the upload exceeds " + std::to_string(options.max_upload_bytes) +
                    " bytes (gzip the file: it is accepted)");
      res.set_header("Connection", "close");
      return false;
    }
    if (!ok) {
      SendError(res, 400, "bad_body", "the request body could not be read (truncated?)");
      res.set_header("Connection", "close");
      return false;
    }
    return true;
  }

  // --- routes ---------------------------------------------------------------------------
  void PostSubmission(const httplib::Request& req, httplib::Response& res,
                      const httplib::ContentReader& reader) {
    std::optional<DbPool::Lease> db = Db(res);
    if (!db) return;
    // Authenticate before reading the body (an anonymous client gets 401 at once).
    bool bad_token = false;
    {
      Expected<std::optional<Caller>> early = Identify(req, **db, &bad_token);
      if (!early.ok() || bad_token || !early->has_value()) {
        (void)RequireCaller(req, res, **db, false);
        res.set_header("Connection", "close");
        return;
      }
    }
    UploadFields upload;
    if (!ReadUpload(req, res, reader, &upload)) return;
    std::optional<Caller> caller = RequireCaller(req, res, **db, true, upload.fields["csrf_token"]);
    if (!caller) return;
    if (!upload.saw_file || (req.is_multipart_form_data() && upload.file.empty())) {
      SendError(res, 400, "missing_file",
                "no file: send the pose file as multipart field `file` or as the raw body");
      return;
    }
    const std::string split = upload.fields["split"].empty() ? "val" : upload.fields["split"];
    if (split != "val" && split != "test") {
      SendError(res, 400, "bad_split", "`split` must be `val` or `test`, not '" + split + "'");
      return;
    }
    const std::string method = upload.fields["method"];
    std::optional<std::string> problem = CheckMethodName(method);
    if (!problem) problem = CheckDescription(upload.fields["description"]);
    if (!problem) problem = CheckUrl("paper_url", upload.fields["paper_url"]);
    if (!problem) problem = CheckUrl("code_url", upload.fields["code_url"]);
    bool is_public = false;
    if (!problem && !ParseBool(upload.fields["public"], &is_public)) {
      problem = "`public` must be true or false";
    }
    if (problem) {
      SendError(res, 400, "bad_field", *problem);
      return;
    }
    const auto started = std::chrono::steady_clock::now();
    DecodedUpload decoded = DecodeUpload(upload.file, options.max_decompressed_bytes);
    upload.file.clear();
    upload.file.shrink_to_fit();
    if (decoded.failure == DecodeFailure::kTooLarge) {
      SendError(res, 413, "decompressed_too_large", decoded.message);
      return;
    }
    if (decoded.failure == DecodeFailure::kCorrupt) {
      uploads_rejected.fetch_add(1);
      SendError(res, 422, "bad_gzip", upload.file_name + ": " + decoded.message);
      return;
    }
    const Split which = split == "test" ? Split::kTest : Split::kVal;
    const PoseFile parsed = ParsePoseFile(decoded.text, upload.file_name);
    ValidationOptions validation_options;
    validation_options.benchmark = &dataset->benchmark();
    // The hint compares against ground truth: only the public val poses, never test.
    const ValidationReport report = ValidatePoseFile(
        parsed, which, which == Split::kTest ? test_frames : val_frames,
        which == Split::kVal && !val_ground_truth.empty() ? &val_ground_truth : nullptr,
        validation_options);
    upload_validate_us_total.fetch_add(std::chrono::duration_cast<std::chrono::microseconds>(
                                           std::chrono::steady_clock::now() - started)
                                           .count());
    Json report_json = ValidationReportToJson(report);
    const std::string report_text = FormatValidationText(report);
    if (!report.usable) {
      uploads_rejected.fetch_add(1);
      SendError(res, 422, "validation_failed",
                upload.file_name + " cannot be scored: " + std::to_string(report.errors) +
                    " error(s); see `validation` (nothing was stored, your quota is unchanged)",
                Json{{"validation", report_json}, {"validation_text", report_text}});
      return;
    }
    Expected<std::string> digest = store->Put(decoded.text);
    if (!digest.ok()) {
      SendError(res, 503, "store_unavailable", "cannot store the upload: " + digest.message());
      return;
    }
    NewSubmission submission;
    submission.user_id = caller->user.id;
    submission.split = split;
    submission.method = method;
    submission.description = upload.fields["description"];
    submission.paper_url = upload.fields["paper_url"];
    submission.code_url = upload.fields["code_url"];
    submission.is_public = is_public;
    submission.content_sha256 = *digest;
    submission.file_name = upload.file_name;
    submission.validation_json = report_json.dump();
    Expected<EnqueueOutcome> outcome =
        EnqueueSubmission(**db, submission, NowSeconds(), options.limits);
    if (!outcome.ok()) {
      SendError(res, 503, "database_unavailable", outcome.message());
      return;
    }
    if (!outcome->id) {
      res.set_header("Retry-After", std::to_string(outcome->retry_after_s));
      SendError(res, 429,
                outcome->refusal == EnqueueOutcome::Refusal::kDailyQuota ? "daily_quota_exceeded"
                                                                         : "too_many_active_jobs",
                outcome->message,
                Json{{"validation", report_json}, {"retry_after_s", outcome->retry_after_s}});
      return;
    }
    uploads_accepted.fetch_add(1);
    res.set_header("Location", "/api/v1/submissions/" + std::to_string(*outcome->id));
    SendJson(res, 202,
             {{"id", *outcome->id},
              {"status", "queued"},
              {"url", "/api/v1/submissions/" + std::to_string(*outcome->id)},
              {"validation", report_json},
              {"validation_text", report_text}});
  }

  // The submission if the caller may read it: the owner always, others only public finished
  // ones. Answers 404 otherwise (existence is not revealed).
  std::optional<SubmissionRow> Readable(const httplib::Request& req, httplib::Response& res,
                                        sqlite::Database& db, bool* is_owner) {
    const std::optional<std::int64_t> id = ParseId(req.matches[1]);
    bool bad_token = false;
    Expected<std::optional<Caller>> caller = Identify(req, db, &bad_token);
    if (!caller.ok()) {
      SendError(res, 503, "database_unavailable", caller.message());
      return std::nullopt;
    }
    if (bad_token) {
      SendError(res, 401, "invalid_token", "the API token is not valid");
      return std::nullopt;
    }
    Expected<std::optional<SubmissionRow>> row =
        id ? LoadSubmission(db, *id) : Expected<std::optional<SubmissionRow>>(std::nullopt);
    if (!row.ok()) {
      SendError(res, 503, "database_unavailable", row.message());
      return std::nullopt;
    }
    *is_owner = row->has_value() && caller->has_value() && (*caller)->user.id == (*row)->user_id;
    if (!row->has_value() || (!*is_owner && !((*row)->is_public && (*row)->status == "finished"))) {
      SendError(res, 404, "not_found",
                "no submission " + std::string(req.matches[1]) +
                    " that you may see (private submissions are visible "
                    "to their owner only)");
      return std::nullopt;
    }
    return std::move(**row);
  }

  void GetSubmission(const httplib::Request& req, httplib::Response& res) {
    std::optional<DbPool::Lease> db = Db(res);
    if (!db) return;
    bool is_owner = false;
    std::optional<SubmissionRow> row = Readable(req, res, **db, &is_owner);
    if (!row) return;
    Json body = SubmissionToJson(*row, /*detail=*/true);
    body["owner"] = is_owner;
    if (!is_owner) {
      body.erase("validation");
      body.erase("content_sha256");
    }
    SendJson(res, 200, body);
  }

  void GetErrors(const httplib::Request& req, httplib::Response& res) {
    std::optional<DbPool::Lease> db = Db(res);
    if (!db) return;
    bool is_owner = false;
    std::optional<SubmissionRow> row = Readable(req, res, **db, &is_owner);
    if (!row) return;
    if (row->split != "val") {
      SendError(res, 403, "test_errors_hidden",
                "per-frame errors of test submissions are never published (the test ground "
                "truth stays hidden); the summary, per-scene and per-filter results are in "
                "GET /api/v1/submissions/" +
                    std::to_string(row->id));
      return;
    }
    if (row->status != "finished") {
      SendError(res, 409, "not_finished",
                "submission " + std::to_string(row->id) + " is " + row->status +
                    "; per-frame errors exist once it is finished");
      return;
    }
    Expected<std::optional<std::string>> text = LoadErrorsText(**db, row->id);
    if (!text.ok()) {
      SendError(res, 503, "database_unavailable", text.message());
      return;
    }
    const std::string errors = text->value_or("");
    if (req.get_param_value("format") == "txt") {
      res.set_content(errors, "text/plain; charset=utf-8");
      return;
    }
    Json frames = Json::array();
    std::istringstream lines(errors);
    std::string frame;
    double dt = 0, dr = 0, dcre = 0;
    while (lines >> frame >> dt >> dr >> dcre) {
      frames.push_back({{"frame", frame}, {"dt_m", dt}, {"dr_deg", dr}, {"dcre", dcre}});
    }
    SendJson(res, 200, {{"id", row->id}, {"split", "val"}, {"errors", frames}});
  }

  void GetLeaderboard(const httplib::Request& req, httplib::Response& res) {
    const std::string split = req.has_param("split") ? req.get_param_value("split") : "test";
    if (split != "val" && split != "test") {
      SendError(res, 400, "bad_split", "`split` must be `val` or `test`, not '" + split + "'");
      return;
    }
    const std::string sort_key =
        req.has_param("sort") ? req.get_param_value("sort") : "e_a_0.05m_5deg";
    const LeaderboardMetric* sort = FindLeaderboardMetric(sort_key);
    if (sort == nullptr) {
      std::string known;
      for (const LeaderboardMetric& metric : LeaderboardMetrics()) {
        known.append(known.empty() ? "" : ", ").append(metric.key);
      }
      SendError(res, 400, "bad_sort",
                "unknown sort metric '" + sort_key + "'; use one of " + known);
      return;
    }
    const std::string key = split + "|" + sort_key;
    const auto now = std::chrono::steady_clock::now();
    std::uint64_t generation = 0;
    bool owner = false;  // this request builds the cached answer
    {
      std::unique_lock<std::mutex> lock(cache_mutex);
      CachedBoard* entry = &cache[key];
      if (entry->body.empty() && entry->refreshing) {
        cache_built.wait_for(lock, std::chrono::seconds(5), [&] {
          auto found = cache.find(key);
          return found == cache.end() || !found->second.refreshing;
        });
        entry = &cache[key];
      }
      if (!entry->body.empty() &&
          (entry->refreshing || now - entry->built < std::chrono::seconds(1))) {
        SendBoard(req, res, entry->body, entry->gzip_body);
        return;
      }
      if (!entry->refreshing) entry->refreshing = owner = true;
      generation = cache_generation;
    }
    std::optional<DbPool::Lease> db = Db(res);
    Expected<Json> board =
        db ? BuildLeaderboard(**db, split, *sort) : Expected<Json>(Error{"no database"});
    std::string body = board.ok() ? board->dump() : std::string();
    const std::string gzip_body = board.ok() ? Gzip(body) : std::string();
    if (owner) {
      std::lock_guard<std::mutex> lock(cache_mutex);
      if (generation == cache_generation) {
        CachedBoard& entry = cache[key];
        entry.refreshing = false;
        if (board.ok()) {
          entry.built = now;
          entry.body = body;
          entry.gzip_body = gzip_body;
        }
      }
      cache_built.notify_all();
    }
    if (!db) return;  // Db() answered 503
    if (!board.ok()) {
      SendError(res, 503, "database_unavailable", board.message());
      return;
    }
    SendBoard(req, res, body, gzip_body);
  }

  static void SendBoard(const httplib::Request& req, httplib::Response& res,
                        const std::string& body, const std::string& gzip_body) {
    res.set_header("Vary", "Accept-Encoding");
    if (!gzip_body.empty() && AcceptsGzip(req)) {
      res.set_header("Content-Encoding", "gzip");
      res.set_content(gzip_body, kJsonType);
    } else {
      res.set_content(body, kJsonType);
    }
  }

  void ListMine(const httplib::Request& req, httplib::Response& res) {
    std::optional<DbPool::Lease> db = Db(res);
    if (!db) return;
    std::optional<Caller> caller = RequireCaller(req, res, **db, false);
    if (!caller) return;
    Expected<std::vector<SubmissionRow>> rows = ListUserSubmissions(**db, caller->user.id);
    if (!rows.ok()) {
      SendError(res, 503, "database_unavailable", rows.message());
      return;
    }
    Json list = Json::array();
    for (const SubmissionRow& row : *rows) list.push_back(SubmissionToJson(row, false));
    SendJson(res, 200, {{"user", caller->user.name}, {"submissions", list}});
  }

  // PATCH and DELETE: the owner only.
  std::optional<SubmissionRow> Owned(const httplib::Request& req, httplib::Response& res,
                                     sqlite::Database& db, const Caller& caller) {
    const std::optional<std::int64_t> id = ParseId(req.matches[1]);
    Expected<std::optional<SubmissionRow>> row =
        id ? LoadSubmission(db, *id) : Expected<std::optional<SubmissionRow>>(std::nullopt);
    if (!row.ok()) {
      SendError(res, 503, "database_unavailable", row.message());
      return std::nullopt;
    }
    if (!row->has_value() || (*row)->user_id != caller.user.id) {
      SendError(res, 404, "not_found",
                "no submission " + std::string(req.matches[1]) + " of yours");
      return std::nullopt;
    }
    return std::move(**row);
  }

  void PatchSubmission(const httplib::Request& req, httplib::Response& res) {
    std::optional<DbPool::Lease> db = Db(res);
    if (!db) return;
    std::optional<Caller> caller = RequireCaller(req, res, **db, true);
    if (!caller) return;
    std::optional<SubmissionRow> row = Owned(req, res, **db, *caller);
    if (!row) return;
    if (req.get_header_value("Content-Type").rfind("application/json", 0) != 0) {
      SendError(res, 415, "unsupported_media_type", "send the changes as application/json");
      return;
    }
    Json body = Json::parse(req.body, nullptr, false);
    if (body.is_discarded() || !body.is_object()) {
      SendError(res, 400, "bad_json", "the body is not a JSON object");
      return;
    }
    MetadataPatch patch;
    for (const auto& [key, value] : body.items()) {
      std::optional<std::string> problem;
      if (key == "public") {
        if (!value.is_boolean()) {
          problem = "`public` must be true or false";
        } else {
          patch.is_public = value.get<bool>();
        }
      } else if (key == "method" || key == "description" || key == "paper_url" ||
                 key == "code_url") {
        if (!value.is_string()) {
          problem = "`" + key + "` must be a string";
        } else {
          const std::string text = value.get<std::string>();
          if (key == "method") {
            problem = CheckMethodName(text);
            patch.method = text;
          } else if (key == "description") {
            problem = CheckDescription(text);
            patch.description = text;
          } else {
            problem = CheckUrl(key, text);
            (key == "paper_url" ? patch.paper_url : patch.code_url) = text;
          }
        }
      } else {
        problem = "unknown field `" + key +
                  "`; editable: method, description, paper_url, code_url, public";
      }
      if (problem) {
        SendError(res, 400, "bad_field", *problem);
        return;
      }
    }
    Status updated = UpdateSubmissionMetadata(**db, row->id, patch);
    if (!updated.ok()) {
      SendError(res, 503, "database_unavailable", updated.message());
      return;
    }
    InvalidateCache();
    Expected<std::optional<SubmissionRow>> fresh = LoadSubmission(**db, row->id);
    if (!fresh.ok() || !fresh->has_value()) {
      SendError(res, 503, "database_unavailable", "cannot reload the submission");
      return;
    }
    SendJson(res, 200, SubmissionToJson(**fresh, false));
  }

  void DeleteOwn(const httplib::Request& req, httplib::Response& res) {
    std::optional<DbPool::Lease> db = Db(res);
    if (!db) return;
    std::optional<Caller> caller = RequireCaller(req, res, **db, true);
    if (!caller) return;
    std::optional<SubmissionRow> row = Owned(req, res, **db, *caller);
    if (!row) return;
    Status deleted = DeleteSubmission(**db, row->id, NowSeconds());
    if (!deleted.ok()) {
      SendError(res, 503, "database_unavailable", deleted.message());
      return;
    }
    InvalidateCache();
    res.status = 204;
  }

  void SessionInfo(const httplib::Request& req, httplib::Response& res) {
    std::optional<DbPool::Lease> db = Db(res);
    if (!db) return;
    bool bad_token = false;
    Expected<std::optional<Caller>> caller = Identify(req, **db, &bad_token);
    if (!caller.ok()) {
      SendError(res, 503, "database_unavailable", caller.message());
      return;
    }
    if (caller->has_value()) {
      SendJson(res, 200, {{"user", (*caller)->user.name}, {"csrf_token", (*caller)->csrf_token}});
      return;
    }
    // Anonymous: a pre-login CSRF token (double submit: cookie + form field).
    const auto cookies = ParseCookies(req);
    std::string token;
    const auto found = cookies.find(kAnonCsrfCookie);
    if (found != cookies.end() && found->second.size() == 64) {
      token = found->second;
    } else {
      token = RandomHexToken(32);
      res.set_header("Set-Cookie", std::string(kAnonCsrfCookie) + "=" + token + CookieFlags(3600));
    }
    SendJson(res, 200, {{"user", nullptr}, {"csrf_token", token}});
  }

  std::string CookieFlags(std::int64_t max_age_s) const {
    return "; Path=/; HttpOnly; SameSite=Strict; Max-Age=" + std::to_string(max_age_s) +
           (options.secure_cookies ? "; Secure" : "");
  }

  void Login(const httplib::Request& req, httplib::Response& res) {
    std::string name, password, csrf;
    if (req.get_header_value("Content-Type").rfind("application/json", 0) == 0) {
      Json body = Json::parse(req.body, nullptr, false);
      if (body.is_object()) {
        name = body.value("name", "");
        password = body.value("password", "");
        csrf = body.value("csrf_token", "");
      }
    } else {
      name = req.get_param_value("name");
      password = req.get_param_value("password");
      csrf = req.get_param_value("csrf_token");
    }
    if (csrf.empty()) csrf = req.get_header_value("X-CSRF-Token");
    const auto cookies = ParseCookies(req);
    const auto expected = cookies.find(kAnonCsrfCookie);
    if (expected == cookies.end() || !SecretsEqual(expected->second, csrf)) {
      SendError(res, 403, "csrf_failed",
                "missing or wrong CSRF token: reload the login page and try again");
      return;
    }
    const std::int64_t now = NowSeconds();
    const std::string name_key = "name:" + name;
    const std::string addr_key = "addr:" + req.remote_addr;
    const std::int64_t wait = std::max(login_limiter->BlockedFor(name_key, now),
                                       login_limiter->BlockedFor(addr_key, now));
    if (wait > 0) {
      res.set_header("Retry-After", std::to_string(wait));
      SendError(res, 429, "too_many_login_attempts",
                "too many failed sign-ins; try again in " + std::to_string(wait) + " s");
      return;
    }
    std::optional<DbPool::Lease> db = Db(res);
    if (!db) return;
    Expected<std::optional<User>> user = VerifyPassword(**db, name, password);
    if (!user.ok()) {
      SendError(res, 503, "database_unavailable", user.message());
      return;
    }
    if (!user->has_value()) {
      login_limiter->RecordFailure(name_key, now);
      login_limiter->RecordFailure(addr_key, now);
      SendError(res, 401, "bad_credentials", "wrong user name or password");
      return;
    }
    login_limiter->Clear(name_key);
    Expected<Session> session = CreateSession(**db, **user, now, options.session_lifetime_s);
    if (!session.ok()) {
      SendError(res, 503, "database_unavailable", session.message());
      return;
    }
    res.set_header("Set-Cookie", std::string(kSessionCookie) + "=" + session->cookie_value +
                                     CookieFlags(options.session_lifetime_s));
    SendJson(res, 200, {{"user", (*user)->name}, {"csrf_token", session->csrf_token}});
  }

  void Logout(const httplib::Request& req, httplib::Response& res) {
    std::optional<DbPool::Lease> db = Db(res);
    if (!db) return;
    std::optional<Caller> caller = RequireCaller(req, res, **db, true);
    if (!caller) return;
    const auto cookies = ParseCookies(req);
    const auto found = cookies.find(kSessionCookie);
    if (found != cookies.end()) (void)DeleteSession(**db, found->second);
    res.set_header("Set-Cookie", std::string(kSessionCookie) + "=" + CookieFlags(0));
    res.status = 204;
  }

  void Metrics(httplib::Response& res) {
    std::ostringstream out;
    out << "# HELP rio10_http_requests_total HTTP requests answered, by method and status.\n"
        << "# TYPE rio10_http_requests_total counter\n";
    {
      std::lock_guard<std::mutex> lock(metrics_mutex);
      for (const auto& [key, count] : requests) {
        out << "rio10_http_requests_total{method=\"" << key.first << "\",code=\"" << key.second
            << "\"} " << count << "\n";
      }
    }
    out << "# HELP rio10_uploads_total Uploads by outcome.\n# TYPE rio10_uploads_total counter\n"
        << "rio10_uploads_total{outcome=\"accepted\"} " << uploads_accepted.load() << "\n"
        << "rio10_uploads_total{outcome=\"rejected\"} " << uploads_rejected.load() << "\n"
        << "# HELP rio10_upload_validate_seconds_total Time spent decoding and validating "
           "uploads.\n# TYPE rio10_upload_validate_seconds_total counter\n"
        << "rio10_upload_validate_seconds_total " << upload_validate_us_total.load() / 1e6 << "\n";
    if (std::optional<DbPool::Lease> db = Db(res)) {
      Expected<std::vector<std::pair<std::string, std::int64_t>>> counts =
          CountSubmissionsByStatus(**db);
      if (counts.ok()) {
        out << "# HELP rio10_submissions Submissions by status (all processes).\n"
            << "# TYPE rio10_submissions gauge\n";
        for (const auto& [status, count] : *counts) {
          out << "rio10_submissions{status=\"" << status << "\"} " << count << "\n";
        }
      }
    } else {
      return;
    }
    if (workers) {
      out << "# HELP rio10_scoring_workers_busy In-process scoring threads at work.\n"
          << "# TYPE rio10_scoring_workers_busy gauge\n"
          << "rio10_scoring_workers_busy " << workers->busy() << "\n"
          << "# HELP rio10_jobs_total Jobs finished by the in-process workers.\n"
          << "# TYPE rio10_jobs_total counter\n"
          << "rio10_jobs_total{outcome=\"finished\"} " << workers->jobs_finished() << "\n"
          << "rio10_jobs_total{outcome=\"failed\"} " << workers->jobs_failed() << "\n";
    }
    res.status = 200;
    res.set_content(out.str(), "text/plain; version=0.0.4");
  }

  // --- pages ----------------------------------------------------------------------------
  // --web DIR is what `node web/build.mjs --outdir DIR` writes (the CMake build: build/web):
  // DIR/pages/NAME.html, served at /, /method/ID, /upload, /mine, /login, and the bundles
  // DIR/NAME.js and DIR/NAME.css, served at /static/NAME.js|css.
  void Page(const std::string& name, httplib::Response& res) {
    if (!options.web_dir) {
      SendError(res, 404, "no_pages",
                "this server runs without pages (--no-web, or no built pages next to the "
                "executable and no --web DIR): only the API is served (docs/WEB.md)");
      return;
    }
    const std::string html = ReadFileOrEmpty(*options.web_dir / "pages" / (name + ".html"));
    if (html.empty()) {
      SendError(res, 404, "not_found", "page " + name + " is not installed");
      return;
    }
    res.set_header("Content-Security-Policy", kPageCsp);
    res.set_header("Cache-Control", "no-cache");
    res.set_content(html, "text/html; charset=utf-8");
  }

  void Static(const httplib::Request& req, httplib::Response& res) {
    const std::string name = req.matches[1];
    const std::string ext = req.matches[2];
    if (!options.web_dir) {
      SendError(res, 404, "no_pages", "this server runs without pages (docs/WEB.md)");
      return;
    }
    const std::filesystem::path file = *options.web_dir / (name + "." + ext);
    if (!std::filesystem::is_regular_file(file)) {
      SendError(res, 404, "not_found",
                "no bundle " + name + "." + ext + " in --web " + options.web_dir->string() +
                    " (build it: cmake --build build, or npm run build in web/)");
      return;
    }
    const std::string bytes = ReadFileOrEmpty(file);
    res.set_header("Content-Security-Policy", kPageCsp);
    res.set_header("Cache-Control", "no-cache");
    if (ext != "js") {
      res.set_content(bytes, "text/css");
      return;
    }
    // A text/javascript answer would be brotli-compressed by httplib at quality 11 on every
    // request (~0.4 s for the 200 KB chart bundle): send a type it leaves alone, gzipped here.
    res.set_header("Vary", "Accept-Encoding");
    const std::string gzip = AcceptsGzip(req) ? GzippedBundleOf(file, bytes) : std::string();
    if (!gzip.empty()) res.set_header("Content-Encoding", "gzip");
    res.set_content(gzip.empty() ? bytes : gzip, "application/javascript; charset=utf-8");
  }

  std::string GzippedBundleOf(const std::filesystem::path& file, const std::string& bytes) {
    std::error_code ec;
    const std::filesystem::file_time_type written = std::filesystem::last_write_time(file, ec);
    if (ec) return {};
    std::lock_guard<std::mutex> lock(bundle_mutex);
    GzippedBundle& bundle = gzipped_bundles[file];
    if (bundle.gzip.empty() || bundle.written != written || bundle.size_bytes != bytes.size()) {
      bundle = {written, bytes.size(), Gzip(bytes)};
    }
    return bundle.gzip;
  }

  void Routes() {
    http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      return PreRouting(req, res);
    });
    http.set_post_routing_handler([](const httplib::Request&, httplib::Response& res) {
      res.set_header("X-Content-Type-Options", "nosniff");
      res.set_header("Referrer-Policy", "no-referrer");
    });
    http.set_error_handler(httplib::Server::HandlerWithResponse(
        [](const httplib::Request& req, httplib::Response& res) {
          if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
          if (res.status == 404) {
            SendError(res, 404, "not_found", "no route " + req.method + " " + req.path);
          } else if (res.status == 413) {
            SendError(res, 413, "payload_too_large", "the request body is too large");
          } else {
            SendError(res, res.status, "http_error", "HTTP " + std::to_string(res.status));
          }
          return httplib::Server::HandlerResponse::Handled;
        }));
    http.set_exception_handler(
        [this](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
          std::string what = "unknown";
          try {
            if (ep) std::rethrow_exception(ep);
          } catch (const std::exception& e) {
            what = e.what();
          } catch (...) {
          }
          if (!options.quiet)
            std::fprintf(stderr, "%s %s: %s\n", req.method.c_str(), req.path.c_str(), what.c_str());
          SendError(res, 500, "internal_error", "the server failed on this request");
        });
    http.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
      std::lock_guard<std::mutex> lock(metrics_mutex);
      ++requests[{req.method, res.status}];
    });

    http.Post("/api/v1/submissions",
              [this](const httplib::Request& req, httplib::Response& res,
                     const httplib::ContentReader& reader) { PostSubmission(req, res, reader); });
    http.Get("/api/v1/submissions",
             [this](const httplib::Request& req, httplib::Response& res) { ListMine(req, res); });
    http.Get(
        R"(/api/v1/submissions/([^/]+))",
        [this](const httplib::Request& req, httplib::Response& res) { GetSubmission(req, res); });
    http.Get(R"(/api/v1/submissions/([^/]+)/errors)",
             [this](const httplib::Request& req, httplib::Response& res) { GetErrors(req, res); });
    http.Patch(
        R"(/api/v1/submissions/([^/]+))",
        [this](const httplib::Request& req, httplib::Response& res) { PatchSubmission(req, res); });
    http.Delete(
        R"(/api/v1/submissions/([^/]+))",
        [this](const httplib::Request& req, httplib::Response& res) { DeleteOwn(req, res); });
    http.Get("/api/v1/leaderboard", [this](const httplib::Request& req, httplib::Response& res) {
      GetLeaderboard(req, res);
    });
    http.Get("/api/v1/session", [this](const httplib::Request& req, httplib::Response& res) {
      SessionInfo(req, res);
    });
    http.Post("/api/v1/login",
              [this](const httplib::Request& req, httplib::Response& res) { Login(req, res); });
    http.Post("/api/v1/logout",
              [this](const httplib::Request& req, httplib::Response& res) { Logout(req, res); });
    http.Get("/healthz", [this](const httplib::Request&, httplib::Response& res) {
      std::optional<DbPool::Lease> db = Db(res);
      if (!db) return;
      Expected<int> version = ReadSchemaVersion(**db);
      if (!version.ok()) {
        SendError(res, 503, "database_unavailable", version.message());
        return;
      }
      SendJson(res, 200, {{"status", "ok"}, {"schema_version", *version}});
    });
    http.Get("/metrics", [this](const httplib::Request&, httplib::Response& res) { Metrics(res); });
    http.Get("/",
             [this](const httplib::Request&, httplib::Response& res) { Page("leaderboard", res); });
    http.Get(R"(/method/(\d+))",
             [this](const httplib::Request&, httplib::Response& res) { Page("method", res); });
    for (const char* page : {"upload", "mine", "login"}) {
      http.Get(std::string("/") + page,
               [this, page](const httplib::Request&, httplib::Response& res) { Page(page, res); });
    }
    http.Get(R"(/static/([a-z][a-z0-9_-]{0,40})\.(js|css))",
             [this](const httplib::Request& req, httplib::Response& res) { Static(req, res); });
  }
};

Expected<std::unique_ptr<LeaderboardServer>> LeaderboardServer::Start(const ServerOptions& options,
                                                                      Scorer scorer) {
  std::unique_ptr<LeaderboardServer> server(new LeaderboardServer());
  server->impl_ = std::make_unique<Impl>();
  Impl& impl = *server->impl_;
  impl.options = options;
  impl.scorer = scorer;
  impl.login_limiter =
      std::make_unique<LoginLimiter>(options.login_failures_per_window, options.login_window_s);
  {
    Expected<sqlite::Database> db = OpenLeaderboardDatabase(options.db_path);
    if (!db.ok()) return db.error();
  }
  impl.db_pool = std::make_unique<DbPool>(options.db_path);
  Expected<UploadStore> store = UploadStore::Open(options.store_dir);
  if (!store.ok()) return store.error();
  impl.store.emplace(std::move(*store));
  Expected<Dataset> dataset = Dataset::Open(options.data_root);
  if (!dataset.ok()) return dataset.error();
  impl.dataset.emplace(std::move(*dataset));
  Expected<std::vector<FrameId>> val = impl.dataset->ListFrames(Split::kVal);
  if (!val.ok()) return Error{"--data " + options.data_root.string() + ": " + val.message()};
  impl.val_frames = std::move(*val);
  Expected<std::vector<FrameId>> test = impl.dataset->ListFrames(Split::kTest);
  if (!test.ok()) return Error{"--data " + options.data_root.string() + ": " + test.message()};
  impl.test_frames = std::move(*test);
  if (!std::filesystem::is_regular_file(options.hidden_gt_dir / "test_gt.txt")) {
    return Error{"--hidden-gt " + options.hidden_gt_dir.string() +
                 ": no test_gt.txt (the hidden test ground truth, pose-file format)"};
  }
  // Val ground truth for the inverted-poses hint: val_gt.txt, else the public pose.txt files.
  if (std::filesystem::is_regular_file(options.hidden_gt_dir / "val_gt.txt")) {
    Expected<PoseFile> gt = ReadPoseFile(options.hidden_gt_dir / "val_gt.txt");
    if (gt.ok()) impl.val_ground_truth = gt->records;
  } else {
    for (const FrameId& frame : impl.val_frames) {
      Expected<Pose> pose = ReadPoseMatrixFile(impl.dataset->PosePath(frame));
      if (!pose.ok()) continue;
      PoseRecord record;
      record.frame = frame;
      record.world_from_cam = *pose;
      impl.val_ground_truth.push_back(record);
    }
  }
  impl.http.new_task_queue = [threads = options.http_threads] {
    return new httplib::ThreadPool(static_cast<std::size_t>(threads));
  };
  impl.http.set_read_timeout(options.read_timeout_s, 0);
  impl.http.set_write_timeout(options.write_timeout_s, 0);
  impl.http.set_keep_alive_max_count(static_cast<std::size_t>(options.keep_alive_max_count));
  // httplib writes the status line and headers, then the body: without TCP_NODELAY the body
  // waits for the client's delayed ACK (~40 ms per answer on a keep-alive connection).
  impl.http.set_tcp_nodelay(true);
  impl.http.set_payload_max_length(options.max_upload_bytes);
  impl.Routes();
  if (options.port == 0) {
    impl.bound_port = impl.http.bind_to_any_port(options.host);
    if (impl.bound_port <= 0) return Error{"cannot bind to " + options.host + " (any port)"};
  } else {
    if (!impl.http.bind_to_port(options.host, options.port)) {
      return Error{"cannot listen on " + options.host + ":" + std::to_string(options.port) +
                   " (in use? try --port 0 for any free port)"};
    }
    impl.bound_port = options.port;
  }
  if (options.scoring_workers > 0) {
    WorkerPoolOptions pool;
    pool.db_path = options.db_path;
    pool.store_dir = options.store_dir;
    pool.threads = options.scoring_workers;
    pool.queue = options.queue;
    pool.role = "serve";
    pool.debug_score_delay_ms = options.debug_score_delay_ms;
    pool.quiet = options.quiet;
    Expected<std::unique_ptr<WorkerPool>> workers = WorkerPool::Start(pool, std::move(scorer));
    if (!workers.ok()) return workers.error();
    impl.workers = std::move(*workers);
  }
  return server;
}

LeaderboardServer::~LeaderboardServer() {
  if (!impl_) return;
  Stop();
  if (impl_->workers) impl_->workers->Stop();
}

int LeaderboardServer::port() const { return impl_->bound_port; }

void LeaderboardServer::Run() { impl_->http.listen_after_bind(); }

void LeaderboardServer::Stop() { impl_->http.stop(); }

}  // namespace rio10
