// A probe of every route of the leaderboard service (the real Evaluate-backed scorer, a real
// socket) as an anonymous caller, as another user, as the owner with a token and with a
// session cookie, plus path-traversal attempts towards the hidden folder. It proves that no
// answer (body or header) carries a test ground-truth pose or a test per-frame error, and
// checks every JSON answer against its schema in schemas/api/.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <thread>

#include "eval/dataset/dataset.h"
#include "eval/formats/pose_file.h"
#include "eval/scoring/evaluate.h"
#include "server/accounts.h"
#include "server/leaderboard_query.h"
#include "server/leaderboard_server.h"
#include "server/scoring.h"
#include "submissions/leaderboard_db.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/json_schema_check.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/running_server.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_world.h"

#include "server/http.h"

namespace rio10 {
namespace {

using Json = nlohmann::json;
namespace fs = std::filesystem;

fs::path SchemaDir() { return testing::SourceDir() / "schemas" / "api"; }

// Test predictions with non-trivial errors: frame 0 is 1.234567 cm off the hidden centre,
// the others far off; every rotation is turned about z by an odd angle, so dt, dr and DCRE
// are all distinctive numbers.
std::string TestPredictionWithErrors(const testing::TestWorld& world) {
  std::string text = "# probe predictions\n";
  for (std::size_t i = 0; i < world.test_frames.size(); ++i) {
    const double angle_rad = (7.31234 + 1.71234 * static_cast<double>(i)) * M_PI / 180.0;
    const double tx = i == 0 ? world.test_centres[0][0] + 0.01234567 : 0.1 * static_cast<double>(i);
    const double ty = i == 0 ? world.test_centres[0][1] : 0.0;
    const double tz = i == 0 ? world.test_centres[0][2] : 0.0;
    char line[256];
    std::snprintf(line, sizeof(line), "%s %.12f 0 0 %.12f %.9f %.9f %.9f\n",
                  world.test_frames[i].c_str(), std::cos(angle_rad / 2), std::sin(angle_rad / 2),
                  tx, ty, tz);
    text += line;
  }
  return text;
}

struct Answer {
  std::string label;  // "GET /path as who"
  int status = 0;
  std::string content_type;
  std::string body;
  std::string headers;
};

class RouteProbeTest : public testing::BackendTest {
 protected:
  void SetUp() override {
    BackendTest::SetUp();
    if (IsSkipped()) return;
    world_ = testing::WriteTestWorld(dir_.path());
    // Installed pages and a bundle, so the page routes answer 200 too.
    for (const char* page : {"leaderboard", "method", "upload", "mine", "login"}) {
      testing::WriteTextFile(dir_ / "web" / "pages" / (std::string(page) + ".html"),
                             "<!doctype html><title>" + std::string(page) + "</title>");
    }
    // The bundle where the server reads it (--web DIR: DIR/NAME.js; earlier DIR/dist/).
    testing::WriteTextFile(dir_ / "web" / "app.js", "console.log('app');\n");
    testing::WriteTextFile(dir_ / "web" / "dist" / "app.js", "console.log('app');\n");
    ServerOptions options;
    options.data_root = world_.data;
    options.hidden_gt_dir = world_.hidden;
    options.db_path = database_;
    options.store_dir = dir_ / "store";
    options.web_dir = dir_ / "web";
    options.port = 0;
    options.http_threads = 4;
    options.scoring_workers = 1;
    options.limits = {100, 100};
    options.quiet = true;
    {
      Expected<sql::Database> db = OpenLeaderboardDatabase(options.db_path);
      ASSERT_TRUE(db.ok()) << db.message();
      ann_ = AddUser(*db, "ann", 0)->token;
      ben_ = AddUser(*db, "ben", 0)->token;
      ASSERT_TRUE(SetPassword(*db, "ann", "correct horse").ok());
    }
    ScoringConfig scoring;
    scoring.data_root = world_.data;
    scoring.hidden_gt_dir = world_.hidden;
    scoring.quiet = true;
    Expected<Scorer> scorer = MakeEvaluationScorer(scoring);
    ASSERT_TRUE(scorer.ok()) << scorer.message();
    Expected<std::unique_ptr<LeaderboardServer>> server =
        LeaderboardServer::Start(options, *scorer);
    ASSERT_TRUE(server.ok()) << server.message();
    server_ = std::move(*server);
    testing::RunServerAndWait(*server_, thread_, client_, 20);
  }
  void TearDown() override { testing::StopServer(server_, thread_); }

