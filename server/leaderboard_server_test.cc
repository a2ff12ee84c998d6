// The HTTP API over a real socket on 127.0.0.1 (ephemeral port), with a stand-in Scorer (the
// real one is exercised by server/scoring_test.cc and server/crash_recovery_test.cc):
// uploads, statuses, leaderboard, every 4xx path with its JSON error, auth, sessions and CSRF,
// the daily quota, body limits.
#include "server/leaderboard_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "eval/formats/pose_file.h"
#include "metrics/base/gzip.h"
#include "server/accounts.h"
#include "submissions/leaderboard_db.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_world.h"

#include "server/http.h"

namespace rio10 {
namespace {

using Json = nlohmann::json;
using ::testing::HasSubstr;

// Scores a file by its first line `# score X`: e_a = X, median_dt_m = 1 - X.
Expected<JobResult> FakeScorer(const ClaimedJob& job, const std::string& contents) {
  double score = 0;
  if (std::sscanf(contents.c_str(), "# score %lf", &score) != 1) {
    return Error{"fake scorer: no '# score' line in " + job.file_name};
  }
  Json summary = {{"metrics",
                   {{"e_a_0.05m_5deg", score},
                    {"median_dt_m", 1 - score},
                    {"median_dr_deg", 2.0},
                    {"e_f_0.05", score},
                    {"e_f_0.15", score},
                    {"na", 0.0},
                    {"outlier_a_0.5m_25deg", 0.0},
                    {"outlier_f_0.5", 0.0}}},
                  {"per_scene", Json::array({{{"scene", 1}, {"e_a_0.05m_5deg", score}}})},
                  {"filters", Json::object()}};
  JobResult result;
  result.summary_json = summary.dump();
  result.summary_text = "fake table\n";
  if (job.split == "val") result.errors_text = "seq01_02/frame-000000 0.01 0.5 0.02\n";
  return result;
}

// A connected socket to the server, or -1.
int ConnectLoopback(int port, int receive_timeout_s) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    close(fd);
    return -1;
  }
  timeval timeout{receive_timeout_s, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  return fd;
}

// True once `answer` holds a status line, headers and the body its Content-Length declares.
bool HasWholeAnswer(const std::string& answer) {
  const std::size_t blank = answer.find("\r\n\r\n");
  if (blank == std::string::npos) return false;
  const std::size_t at = answer.find("Content-Length: ");
  return at != std::string::npos && at < blank &&
         answer.size() >= blank + 4 + std::stoul(answer.substr(at + 16));
}

// Sends raw bytes and returns the whole answer (for framings httplib's client will not make).
std::string RawRequest(int port, const std::string& bytes) {
  const int fd = ConnectLoopback(port, 5);
  if (fd < 0) return "";
  (void)send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
  std::string answer;
  char buffer[4096];
  while (!HasWholeAnswer(answer)) {  // the server may keep the connection open
    const ssize_t n = recv(fd, buffer, sizeof(buffer), 0);
    if (n <= 0) break;
    answer.append(buffer, static_cast<std::size_t>(n));
  }
  close(fd);
  return answer;
}

// What the server sent on one connection until it closed it (or stayed silent for 3 s).
struct RawAnswer {
  std::string bytes;
  bool closed = false;  // the server ended the connection (EOF or reset), no timeout
};

// Sends `first`; with `then`, waits for the first answer and sends `then` on the same
// connection. Reads everything until the server closes the connection.
RawAnswer RawExchange(int port, const std::string& first, const std::string& then = "") {
  RawAnswer answer;
  const int fd = ConnectLoopback(port, 3);  // below the 5 s keep-alive: silence is "kept open"
  if (fd < 0) return answer;
  (void)send(fd, first.data(), first.size(), MSG_NOSIGNAL);
  bool sent_then = then.empty();
  char buffer[4096];
  while (true) {
    if (!sent_then && HasWholeAnswer(answer.bytes)) {
      (void)send(fd, then.data(), then.size(), MSG_NOSIGNAL);
      sent_then = true;
    }
    const ssize_t n = recv(fd, buffer, sizeof(buffer), 0);
    if (n > 0) {
      answer.bytes.append(buffer, static_cast<std::size_t>(n));
      continue;
    }
    answer.closed = n == 0 || errno == ECONNRESET || errno == EPIPE;
    break;
  }
  close(fd);
  return answer;
}

class ServerTest : public testing::BackendTest {
 protected:
  // `adjust` changes the options before the start; without `run` the socket listens but
  // nothing accepts until RunServer().
  void StartServer(int scoring_workers, SubmissionLimits limits = {3, 10},
                   const std::function<void(ServerOptions&)>& adjust = nullptr, bool run = true) {
    world_ = testing::WriteTestWorld(dir_.path());
    ServerOptions options;
    options.data_root = world_.data;
    options.hidden_gt_dir = world_.hidden;
    options.db_path = database_;
    options.store_dir = dir_ / "store";
    options.port = 0;
    options.http_threads = 8;
    options.scoring_workers = scoring_workers;
    options.limits = limits;
    options.max_upload_bytes = 200'000;
    options.max_decompressed_bytes = 1'000'000;
    options.login.max_failures = 3;
    options.quiet = true;
    if (adjust) adjust(options);
    {
      Expected<sql::Database> db = OpenLeaderboardDatabase(options.db_path);
      ASSERT_TRUE(db.ok()) << db.message();
      ann_ = AddUser(*db, "ann", 0)->token;
      ben_ = AddUser(*db, "ben", 0)->token;
      ASSERT_TRUE(SetPassword(*db, "ann", "correct horse").ok());
    }
    Expected<std::unique_ptr<LeaderboardServer>> server =
        LeaderboardServer::Start(options, FakeScorer);
    ASSERT_TRUE(server.ok()) << server.message();
    server_ = std::move(*server);
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
    client_->set_read_timeout(10, 0);
    if (run) RunServer();
  }
  void RunServer() {
    thread_ = std::thread([this] { server_->Run(); });
    for (int i = 0; i < 100 && !client_->Get("/healthz"); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  // The pre-login CSRF cookie ("rio10_csrf=...") and its token.
  std::pair<std::string, std::string> PreLoginCsrf() {
    auto session = client_->Get("/api/v1/session");
    if (!session) return {};
    const std::string set_cookie = session->get_header_value("Set-Cookie");
    return {set_cookie.substr(0, set_cookie.find(';')),
            Json::parse(session->body)["csrf_token"].get<std::string>()};
  }
  void TearDown() override {
    if (server_) server_->Stop();
    if (thread_.joinable()) thread_.join();
    server_.reset();
  }
  httplib::Headers Bearer(const std::string& token) {
    return {{"Authorization", "Bearer " + token}};
  }
  httplib::Result Upload(const std::string& token, const std::string& file,
                         const std::string& split, const std::string& method, bool is_public = true,
                         const std::string& extra_name = "", const std::string& extra_value = "") {
    httplib::MultipartFormDataItems items = {
        {"file", file, "pred.txt", "text/plain"},
        {"method", method, "", ""},
        {"split", split, "", ""},
        {"public", is_public ? "true" : "false", "", ""},
    };
    if (!extra_name.empty()) items.push_back({extra_name, extra_value, "", ""});
    return client_->Post("/api/v1/submissions", Bearer(token), items);
  }
  std::string ValFile(double score) {
    return "# score " + std::to_string(score) + "\n" + testing::ValPrediction(world_, 0.0);
  }
  std::string TestFile(double score) {
    return "# score " + std::to_string(score) + "\n" + testing::TestPrediction(world_);
  }
  Json WaitFinished(std::int64_t id, const std::string& token) {
    Json body;
    for (int i = 0; i < 200; ++i) {
      auto res = client_->Get("/api/v1/submissions/" + std::to_string(id), Bearer(token));
      if (!res) continue;
      body = Json::parse(res->body);
      if (body["status"] == "finished" || body["status"] == "failed") return body;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return body;
  }
  static void ExpectError(const httplib::Result& res, int status, const std::string& code) {
    ASSERT_TRUE(res) << "no answer";
    EXPECT_EQ(res->status, status) << res->body;
    Json body = Json::parse(res->body, nullptr, false);
    ASSERT_TRUE(body.is_object()) << res->body;
    EXPECT_EQ(body["error"]["code"], code) << res->body;
    EXPECT_TRUE(body["error"]["message"].is_string() &&
                !body["error"]["message"].get<std::string>().empty());
    EXPECT_EQ(res->get_header_value("Content-Type"), "application/json");
  }

  testing::TestWorld world_;
  std::string ann_, ben_;
  std::unique_ptr<LeaderboardServer> server_;
  std::thread thread_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_P(ServerTest, UploadIsQueuedScoredAndRanked) {
  StartServer(1);
  auto res = Upload(ann_, ValFile(0.4), "val", "Method A");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 202) << res->body;
  const Json accepted = Json::parse(res->body);
  const std::int64_t a = accepted["id"];
  EXPECT_EQ(accepted["status"], "queued");
  EXPECT_TRUE(accepted["validation"]["usable"].get<bool>());
  Json done = WaitFinished(a, ann_);
  ASSERT_EQ(done["status"], "finished") << done.dump();
  EXPECT_DOUBLE_EQ(done["metrics"]["e_a_0.05m_5deg"].get<double>(), 0.4);
  EXPECT_EQ(done["per_scene"][0]["scene"], 1);
  // A better run of the same method replaces it; ben's entry ranks by the metric.
  const std::int64_t b = Json::parse(Upload(ann_, ValFile(0.7), "val", "Method A")->body)["id"];
  const std::int64_t c = Json::parse(Upload(ben_, ValFile(0.5), "val", "Method B")->body)["id"];
  const std::int64_t hidden =
      Json::parse(Upload(ben_, ValFile(0.9), "val", "Private", false)->body)["id"];
  for (std::int64_t id : {b, hidden}) WaitFinished(id, id == b ? ann_ : ben_);
  WaitFinished(c, ben_);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // leaderboard cache
  auto board = client_->Get("/api/v1/leaderboard?split=val");
  ASSERT_TRUE(board);
  ASSERT_EQ(board->status, 200);
  const Json entries = Json::parse(board->body)["entries"];
  ASSERT_EQ(entries.size(), 2u) << board->body;
  EXPECT_EQ(entries[0]["id"], b);
  EXPECT_EQ(entries[0]["rank"], 1);
  EXPECT_EQ(entries[1]["id"], c);
  // Sorted by a lower-is-better metric: median_dt = 1 - score, same order.
  const Json by_dt =
      Json::parse(client_->Get("/api/v1/leaderboard?split=val&sort=median_dt_m")->body);
  EXPECT_EQ(by_dt["entries"][0]["id"], b);
  EXPECT_TRUE(Json::parse(client_->Get("/api/v1/leaderboard?split=test")->body)["entries"].empty());
  // The owner sees their list; per-frame errors of val are available.
  const Json mine = Json::parse(client_->Get("/api/v1/submissions", Bearer(ann_))->body);
  EXPECT_EQ(mine["submissions"].size(), 2u);
  auto errors = client_->Get("/api/v1/submissions/" + std::to_string(a) + "/errors", Bearer(ann_));
  ASSERT_EQ(errors->status, 200);
  EXPECT_EQ(Json::parse(errors->body)["errors"][0]["frame"], "seq01_02/frame-000000");
}

TEST_P(ServerTest, ValidationFailureIs422WithTheLineLevelReportAndStoresNothing) {
  StartServer(0);
  const std::string bad =
      "seq01_02/frame-000000 1 0 0 0 0 0\nseq01_02/frame-000001 x 0 0 0 0 0 0\n";
  auto res = Upload(ann_, bad, "val", "M");
  ExpectError(res, 422, "validation_failed");
  const Json body = Json::parse(res->body);
  EXPECT_FALSE(body["validation"]["usable"].get<bool>());
  std::set<int> lines;
  for (const Json& problem : body["validation"]["problems"])
    lines.insert(problem["line"].get<int>());
  EXPECT_TRUE(lines.count(1) && lines.count(2)) << res->body;  // wrong column count, bad number
  EXPECT_NE(body["validation_text"].get<std::string>().find("pred.txt:2:"), std::string::npos);
  if (GetParam() == testing::DbBackend::kSqlite) {
    EXPECT_TRUE(std::filesystem::is_empty(dir_ / "store/objects"));
  } else {  // PostgreSQL keeps uploads in the database
    Expected<sql::Database> db = OpenLeaderboardDatabase(database_);
    ASSERT_TRUE(db.ok()) << db.message();
    EXPECT_EQ(*sql::QueryInt64(*db, "SELECT COUNT(*) FROM uploads"), 0);
  }
  // A file that matches no frame of the split is an error too (test frames sent as val).
  ExpectError(Upload(ann_, testing::TestPrediction(world_), "val", "M"), 422, "validation_failed");
}

TEST_P(ServerTest, EveryClientErrorHasAJsonBody) {
  StartServer(1);
  const std::string file = ValFile(0.5);
  // Auth.
  ExpectError(client_->Post("/api/v1/submissions", file, "text/plain"), 401, "unauthorized");
  ExpectError(Upload("rio10_" + std::string(64, '0'), file, "val", "M"), 401, "invalid_token");
  ExpectError(client_->Get("/api/v1/submissions", Bearer("nonsense")), 401, "invalid_token");
  // Fields.
  ExpectError(Upload(ann_, file, "train", "M"), 400, "bad_split");
  ExpectError(Upload(ann_, file, "val", ""), 400, "bad_field");
  ExpectError(Upload(ann_, file, "val", "M", true, "paper_url", "javascript:alert(1)"), 400,
              "bad_field");
  ExpectError(Upload(ann_, file, "val", "M", true, "public", "maybe"), 400, "bad_field");
  ExpectError(client_->Post("/api/v1/submissions", Bearer(ann_),
                            httplib::MultipartFormDataItems{{"method", "M", "", ""}}),
              400, "missing_file");
  // Gzip: corrupt and bomb.
  ExpectError(Upload(ann_, Gzip(file, 9).substr(0, 20), "val", "M"), 422, "bad_gzip");
  ExpectError(Upload(ann_, Gzip(std::string(5'000'000, '#'), 9), "val", "M"), 413,
              "decompressed_too_large");
  // Body size with a Content-Length and chunked without one.
  ExpectError(Upload(ann_, std::string(300'000, '#'), "val", "M"), 413, "payload_too_large");
  {
    std::size_t sent = 0;
    auto res = client_->Post(
        "/api/v1/submissions?method=M&split=val", Bearer(ann_),
        [&](std::size_t, httplib::DataSink& sink) {
          if (sent >= 400'000) {
            sink.done();
            return true;
          }
          const std::string chunk(10'000, '#');
          sent += chunk.size();
          return sink.write(chunk.data(), chunk.size());
        },
        "text/plain");
    ExpectError(res, 413, "payload_too_large");
  }
  const std::string chunked_patch =
      RawRequest(server_->port(),
                 "PATCH /api/v1/submissions/1 HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n"
                 "Authorization: Bearer " +
                     ann_ + "\r\n\r\n5\r\nhello\r\n0\r\n\r\n");
  EXPECT_NE(chunked_patch.find("HTTP/1.1 411"), std::string::npos) << chunked_patch;
  EXPECT_NE(chunked_patch.find("\"length_required\""), std::string::npos) << chunked_patch;
  // Submissions of others and missing ones.
  const std::int64_t mine = Json::parse(Upload(ann_, file, "val", "Mine", false)->body)["id"];
  WaitFinished(mine, ann_);
  const std::string path = "/api/v1/submissions/" + std::to_string(mine);
  ExpectError(client_->Get(path, Bearer(ben_)), 404, "not_found");
  ExpectError(client_->Get(path), 404, "not_found");
  ExpectError(client_->Get(path + "/errors", Bearer(ben_)), 404, "not_found");
  ExpectError(client_->Patch(path, Bearer(ben_), "{\"public\":true}", "application/json"), 404,
              "not_found");
  ExpectError(client_->Delete(path, Bearer(ben_)), 404, "not_found");
  ExpectError(client_->Get("/api/v1/submissions/999999", Bearer(ann_)), 404, "not_found");
  ExpectError(client_->Get("/api/v1/submissions/abc", Bearer(ann_)), 404, "not_found");
  // PATCH bodies.
  ExpectError(client_->Patch(path, Bearer(ann_), "public=1", "text/plain"), 415,
              "unsupported_media_type");
  ExpectError(client_->Patch(path, Bearer(ann_), "{nope", "application/json"), 400, "bad_json");
  ExpectError(client_->Patch(path, Bearer(ann_), "{\"split\":\"test\"}", "application/json"), 400,
              "bad_field");
  ExpectError(client_->Patch(path, Bearer(ann_), "{\"code_url\":\"ftp://x\"}", "application/json"),
              400, "bad_field");
  // Leaderboard parameters, unknown routes.
  ExpectError(client_->Get("/api/v1/leaderboard?split=train"), 400, "bad_split");
  ExpectError(client_->Get("/api/v1/leaderboard?split=val&sort=speed"), 400, "bad_sort");
  ExpectError(client_->Get("/api/v1/nothing"), 404, "not_found");
  // The owner may edit and delete; then it is gone for everyone.
  auto patched = client_->Patch(path, Bearer(ann_), "{\"public\":true,\"method\":\"Renamed\"}",
                                "application/json");
  ASSERT_EQ(patched->status, 200) << patched->body;
  EXPECT_EQ(Json::parse(patched->body)["method"], "Renamed");
  EXPECT_EQ(client_->Get(path, Bearer(ben_))->status, 200);  // public and finished now
  EXPECT_EQ(client_->Delete(path, Bearer(ann_))->status, 204);
  ExpectError(client_->Get(path, Bearer(ann_)), 404, "not_found");
}

TEST_P(ServerTest, TestPerFrameErrorsAreRefusedAndUnfinishedErrorsAre409) {
  StartServer(0);
  const std::int64_t test_id = Json::parse(Upload(ann_, TestFile(0.5), "test", "T")->body)["id"];
  ExpectError(
      client_->Get("/api/v1/submissions/" + std::to_string(test_id) + "/errors", Bearer(ann_)), 403,
      "test_errors_hidden");
  const std::int64_t val_id = Json::parse(Upload(ann_, ValFile(0.5), "val", "V")->body)["id"];
  ExpectError(
      client_->Get("/api/v1/submissions/" + std::to_string(val_id) + "/errors", Bearer(ann_)), 409,
      "not_finished");
  EXPECT_EQ(Json::parse(client_->Get("/api/v1/submissions/" + std::to_string(val_id), Bearer(ann_))
                            ->body)["status"],
            "queued");
}

TEST_P(ServerTest, DailyTestQuotaCountsAcceptedUploadsOnly) {
  StartServer(0, SubmissionLimits{3, 100});
  ExpectError(Upload(ann_, "garbage line\n", "test", "T"), 422, "validation_failed");
  for (int i = 0; i < 3; ++i) {
    auto res = Upload(ann_, TestFile(0.1 * i), "test", "T");
    ASSERT_EQ(res->status, 202) << res->body;
  }
  auto refused = Upload(ann_, TestFile(0.9), "test", "T");
  ExpectError(refused, 429, "daily_quota_exceeded");
  EXPECT_FALSE(refused->get_header_value("Retry-After").empty());
  EXPECT_EQ(Upload(ann_, ValFile(0.9), "val", "V")->status, 202);    // val is not limited
  EXPECT_EQ(Upload(ben_, TestFile(0.9), "test", "T")->status, 202);  // per user
}

TEST_P(ServerTest, ConcurrentJobsPerUserAreLimited) {
  StartServer(0, SubmissionLimits{100, 2});
  EXPECT_EQ(Upload(ann_, ValFile(0.1), "val", "V")->status, 202);
  EXPECT_EQ(Upload(ann_, ValFile(0.2), "val", "V")->status, 202);
  ExpectError(Upload(ann_, ValFile(0.3), "val", "V"), 429, "too_many_active_jobs");
}

TEST_P(ServerTest, RawBodyWithQueryParametersAndGzipIsAccepted) {
  StartServer(1);
  auto res = client_->Post("/api/v1/submissions?method=Raw&split=val&public=1", Bearer(ann_),
                           Gzip(ValFile(0.3), 9), "application/gzip");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 202) << res->body;
  EXPECT_EQ(WaitFinished(Json::parse(res->body)["id"], ann_)["status"], "finished");
}

TEST_P(ServerTest, SessionLoginNeedsCsrfAndIsRateLimited) {
  StartServer(0);
  // The pre-login CSRF token comes with its cookie.
  auto session = client_->Get("/api/v1/session");
  ASSERT_EQ(session->status, 200);
  const std::string csrf = Json::parse(session->body)["csrf_token"];
  const std::string set_cookie = session->get_header_value("Set-Cookie");
  EXPECT_NE(set_cookie.find("HttpOnly"), std::string::npos);
  EXPECT_NE(set_cookie.find("SameSite=Strict"), std::string::npos);
  const std::string anon_cookie = set_cookie.substr(0, set_cookie.find(';'));
  httplib::Headers with_cookie = {{"Cookie", anon_cookie}};
  ExpectError(client_->Post("/api/v1/login", with_cookie,
                            Json{{"name", "ann"}, {"password", "correct horse"}}.dump(),
                            "application/json"),
              403, "csrf_failed");
  auto login = [&](const std::string& password) {
    return client_->Post("/api/v1/login", with_cookie,
                         Json{{"name", "ann"}, {"password", password}, {"csrf_token", csrf}}.dump(),
                         "application/json");
  };
  auto ok = login("correct horse");
  ASSERT_EQ(ok->status, 200) << ok->body;
  const std::string session_cookie =
      ok->get_header_value("Set-Cookie").substr(0, ok->get_header_value("Set-Cookie").find(';'));
  const std::string session_csrf = Json::parse(ok->body)["csrf_token"];
  EXPECT_NE(ok->get_header_value("Set-Cookie").find("HttpOnly"), std::string::npos);
  // Reading with the cookie works; writing needs the session's CSRF token.
  httplib::Headers cookie = {{"Cookie", session_cookie}};
  EXPECT_EQ(client_->Get("/api/v1/submissions", cookie)->status, 200);
  httplib::MultipartFormDataItems items = {{"file", ValFile(0.5), "p.txt", "text/plain"},
                                           {"method", "Web", "", ""},
                                           {"split", "val", "", ""}};
  ExpectError(client_->Post("/api/v1/submissions", cookie, items), 403, "csrf_failed");
  items.push_back({"csrf_token", session_csrf, "", ""});
  EXPECT_EQ(client_->Post("/api/v1/submissions", cookie, items)->status, 202);
  // Wrong passwords: 401, then 429 after the limit (3 in this test).
  for (int i = 0; i < 3; ++i) ExpectError(login("wrong password"), 401, "bad_credentials");
  auto blocked = login("correct horse");
  ExpectError(blocked, 429, "too_many_login_attempts");
  EXPECT_FALSE(blocked->get_header_value("Retry-After").empty());
}

TEST_P(ServerTest, HealthAndPrometheusMetrics) {
  StartServer(0);
  auto health = client_->Get("/healthz");
  ASSERT_EQ(health->status, 200);
  EXPECT_EQ(Json::parse(health->body)["schema_version"], LatestLeaderboardSchemaVersion());
  EXPECT_EQ(Upload(ann_, ValFile(0.1), "val", "V")->status, 202);
  auto metrics = client_->Get("/metrics");
  ASSERT_EQ(metrics->status, 200);
  EXPECT_NE(metrics->body.find("# TYPE rio10_http_requests_total counter"), std::string::npos);
  EXPECT_NE(metrics->body.find("rio10_submissions{status=\"queued\"} 1"), std::string::npos)
      << metrics->body;
  EXPECT_NE(metrics->body.find("rio10_uploads_total{outcome=\"accepted\"} 1"), std::string::npos);
}

// docs/API.md: an Authorization header that is not a valid token gets 401 `invalid_token`,
// never anonymous treatment, on every route (the session route answered anonymously before,
// the board, the login, /healthz and the pages did until the check moved before routing) and
// with the same message. server/route_probe_test.cc sends it to every route of the probe.
TEST_P(ServerTest, ABadTokenIsRefusedAlikeOnEveryRoute) {
  StartServer(0);
  std::set<std::string> messages;
  const auto expect_refused = [&](const httplib::Result& res, const std::string& what) {
    SCOPED_TRACE(what);
    ExpectError(res, 401, "invalid_token");
    if (res) messages.insert(Json::parse(res->body)["error"]["message"].get<std::string>());
  };
  const std::vector<httplib::Headers> bad = {
      Bearer("rio10_" + std::string(64, '0')),
      {{"Authorization", "Basic YW5uOng="}},
      {{"Authorization", "Bearer"}},
      {{"Authorization", "Bearer " + ann_ + "x"}},
      {{"Authorization", "Bearer " + ann_}, {"Authorization", "Bearer " + ben_}}};
  for (const httplib::Headers& headers : bad) {
    for (const char* path : {"/api/v1/session", "/api/v1/submissions", "/api/v1/submissions/1",
                             "/api/v1/submissions/1/errors", "/api/v1/leaderboard", "/healthz",
                             "/metrics", "/", "/login", "/static/app.js", "/nothing"}) {
      expect_refused(client_->Get(path, headers), std::string("GET ") + path);
    }
    expect_refused(client_->Post("/api/v1/logout", headers, "", "text/plain"), "logout");
    expect_refused(client_->Post("/api/v1/login", headers, "{}", "application/json"), "login");
    expect_refused(Upload("", ValFile(0.5), "val", "M"), "upload with an empty token");
  }
  EXPECT_EQ(messages.size(), 1u) << "one message for one refusal";
  auto anonymous = client_->Get("/api/v1/session");
  ASSERT_TRUE(anonymous);
  EXPECT_EQ(anonymous->status, 200);
  // The scheme is case-insensitive (RFC 9110 11.1).
  auto lower = client_->Get("/api/v1/submissions", {{"Authorization", "bearer " + ann_}});
  ASSERT_TRUE(lower);
  EXPECT_EQ(lower->status, 200) << lower->body;
}

// The hidden ground truth is read at start with the rules of `rio10 eval`: a broken val_gt.txt
// or test_gt.txt refuses the start (a parse error of val_gt.txt used to leave the hint silent).
TEST(ServerStart, RefusesBrokenHiddenGroundTruth) {
  testing::TempDir dir;
  const testing::TestWorld world = testing::WriteTestWorld(dir.path());
  ServerOptions options;
  options.data_root = world.data;
  options.hidden_gt_dir = world.hidden;
  options.db_path = dir / "lb.sqlite";
  options.store_dir = dir / "store";
  options.port = 0;
  options.quiet = true;
  testing::WriteTextFile(world.hidden / "val_gt.txt", world.val_frames[0] + " 1 0 0\n");
  Expected<std::unique_ptr<LeaderboardServer>> server =
      LeaderboardServer::Start(options, FakeScorer);
  ASSERT_FALSE(server.ok());
  EXPECT_THAT(server.message(), HasSubstr("val_gt.txt:1: error:"));

  testing::WriteTextFile(world.hidden / "val_gt.txt", testing::ValPrediction(world, 0));
  testing::WriteTextFile(world.hidden / "test_gt.txt", world.test_frames[0] + " 1 0 0 0 nan 0 0\n");
  server = LeaderboardServer::Start(options, FakeScorer);
  ASSERT_FALSE(server.ok());
  EXPECT_THAT(server.message(), HasSubstr("test_gt.txt:1: error: ground-truth pose"));

  testing::WriteTextFile(world.hidden / "test_gt.txt", testing::TestPrediction(world));
  server = LeaderboardServer::Start(options, FakeScorer);
  EXPECT_TRUE(server.ok()) << server.message();
  // The database and the store are the service user's only (they were 0644 / 0755).
  namespace fs = std::filesystem;
  EXPECT_EQ(fs::status(options.db_path).permissions(),
            fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(fs::status(options.store_dir).permissions(), fs::perms::owner_all);
}

// Invalid UTF-8 in a path used to abort the process (the 404 message could not be encoded as
// JSON); in a method name it was accepted and then broke the board for everyone.
TEST_P(ServerTest, InvalidUtf8NeverAbortsOrBreaksTheBoard) {
  StartServer(/*scoring_workers=*/1);
  for (const char* path : {"/%ff", "/api/v1/%c0", "/api/v1/submissions/%ff%fe"}) {
    const std::string answer =
        RawRequest(server_->port(), std::string("GET ") + path + " HTTP/1.1\r\nHost: x\r\n\r\n");
    EXPECT_NE(answer.find("HTTP/1.1 404"), std::string::npos) << path << "\n" << answer;
    EXPECT_NE(answer.find("\"not_found\""), std::string::npos) << path << "\n" << answer;
  }
  ExpectError(Upload(ann_, ValFile(0.5), "val",
                     "bad\xff"
                     "name"),
              400, "bad_field");
  ExpectError(Upload(ann_, ValFile(0.5), "val", "M", true, "description", "caf\xc3"), 400,
              "bad_field");
  ExpectError(Upload(ann_, ValFile(0.5), "val", "M", true, "paper_url", "https://x/\xe0\x80\xaf"),
              400, "bad_field");
  // A name stored before this check (or by hand) still gives a board, to everyone, quickly.
  auto accepted = Upload(ann_, ValFile(0.5), "val", "Good");
  ASSERT_TRUE(accepted);
  ASSERT_EQ(accepted->status, 202) << accepted->body;
  const std::int64_t id = Json::parse(accepted->body)["id"].get<std::int64_t>();
  WaitFinished(id, ann_);
  {
    Expected<sql::Database> db = OpenLeaderboardDatabase(database_);
    ASSERT_TRUE(db.ok()) << db.message();
    if (GetParam() == testing::DbBackend::kPostgres) {
      GTEST_SKIP() << "PostgreSQL refuses invalid UTF-8 in text columns itself: no such row "
                      "can exist there";
    }
    sql::Query rename(db->Prepare("UPDATE submissions SET method = ? WHERE id = ?"));
    rename
        .Bind(1, std::string("bad\xff"
                             "name"))
        .Bind(2, id);
    ASSERT_TRUE(rename.Step().ok());
  }
  // A hand edit changes no status: the board's periodic refresh (every 5 s) picks it up.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while (std::chrono::steady_clock::now() < deadline &&
         client_->Get("/api/v1/leaderboard?split=val")->body.find("bad\xef\xbf\xbdname") ==
             std::string::npos) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  for (int i = 0; i < 3; ++i) {
    const auto start = std::chrono::steady_clock::now();
    auto board = client_->Get("/api/v1/leaderboard?split=val");
    ASSERT_TRUE(board);
    EXPECT_EQ(board->status, 200) << board->body;
    EXPECT_NE(board->body.find("bad\xef\xbf\xbdname"), std::string::npos) << board->body;
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
  }
  EXPECT_EQ(client_->Get("/healthz")->status, 200);
}

// An empty pre-login CSRF cookie with an empty token used to pass the check.
TEST_P(ServerTest, AnEmptyCsrfCookieAndTokenDoNotLogIn) {
  StartServer(/*scoring_workers=*/0);
  const std::string body = "name=ann&password=correct+horse&csrf_token=";
  const std::string answer =
      RawRequest(server_->port(),
                 "POST /api/v1/login HTTP/1.1\r\nHost: x\r\nCookie: rio10_csrf=\r\n"
                 "Content-Type: application/x-www-form-urlencoded\r\nContent-Length: " +
                     std::to_string(body.size()) + "\r\n\r\n" + body);
  EXPECT_NE(answer.find("HTTP/1.1 403"), std::string::npos) << answer;
  EXPECT_NE(answer.find("\"csrf_failed\""), std::string::npos) << answer;
}

// A field sent twice used to be concatenated; a field over 64 KiB was reported with the
// 64 MiB upload limit.
TEST_P(ServerTest, DuplicateAndOversizedFormFieldsAreNamed) {
  StartServer(/*scoring_workers=*/0);
  auto twice = Upload(ann_, ValFile(0.5), "val", "M", true, "method", "N");
  ExpectError(twice, 400, "bad_field");
  EXPECT_NE(twice->body.find("`method` is sent twice"), std::string::npos) << twice->body;
  auto big = Upload(ann_, ValFile(0.5), "val", "M", true, "description", std::string(70'000, 'x'));
  ExpectError(big, 413, "payload_too_large");
  EXPECT_NE(big->body.find("the form field `description` exceeds 65536 bytes"), std::string::npos)
      << big->body;
}

// Garbage methods used to become /metrics labels as sent (label injection, a series each).
TEST_P(ServerTest, MetricsLabelsAreOnlyKnownMethods) {
  StartServer(/*scoring_workers=*/0);
  for (const char* method : {"X\"} evil{a=\"1", "FOO1", "FOO2"}) {
    RawRequest(server_->port(), std::string(method) + " /healthz HTTP/1.1\r\nHost: x\r\n\r\n");
  }
  auto metrics = client_->Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_EQ(metrics->body.find("evil"), std::string::npos) << metrics->body;
  EXPECT_EQ(metrics->body.find("FOO"), std::string::npos) << metrics->body;
  EXPECT_NE(metrics->body.find("method=\"GET\""), std::string::npos) << metrics->body;
}

// The finding: 38 of 40 parallel wrong passwords were checked against a limit of 5 (each
// check holds 64 MiB). An attempt now takes its slot before the check: 5 answers 401 (checked),
// the other 35 are 429 at once, and then the right password is refused too.
TEST_P(ServerTest, ParallelWrongPasswordsAreCheckedAtMostTheLimit) {
  StartServer(0, {3, 10}, [](ServerOptions& options) {
    options.http_threads = 48;
    options.login.max_failures = 5;
    options.login.max_checks_in_flight = 64;  // only the per-key limit applies here
  });
  const auto [cookie, csrf] = PreLoginCsrf();
  const auto body = [&csrf = csrf](const std::string& password) {
    return Json{{"name", "ann"}, {"password", password}, {"csrf_token", csrf}}.dump();
  };
  constexpr int kParallel = 40;
  std::vector<int> statuses(kParallel, 0);
  std::mutex mutex;
  std::condition_variable go;
  int ready = 0;
  std::vector<std::thread> threads;
  for (int i = 0; i < kParallel; ++i) {
    threads.emplace_back([&, i] {
      httplib::Client client("127.0.0.1", server_->port());
      client.set_read_timeout(60, 0);
      {
        std::unique_lock<std::mutex> lock(mutex);
        ++ready;
        go.notify_all();
        go.wait(lock, [&] { return ready == kParallel; });
      }
      auto res = client.Post("/api/v1/login", {{"Cookie", cookie}}, body("wrong password"),
                             "application/json");
      statuses[i] = res ? res->status : -1;
    });
  }
  for (std::thread& thread : threads) thread.join();
  std::map<int, int> count;
  for (const int status : statuses) ++count[status];
  EXPECT_EQ(count[401], 5) << "password checks beyond the limit";
  EXPECT_EQ(count[429], kParallel - 5);
  auto right = client_->Post("/api/v1/login", {{"Cookie", cookie}}, body("correct horse"),
                             "application/json");
  ExpectError(right, 429, "too_many_login_attempts");
  EXPECT_FALSE(right->get_header_value("Retry-After").empty());
}

// Behind nginx every connection comes from 127.0.0.1: with --behind-proxy the sign-in limit
// per address counts the X-Real-IP of each client, and without it the header is ignored (a
// client reaching the server directly must not pick its address). Returns the status of a
// second client's first wrong password after the first client used up its address' limit.
class ProxyAddressTest : public ServerTest {
 protected:
  int SecondClientAfterTheFirstIsBlocked(bool behind_proxy) {
    StartServer(0, {3, 10}, [behind_proxy](ServerOptions& options) {
      options.behind_proxy = behind_proxy;
      options.login.max_failures = 3;
    });
    const auto [cookie, csrf] = PreLoginCsrf();
    const auto login = [&, &cookie = cookie, &csrf = csrf](const std::string& name,
                                                           const std::string& address) {
      const std::string body =
          Json{{"name", name}, {"password", "wrong password"}, {"csrf_token", csrf}}.dump();
      return client_->Post("/api/v1/login", {{"Cookie", cookie}, {"X-Real-IP", address}}, body,
                           "application/json");
    };
    // Other names each time, so that only the address key reaches its limit.
    for (const char* name : {"nobody1", "nobody2", "nobody3"}) {
      ExpectError(login(name, "203.0.113.7"), 401, "bad_credentials");
    }
    ExpectError(login("nobody4", "203.0.113.7"), 429, "too_many_login_attempts");
    const auto other = login("nobody5", "198.51.100.9");
    return other ? other->status : -1;
  }
};

TEST_P(ProxyAddressTest, BehindAProxyTheSignInLimitCountsEachClient) {
  EXPECT_EQ(SecondClientAfterTheFirstIsBlocked(true), 401);
}

TEST_P(ProxyAddressTest, WithoutTheFlagXRealIpIsIgnored) {
  EXPECT_EQ(SecondClientAfterTheFirstIsBlocked(false), 429);
}

// The fuzzer's finding: a JSON member of another type made nlohmann's value() throw (500).
TEST_P(ServerTest, ALoginFieldThatIsNotAStringIsA400) {
  StartServer(0);
  const auto [cookie, csrf] = PreLoginCsrf();
  auto res = client_->Post("/api/v1/login", {{"Cookie", cookie}},
                           Json{{"name", 12}, {"password", "x"}, {"csrf_token", csrf}}.dump(),
                           "application/json");
  ExpectError(res, 400, "bad_field");
  EXPECT_NE(res->body.find("`name` must be a JSON string"), std::string::npos) << res->body;
}

// The finding: Content-Length with Transfer-Encoding was accepted, and httplib read the
// chunked body (64 KiB of chunks on a route capped at 64 KiB passed as "10 bytes"). Every
// framing that httplib would read differently from what was checked is refused and closes.
TEST_P(ServerTest, AmbiguousBodyFramingIsRefused) {
  StartServer(0);
  const std::string chunk(100'000, 'x');
  const std::string chunked = "186a0\r\n" + chunk + "\r\n0\r\n\r\n";
  const std::string auth = "Authorization: Bearer " + ann_ + "\r\n";
  const struct {
    std::string request;
    std::string status;
    std::string code;
  } cases[] = {
      {"POST /api/v1/login HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
       "Content-Length: 10\r\nTransfer-Encoding: chunked\r\n\r\n" +
           chunked,
       "400", "bad_framing"},
      // httplib decodes "Chunked" as chunked: it counts as chunked here too.
      {"DELETE /api/v1/submissions/1 HTTP/1.1\r\nHost: x\r\n" + auth +
           "Transfer-Encoding: Chunked\r\n\r\n" + chunked,
       "411", "length_required"},
      {"PATCH /api/v1/submissions/1 HTTP/1.1\r\nHost: x\r\n" + auth +
           "Transfer-Encoding: gzip, chunked\r\n\r\n" + chunked,
       "501", "unsupported_transfer_encoding"},
      {"POST /api/v1/login HTTP/1.1\r\nHost: x\r\nContent-Length: 2\r\nContent-Length: 2\r\n"
       "\r\n{}",
       "400", "bad_framing"},
      // httplib reads a PRI body until the connection ends, without a limit.
      {"PRI / HTTP/1.1\r\nHost: x\r\n\r\n" + chunk, "411", "length_required"},
      // A GET body is never read by httplib: it would be the next request.
      {"GET /healthz HTTP/1.1\r\nHost: x\r\nContent-Length: 34\r\n\r\n"
       "GET /metrics HTTP/1.1\r\nHost: x\r\n\r\n",
       "400", "bad_framing"},
  };
  for (const auto& [request, status, code] : cases) {
    const RawAnswer answer = RawExchange(server_->port(), request);
    SCOPED_TRACE(request.substr(0, 120));
    EXPECT_EQ(answer.bytes.rfind("HTTP/1.1 " + status, 0), 0u) << answer.bytes;
    EXPECT_NE(answer.bytes.find("\"" + code + "\""), std::string::npos) << answer.bytes;
    EXPECT_NE(answer.bytes.find("Connection: close"), std::string::npos) << answer.bytes;
    EXPECT_EQ(answer.bytes.find("HTTP/1.1", 1), std::string::npos) << "one answer only";
    EXPECT_TRUE(answer.closed);
  }
  // Chunked uploads stay accepted (counted against the upload limit while read).
  const std::string file = ValFile(0.5);
  char size[16];
  std::snprintf(size, sizeof(size), "%zx", file.size());
  const RawAnswer upload = RawExchange(
      server_->port(), "POST /api/v1/submissions?method=Chunked&split=val HTTP/1.1\r\nHost: x\r\n" +
                           auth + "Connection: close\r\nTransfer-Encoding: chunked\r\n\r\n" + size +
                           "\r\n" + file + "\r\n0\r\n\r\n");
  EXPECT_EQ(upload.bytes.rfind("HTTP/1.1 202", 0), 0u) << upload.bytes;
}

// The finding: after a 411 or 413 the connection stayed open, so the unread body (here a
// request sent after the answer) was parsed and answered as a request of its own. Now the
// refusal says `Connection: close`, the server closes, and the next read is EOF.
TEST_P(ServerTest, ARefusedRequestClosesItsConnection) {
  StartServer(0);
  const std::string smuggled = "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n";
  const struct {
    std::string request;
    std::string status;
  } cases[] = {
      {"POST /api/v1/login HTTP/1.1\r\nHost: x\r\nContent-Length: 100000\r\n\r\n", "413"},
      {"POST /api/v1/login HTTP/1.1\r\nHost: x\r\n\r\n", "411"},
      // httplib's own refusal of a request it cannot parse.
      {"FOO /healthz HTTP/1.1\r\nHost: x\r\n\r\n", "400"},
      // The upload route refuses an anonymous caller before reading its body.
      {"POST /api/v1/submissions HTTP/1.1\r\nHost: x\r\nContent-Length: " +
           std::to_string(smuggled.size()) + "\r\n\r\n",
       "401"},
  };
  for (const auto& [request, status] : cases) {
    const RawAnswer answer = RawExchange(server_->port(), request, smuggled);
    SCOPED_TRACE(request.substr(0, 60));
    EXPECT_EQ(answer.bytes.rfind("HTTP/1.1 " + status, 0), 0u) << answer.bytes;
    EXPECT_NE(answer.bytes.find("Connection: close"), std::string::npos) << answer.bytes;
    EXPECT_EQ(answer.bytes.find("Keep-Alive"), std::string::npos) << answer.bytes;
    EXPECT_EQ(answer.bytes.find("HTTP/1.1 200"), std::string::npos) << "the body was answered";
    EXPECT_TRUE(answer.closed) << "the connection stayed open";
  }
  // Keep-alive still works for answers that do not close, pipelined or not.
  const std::string last = "GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n";
  for (const RawAnswer& two : {RawExchange(server_->port(), smuggled, last),
                               RawExchange(server_->port(), smuggled + last)}) {
    EXPECT_EQ(two.bytes.rfind("HTTP/1.1 200", 0), 0u) << two.bytes;
    EXPECT_NE(two.bytes.find("HTTP/1.1 200", 1), std::string::npos) << two.bytes;
    EXPECT_TRUE(two.closed);
  }
}

// The finding: the CSRF token was accepted in the query string (httplib mixes the query into
// a form's parameters), where it ends up in logs, history and Referer headers. Only the
// X-CSRF-Token header and a body field count.
TEST_P(ServerTest, TheCsrfTokenIsNeverTakenFromTheQueryString) {
  StartServer(0);
  const auto [cookie, csrf] = PreLoginCsrf();
  const httplib::Headers with_cookie = {{"Cookie", cookie}};
  const std::string form = "application/x-www-form-urlencoded";
  ExpectError(client_->Post("/api/v1/login?csrf_token=" + csrf, with_cookie,
                            "name=ann&password=correct+horse", form),
              403, "csrf_failed");
  ExpectError(client_->Post("/api/v1/login?csrf_token=" + csrf + "&name=ann&password=correct+horse",
                            with_cookie, "", form),
              403, "csrf_failed");
  auto in_body = client_->Post("/api/v1/login", with_cookie,
                               "name=ann&password=correct+horse&csrf_token=" + csrf, form);
  ASSERT_TRUE(in_body);
  ASSERT_EQ(in_body->status, 200) << in_body->body;
  // A form login has its fields in the body only: a name in the query is not read.
  ExpectError(client_->Post("/api/v1/login?name=ann", with_cookie,
                            "password=correct+horse&csrf_token=" + csrf, form),
              401, "bad_credentials");
  // The raw-body upload takes its fields from the query, but never the session's token.
  const std::string set_cookie = in_body->get_header_value("Set-Cookie");
  const httplib::Headers session = {{"Cookie", set_cookie.substr(0, set_cookie.find(';'))}};
  const std::string session_csrf = Json::parse(in_body->body)["csrf_token"];
  ExpectError(client_->Post("/api/v1/submissions?method=Q&split=val&csrf_token=" + session_csrf,
                            session, ValFile(0.5), "text/plain"),
              403, "csrf_failed");
  httplib::Headers with_header = session;
  with_header.emplace("X-CSRF-Token", session_csrf);
  auto accepted = client_->Post("/api/v1/submissions?method=Q&split=val", with_header, ValFile(0.5),
                                "text/plain");
  ASSERT_TRUE(accepted);
  EXPECT_EQ(accepted->status, 202) << accepted->body;
}

// The finding: httplib 0.11 listens with a backlog of 5, and connections beyond it were reset
// (50 parallel uploads). The socket is listened again with SOMAXCONN: 200 connections made
// while nothing accepts all complete their handshake, and each is served once the server runs
// (with 2 HTTP threads).
TEST_P(ServerTest, TheListenBacklogHoldsABurstOfConnections) {
  StartServer(
      0, {3, 10}, [](ServerOptions& options) { options.http_threads = 2; },
      /*run=*/false);
  constexpr int kConnections = 200;
  std::vector<pollfd> pending;
  for (int i = 0; i < kConnections; ++i) {
    const int fd = socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK, 0);
    ASSERT_GE(fd, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(server_->port()));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    const int rc = connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
    ASSERT_TRUE(rc == 0 || errno == EINPROGRESS) << std::strerror(errno);
    pending.push_back(pollfd{fd, POLLOUT, 0});
  }
  // A handshake into the accept queue is immediate on loopback; a SYN the full queue dropped
  // is retried only after 1 s, 3 s, ... (5 s here is a bound, not a measurement).
  std::vector<int> connected;
  for (int round = 0; round < 50 && !pending.empty(); ++round) {
    ASSERT_GE(poll(pending.data(), pending.size(), 100), 0);
    for (auto it = pending.begin(); it != pending.end();) {
      if (it->revents == 0) {
        ++it;
        continue;
      }
      int error = 0;
      socklen_t length = sizeof(error);
      getsockopt(it->fd, SOL_SOCKET, SO_ERROR, &error, &length);
      EXPECT_EQ(error, 0) << std::strerror(error);  // ECONNRESET, ECONNREFUSED
      if (error == 0) connected.push_back(it->fd);
      if (error != 0) close(it->fd);
      it = pending.erase(it);
    }
  }
  EXPECT_EQ(connected.size(), static_cast<std::size_t>(kConnections));
  for (const pollfd& still : pending) close(still.fd);
  const std::string request = "GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n";
  for (const int fd : connected) {
    fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    ASSERT_EQ(send(fd, request.data(), request.size(), MSG_NOSIGNAL),
              static_cast<ssize_t>(request.size()));
  }
  RunServer();
  int served = 0;
  for (const int fd : connected) {
    timeval timeout{30, 0};
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
    char buffer[64] = {};
    const ssize_t n = recv(fd, buffer, sizeof(buffer) - 1, MSG_WAITALL);
    if (n > 0 && std::string(buffer).rfind("HTTP/1.1 200", 0) == 0) ++served;
    close(fd);
  }
  EXPECT_EQ(served, kConnections);
}

RIO10_INSTANTIATE_BACKENDS(ProxyAddressTest);
RIO10_INSTANTIATE_BACKENDS(ServerTest);

}  // namespace
}  // namespace rio10