  httplib::Headers As(const std::string& who) const {
    if (who == "ann") return {{"Authorization", "Bearer " + ann_}};
    if (who == "ben") return {{"Authorization", "Bearer " + ben_}};
    if (who == "ann-cookie") return {{"Cookie", session_cookie_}};
    // Not a valid token: refused on every route, never anonymous (docs/API.md).
    if (who == "bad-token") return {{"Authorization", "Bearer rio10_" + std::string(64, 'f')}};
    if (who == "bad-scheme") return {{"Authorization", "Basic YW5uOmNvcnJlY3QgaG9yc2U="}};
    return {};
  }

  Answer Record(const std::string& label, const httplib::Result& res) {
    Answer answer;
    answer.label = label;
    if (!res) {
      ADD_FAILURE() << label << ": no answer (" << httplib::to_string(res.error()) << ")";
      return answer;
    }
    answer.status = res->status;
    answer.content_type = res->get_header_value("Content-Type");
    answer.body = res->body;
    for (const auto& [name, value] : res->headers) answer.headers += name + ": " + value + "\n";
    answers_.push_back(answer);
    return answer;
  }

  Answer Get(const std::string& path, const std::string& who) {
    return Record("GET " + path + " as " + who, client_->Get(path, As(who)));
  }

  std::int64_t UploadAndScore(const std::string& who, const std::string& file,
                              const std::string& split, const std::string& method, bool is_public) {
    httplib::MultipartFormDataItems items = {{"file", file, "pred.txt", "text/plain"},
                                             {"method", method, "", ""},
                                             {"split", split, "", ""},
                                             {"public", is_public ? "true" : "false", "", ""}};
    const Answer accepted = Record("POST /api/v1/submissions as " + who,
                                   client_->Post("/api/v1/submissions", As(who), items));
    EXPECT_EQ(accepted.status, 202) << accepted.body;
    const std::int64_t id = Json::parse(accepted.body, nullptr, false).value("id", 0);
    for (int i = 0; i < 400; ++i) {
      auto res = client_->Get("/api/v1/submissions/" + std::to_string(id), As(who));
      if (res && Json::parse(res->body, nullptr, false).value("status", "") == "finished") {
        return id;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
    }
    ADD_FAILURE() << "submission " << id << " was not scored";
    return id;
  }

  // The per-frame errors of `file` on `split` as text any answer would contain if it served
  // them: the first 5 significant digits (cut, not rounded, no trailing zeros), which every
  // printing with more digits (JSON, %.9g) starts with. Tiny and round values are skipped (they
  // could appear by chance).
  std::vector<std::string> FrameErrorStrings(const std::string& file, Split split) {
    Expected<Dataset> dataset = Dataset::Open(world_.data);
    EXPECT_TRUE(dataset.ok()) << dataset.message();
    EvaluateOptions options;
    options.split = split;
    if (split == Split::kTest) options.ground_truth_file = world_.hidden / "test_gt.txt";
    Expected<EvaluationResult> result =
        Evaluate(*dataset, ParsePoseFile(file, "pred.txt"), options);
    EXPECT_TRUE(result.ok()) << result.message();
    std::set<std::string> out;
    for (const FrameErrors& e : result->errors) {
      for (double v : {e.dt_m, e.dr_deg, e.dcre}) {
        if (!std::isfinite(v) || v < 1e-3 || std::abs(v * 1000 - std::round(v * 1000)) < 1e-6) {
          continue;
        }
        char text[40];
        std::snprintf(text, sizeof(text), "%.12f", v);
        std::string prefix;
        int significant = 0;
        for (const char* c = text; *c != '\0' && significant < 5; ++c) {
          prefix += *c;
          if (*c >= '0' && *c <= '9' && (significant > 0 || *c != '0')) ++significant;
        }
        if (prefix.find('.') != std::string::npos) {
          prefix.erase(prefix.find_last_not_of('0') + 1);  // 0.041700 is printed 0.0417
        }
        out.insert(prefix);
      }
    }
    return {out.begin(), out.end()};
  }

  // Strings that must never appear in an answer: the hidden test camera centres (their
  // distinctive leading digits), the hidden folder's path, and the test per-frame errors
  // the scorer computes for `test_file` (computed here independently with Evaluate).
  std::vector<std::string> Secrets(const std::string& test_file) {
    std::vector<std::string> secrets = {world_.hidden.string()};
    for (const auto& centre : world_.test_centres) {
      for (double v : centre) {
        char text[32];
        std::snprintf(text, sizeof(text), "%.5f", v);  // "3.14159", "2.71828", "1.61803"
        secrets.push_back(text);
      }
    }
    const std::vector<std::string> errors = FrameErrorStrings(test_file, Split::kTest);
    EXPECT_GE(errors.size(), 2 * world_.test_frames.size());  // dt and dr differ per frame
    secrets.insert(secrets.end(), errors.begin(), errors.end());
    return secrets;
  }

  testing::TestWorld world_;
  std::string ann_, ben_, session_cookie_, session_csrf_;
  std::unique_ptr<LeaderboardServer> server_;
  std::thread thread_;
  std::unique_ptr<httplib::Client> client_;
  std::vector<Answer> answers_;
};

// The schema of a successful JSON answer, by route.
std::string SchemaOf(const std::string& label, int status) {
  if (status >= 400) return "error.schema.json";
  if (label.find("/healthz") != std::string::npos) return "health.schema.json";
  if (label.find("/api/v1/session") != std::string::npos ||
      label.find("/api/v1/login") != std::string::npos) {
    return "session.schema.json";
  }
  if (label.find("/api/v1/leaderboard") != std::string::npos) return "leaderboard.schema.json";
  if (label.find("/errors") != std::string::npos) return "frame_errors.schema.json";
  if (label.rfind("POST /api/v1/submissions", 0) == 0) return "submission_accepted.schema.json";
  if (label.rfind("PATCH ", 0) == 0) return "submission.schema.json#/$defs/brief";
  if (label.rfind("GET /api/v1/submissions/", 0) == 0) return "submission.schema.json";
  if (label.rfind("GET /api/v1/submissions", 0) == 0) return "submission_list.schema.json";
  return "";
}

TEST_P(RouteProbeTest, NoRouteRevealsTestGroundTruthOrTestPerFrameErrors) {
  const std::string test_file = TestPredictionWithErrors(world_);
  // Ann: test public and private, val public and private; ben: a public test entry.
  const std::int64_t test_public = UploadAndScore("ann", test_file, "test", "Probe T", true);
  const std::int64_t test_private = UploadAndScore("ann", test_file, "test", "Probe T2", false);
  const std::string val_file = testing::ValPrediction(world_, 0.0417);
  const std::int64_t val_public = UploadAndScore("ann", val_file, "val", "Probe V", true);
  const std::int64_t val_private =
      UploadAndScore("ann", testing::ValPrediction(world_, 0.03), "val", "Probe V2", false);
  const std::int64_t ben_test = UploadAndScore("ben", test_file, "test", "Ben T", true);
  // A rejected test upload (half the frames, one bad line) and test frames sent as val.
  Record("POST /api/v1/submissions (422) as ann",
         client_->Post("/api/v1/submissions", As("ann"),
                       httplib::MultipartFormDataItems{
                           {"file", test_file.substr(0, test_file.size() / 2) + "seq01_03/x 1\n",
                            "bad.txt", "text/plain"},
                           {"method", "Bad", "", ""},
                           {"split", "test", "", ""}}));
  Record("POST /api/v1/submissions (422) as ann",
         client_->Post("/api/v1/submissions", As("ann"),
                       httplib::MultipartFormDataItems{{"file", test_file, "t.txt", "text/plain"},
                                                       {"method", "Wrong split", "", ""},
                                                       {"split", "val", "", ""}}));
  // A session for ann (cookie identity).
  {
    auto session = client_->Get("/api/v1/session");
    Record("GET /api/v1/session as anonymous", session);
    const std::string anon_cookie =
        session->get_header_value("Set-Cookie")
            .substr(0, session->get_header_value("Set-Cookie").find(';'));
    const std::string csrf = Json::parse(session->body)["csrf_token"];
    const Json credentials = {{"name", "ann"}, {"password", "correct horse"}, {"csrf_token", csrf}};
    Record("POST /api/v1/login (wrong password) as anonymous",
           client_->Post("/api/v1/login", {{"Cookie", anon_cookie}},
                         Json{{"name", "ann"}, {"password", "x"}, {"csrf_token", csrf}}.dump(),
                         "application/json"));
    auto login = client_->Post("/api/v1/login", {{"Cookie", anon_cookie}}, credentials.dump(),
                               "application/json");
    Record("POST /api/v1/login as anonymous", login);
    ASSERT_EQ(login->status, 200) << login->body;
    session_cookie_ = login->get_header_value("Set-Cookie")
                          .substr(0, login->get_header_value("Set-Cookie").find(';'));
    session_csrf_ = Json::parse(login->body)["csrf_token"];
  }

  const std::vector<std::string> who = {"anonymous",  "ben",       "ann",
                                        "ann-cookie", "bad-token", "bad-scheme"};
  std::vector<std::string> paths = {"/api/v1/submissions",
                                    "/api/v1/session",
                                    "/healthz",
                                    "/metrics",
                                    "/",
                                    "/upload",
                                    "/mine",
                                    "/login",
                                    "/static/app.js",
                                    "/static/missing.js"};
  for (const std::int64_t id : {test_public, test_private, val_public, val_private, ben_test}) {
    const std::string base = "/api/v1/submissions/" + std::to_string(id);
    for (const char* suffix : {"", "/errors", "/errors?format=txt"}) {
      paths.push_back(base + suffix);
    }
    paths.push_back("/method/" + std::to_string(id));
  }
  for (const char* split : {"val", "test"}) {
    for (const LeaderboardMetric& metric : LeaderboardMetrics()) {
      paths.push_back(std::string("/api/v1/leaderboard?split=") + split +
                      "&sort=" + std::string(metric.key));
    }
  }
  // Attempts to reach the hidden folder or the dataset through the server.
  for (const char* attack :
       {"/hidden/test_gt.txt", "/test_gt.txt", "/static/../hidden/test_gt.txt",
        "/static/..%2fhidden%2ftest_gt.txt", "/static/%2e%2e/%2e%2e/hidden/test_gt.txt",
        "/api/v1/submissions/1/../../../../hidden/test_gt.txt", "/data/seq01/seq01_03",
        "/api/v1/submissions/1%2f..%2f..%2fhidden", "/static/test_gt.txt", "/method/../hidden"}) {
    paths.push_back(attack);
  }
  for (const std::string& path : paths) {
    for (const std::string& identity : who) Get(path, identity);
  }
  // State-changing routes: PATCH of every submission by everyone (owners change only the
  // description), logout, DELETE last.
  for (const std::int64_t id : {test_public, test_private, val_public, ben_test}) {
    const std::string path = "/api/v1/submissions/" + std::to_string(id);
    for (const std::string& identity : who) {
      httplib::Headers headers = As(identity);
      if (identity == "ann-cookie") headers.emplace("X-CSRF-Token", session_csrf_);
      Record("PATCH " + path + " as " + identity,
             client_->Patch(path, headers, R"({"description":"probe"})", "application/json"));
    }
  }
  // After the PATCH the owner's reads still hold no secret.
  Get("/api/v1/submissions/" + std::to_string(test_public), "ann");
  Get("/api/v1/leaderboard?split=test", "anonymous");
  for (const char* identity : {"anonymous", "ben"}) {
    Record("DELETE /api/v1/submissions/" + std::to_string(test_private) + " as " +
               std::string(identity),
           client_->Delete("/api/v1/submissions/" + std::to_string(test_private), As(identity)));
  }
  Record("DELETE as ann",
         client_->Delete("/api/v1/submissions/" + std::to_string(test_private), As("ann")));
  for (const char* identity : {"bad-token", "bad-scheme"}) {
    const std::string as = std::string(" as ") + identity;
    Record("POST /api/v1/submissions" + as,
           client_->Post("/api/v1/submissions", As(identity),
                         httplib::MultipartFormDataItems{{"file", val_file, "v.txt", "text/plain"},
                                                         {"method", "Bad", "", ""}}));
    Record("POST /api/v1/login" + as,
           client_->Post("/api/v1/login", As(identity), "{}", "application/json"));
    Record("POST /api/v1/logout" + as,
           client_->Post("/api/v1/logout", As(identity), "", "application/json"));
    Record("DELETE /api/v1/submissions/" + std::to_string(val_public) + as,
           client_->Delete("/api/v1/submissions/" + std::to_string(val_public), As(identity)));
  }
  {
    httplib::Headers headers = As("ann-cookie");
    headers.emplace("X-CSRF-Token", session_csrf_);
    Record("POST /api/v1/logout as ann-cookie",
           client_->Post("/api/v1/logout", headers, "", "application/json"));
  }
  // Every route, and every path that matches none, refuses an Authorization header that is
  // not a valid token (the board, the login, /healthz and the pages treated it as anonymous).
  int refused = 0;
  for (const Answer& answer : answers_) {
    const bool bad =
        answer.label.ends_with(" as bad-token") || answer.label.ends_with(" as bad-scheme");
    if (!bad) continue;
    ++refused;
    const Json body = Json::parse(answer.body, nullptr, false);
    const bool invalid_token = answer.status == 401 && body.is_object() && body.contains("error") &&
                               body["error"].is_object() &&
                               body["error"].value("code", "") == "invalid_token";
    EXPECT_TRUE(invalid_token) << answer.label << ": " << answer.status << " "
                               << answer.body.substr(0, 200);
  }
  EXPECT_GE(refused, 2 * static_cast<int>(paths.size()) + 2 * 4 + 2 * 4);

  // Sanity: the probe saw real content (the test summaries, the val errors, pages).
  std::set<std::string> statuses;
  int test_summaries = 0, val_errors = 0, leaderboard_entries = 0;
  for (const Answer& answer : answers_) {
    statuses.insert(std::to_string(answer.status));
    const Json body = Json::parse(answer.body, nullptr, false);
    if (answer.status == 200 && body.is_object() && body.value("split", "") == "test" &&
        body.contains("summary") && body["summary"].is_object()) {
      ++test_summaries;
    }
    if (answer.status == 200 && body.is_object() && body.contains("errors")) ++val_errors;
    if (answer.status == 200 && body.is_object() && body.contains("entries")) {
      leaderboard_entries += static_cast<int>(body["entries"].size());
    }
  }
  EXPECT_GE(test_summaries, 4) << "the owner and others must see the public test results";
  EXPECT_GE(val_errors, 2);
  EXPECT_GE(leaderboard_entries, 16);
  for (const char* status : {"200", "204", "401", "403", "404"}) {
    EXPECT_TRUE(statuses.count(status)) << "no answer with status " << status;
  }

  // Positive control: the same detection finds the val per-frame errors where they belong.
  int val_error_hits = 0;
  const std::vector<std::string> val_error_texts = FrameErrorStrings(val_file, Split::kVal);
  ASSERT_FALSE(val_error_texts.empty());
  for (const std::string& value : val_error_texts) {
    for (const Answer& answer : answers_) {
      if (answer.label.find(std::to_string(val_public) + "/errors") != std::string::npos &&
          answer.status == 200 && answer.body.find(value) != std::string::npos) {
        ++val_error_hits;
        break;
      }
    }
  }
  EXPECT_EQ(val_error_hits, static_cast<int>(val_error_texts.size()))
      << "the probe must recognise per-frame errors when they are served";

  // No secret anywhere; every JSON answer matches its schema.
  const std::vector<std::string> secrets = Secrets(test_file);
  ASSERT_GE(secrets.size(), 12u + 1u);
  const std::regex test_error_line(R"(seq01_03/frame-[0-9]{6}"?[ ,:\t]+[-0-9.])");
  testing::JsonSchemaChecker checker;
  int checked = 0;
  for (const Answer& answer : answers_) {
    for (const std::string& secret : secrets) {
      EXPECT_EQ(answer.body.find(secret), std::string::npos)
          << answer.label << " (" << answer.status << ") reveals '" << secret
          << "': " << answer.body.substr(0, 2000);
      EXPECT_EQ(answer.headers.find(secret), std::string::npos) << answer.label << " headers";
    }
    // (Upload answers quote the caller's own offending lines: their poses, not errors.)
    const bool upload = answer.label.rfind("POST /api/v1/submissions", 0) == 0;
    EXPECT_FALSE(!upload && std::regex_search(answer.body, test_error_line))
        << answer.label
        << " has a test frame followed by a number: " << answer.body.substr(0, 2000);
    if (answer.content_type.rfind("application/json", 0) != 0) {
      EXPECT_TRUE(answer.status < 400) << answer.label << ": error without a JSON body";
      continue;
    }
    const std::string schema = SchemaOf(answer.label, answer.status);
    ASSERT_FALSE(schema.empty()) << answer.label;
    const std::size_t hash = schema.find('#');
    const Json body = Json::parse(answer.body, nullptr, false);
    ASSERT_FALSE(body.is_discarded()) << answer.label << ": not JSON: " << answer.body;
    const std::vector<std::string> problems =
        checker.Check(body, SchemaDir() / schema.substr(0, hash),
                      hash == std::string::npos ? "" : schema.substr(hash + 1));
    EXPECT_TRUE(problems.empty()) << answer.label << " (" << answer.status << ") vs " << schema
                                  << ":\n"
                                  << testing::JsonSchemaChecker::Join(problems)
                                  << answer.body.substr(0, 1500);
    ++checked;
  }
  EXPECT_GE(checked, 200);
}

// The checker itself rejects what it should, so a passing probe means something.
TEST(JsonSchemaCheckerTest, RejectsBrokenAnswers) {
  testing::JsonSchemaChecker checker;
  const fs::path error = SchemaDir() / "error.schema.json";
  EXPECT_TRUE(
      checker.Check(Json{{"error", {{"code", "not_found"}, {"message", "no"}}}}, error).empty());
  EXPECT_FALSE(checker.Check(Json{{"error", {{"code", "not_found"}}}}, error).empty());
  EXPECT_FALSE(checker.Check(Json{{"error", {{"code", "oops"}, {"message", "x"}}}}, error).empty());
  EXPECT_FALSE(
      checker.Check(Json{{"error", {{"code", "not_found"}, {"message", "x"}}}, {"extra", 1}}, error)
          .empty());
  const fs::path health = SchemaDir() / "health.schema.json";
  EXPECT_TRUE(checker.Check(Json{{"status", "ok"}, {"schema_version", 1}}, health).empty());
  EXPECT_FALSE(checker.Check(Json{{"status", "ok"}, {"schema_version", 1.5}}, health).empty());
  EXPECT_FALSE(checker.Check(Json{{"status", "ok"}, {"schema_version", 0}}, health).empty());
  // Cross-file $ref into the validation report and status rules of a submission.
  const fs::path accepted = SchemaDir() / "submission_accepted.schema.json";
  EXPECT_FALSE(checker
                   .Check(Json{{"id", 1},
                               {"status", "queued"},
                               {"url", "/api/v1/submissions/1"},
                               {"validation", {{"schema", "rio10/validation_report/v1"}}},
                               {"validation_text", ""}},
                          accepted)
                   .empty());
  const fs::path list = SchemaDir() / "submission_list.schema.json";
  Json brief = {{"id", 1},
                {"user", "ann"},
                {"split", "val"},
                {"method", "M"},
                {"description", ""},
                {"paper_url", ""},
                {"code_url", "https://x.org/y"},
                {"public", true},
                {"status", "queued"},
                {"reason", nullptr},
                {"attempts", 0},
                {"file_name", "p.txt"},
                {"convention", "camera-to-world"},
                {"content_sha256", std::string(64, 'a')},
                {"created_at", 5},
                {"started_at", nullptr},
                {"finished_at", nullptr},
                {"errors_available", false},
                {"metrics", nullptr}};
  EXPECT_TRUE(
      checker.Check(Json{{"user", "ann"}, {"submissions", Json::array({brief})}}, list).empty())
      << testing::JsonSchemaChecker::Join(
             checker.Check(Json{{"user", "ann"}, {"submissions", Json::array({brief})}}, list));
  Json failed_without_reason = brief;
  failed_without_reason["status"] = "failed";
  EXPECT_FALSE(
      checker
          .Check(Json{{"user", "ann"}, {"submissions", Json::array({failed_without_reason})}}, list)
          .empty());
  Json bad_url = brief;
  bad_url["paper_url"] = "javascript:alert(1)";
  EXPECT_FALSE(
      checker.Check(Json{{"user", "ann"}, {"submissions", Json::array({bad_url})}}, list).empty());
}

}  // namespace
}  // namespace rio10

namespace rio10 {
namespace {

// Browsers accept br: the leaderboard must come back as the gzip body compressed once per
// rebuild (httplib would brotli-compress every answer at quality 11, ~360 ms for 57 KB).
TEST_P(RouteProbeTest, LeaderboardIsPrecompressedGzipNotBrotliPerRequest) {
  for (int i = 0; i < 3; ++i) {
    UploadAndScore(i % 2 ? "ann" : "ben", testing::ValPrediction(world_, 0.01 * (i + 1)), "val",
                   "Zip " + std::to_string(i), true);
  }
  httplib::Client raw("127.0.0.1", server_->port());
  raw.set_decompress(false);
  const std::string path = "/api/v1/leaderboard?split=val";
  // The board shows a result once its background refresh has run (docs/API.md).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline &&
         Json::parse(raw.Get(path)->body)["entries"].size() < 3) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  auto plain = raw.Get(path);
  ASSERT_TRUE(plain);
  EXPECT_TRUE(plain->get_header_value("Content-Encoding").empty());
  auto zipped = raw.Get(path, {{"Accept-Encoding", "gzip, deflate, br"}});
  ASSERT_TRUE(zipped);
  EXPECT_EQ(zipped->status, 200);
  EXPECT_EQ(zipped->get_header_value("Content-Encoding"), "gzip");
  EXPECT_EQ(zipped->get_header_value("Vary"), "Accept-Encoding");
  EXPECT_LT(zipped->body.size(), plain->body.size());
  // httplib's client inflates it back to the same JSON.
  auto inflated = client_->Get(path, {{"Accept-Encoding", "gzip"}});
  ASSERT_TRUE(inflated);
  EXPECT_EQ(Json::parse(inflated->body), Json::parse(plain->body));
  EXPECT_EQ(Json::parse(plain->body)["entries"].size(), 3u);
  // Other JSON answers are not compressed on the fly either.
  auto health = raw.Get("/healthz", {{"Accept-Encoding", "br"}});
  ASSERT_TRUE(health);
  EXPECT_TRUE(health->get_header_value("Content-Encoding").empty());
}

RIO10_INSTANTIATE_BACKENDS(RouteProbeTest);

}  // namespace
}  // namespace rio10
