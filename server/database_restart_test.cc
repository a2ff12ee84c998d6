// What requests get while PostgreSQL restarts under a running `rio10 serve` (a real process on
// a fresh database): clients keep reading the board, uploading, signing in and calling the API
// with their tokens while the database is stopped at once (like a crash) and started again.
// Every answer is a normal success or 503 with Retry-After and a JSON error (never a 500, never
// a connection closed without a status, serve never dies); after the restart requests succeed
// again without restarting serve; every acknowledged upload is in the database and gets scored;
// an upload answered 503 left no submission behind. Also: a statement stuck behind another
// connection's lock ends at the statement timeout with a clear error (a request: 503), not a
// hang. Skipped with
// the reason when the PostgreSQL binaries are absent (tests/testing/postgres_cluster.h).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "submissions/leaderboard_db.h"
#include "submissions/sql_db.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/leaderboard_fixture.h"
#include "tests/testing/process_test_util.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_world.h"

#include "server/http.h"

namespace rio10 {
namespace {

using Json = nlohmann::json;
using std::chrono::milliseconds;
using std::chrono::seconds;
using testing::ChildProcess;

constexpr int kUploaders = 3;  // one user each: a user uploads one file at a time
constexpr const char* kPassword = "correct horse battery";

enum class Phase { kBefore, kOutage, kAfter };

// One answer as a client saw it, or "no answer" (status 0).
struct Answer {
  std::string what;
  Phase phase = Phase::kBefore;
  int status = 0;
  std::string retry_after;
  std::string body;
  std::string transport_error;
};

// A 503 a client can act on: Retry-After and {"error": {"code", "message"}}.
bool IsRetryable503(const Answer& a) {
  if (a.status != 503 || a.retry_after.empty()) return false;
  const Json body = Json::parse(a.body, nullptr, /*allow_exceptions=*/false);
  return body.is_object() && body.contains("error") && body["error"].is_object() &&
         body["error"].value("code", "") != "" && body["error"].value("message", "") != "";
}

std::string Describe(const Answer& a) {
  return a.what + ": status " + std::to_string(a.status) + " retry-after '" + a.retry_after + "' " +
         a.transport_error + " " + a.body.substr(0, 300);
}

class DatabaseRestartTest : public testing::PostgresTest {
 protected:
  void SetUp() override {
    PostgresTest::SetUp();
    if (IsSkipped()) return;
    world_ = testing::WriteTestWorld(dir_.path());
    for (int u = 0; u < kUploaders + 1; ++u) {
      const std::string name = "user" + std::to_string(u);
      const testing::CliRun added =
          testing::RunRio10(dir_.path(), {"admin", "--db", uri_, "add-user", name});
      ASSERT_EQ(added.exit_code, 0) << added.errors;
      tokens_.push_back(added.output.substr(0, added.output.find('\n')));
    }
    // The last user signs in with a password (read from stdin by `admin set-password`).
    const std::string command = testing::ShellQuote(testing::Rio10Binary().string()) +
                                " admin --db " + testing::ShellQuote(uri_) + " set-password user" +
                                std::to_string(kUploaders) + " >/dev/null";
    std::FILE* pipe = popen(command.c_str(), "w");
    ASSERT_NE(pipe, nullptr);
    std::fprintf(pipe, "%s\n", kPassword);
    ASSERT_EQ(pclose(pipe), 0);
  }

  std::unique_ptr<ChildProcess> StartServe(int& port, std::vector<std::string> more = {}) {
    std::vector<std::string> args = {"serve",
                                     "--data",
                                     world_.data.string(),
                                     "--hidden-gt",
                                     world_.hidden.string(),
                                     "--db",
                                     uri_,
                                     "--port",
                                     "0",
                                     "--workers",
                                     "1",
                                     "--db-connections",
                                     "4",
                                     "--jobs-per-user",
                                     "1000",
                                     "--max-attempts",
                                     "50",
                                     "--lease-s",
                                     "3",
                                     "--quiet"};
    args.insert(args.end(), more.begin(), more.end());
    auto serve = std::make_unique<ChildProcess>(args, dir_ / "serve");
    const std::string found = serve->WaitForListeningPort(seconds(30));
    EXPECT_FALSE(found.empty()) << "rio10 serve did not start: " << serve->Stderr();
    port = found.empty() ? 1 : std::stoi(found);
    return serve;
  }

  std::int64_t Count(const std::string& sql) { return testing::QueryCount(uri_, sql); }

  testing::TempDir dir_;
  testing::TestWorld world_;
  std::vector<std::string> tokens_;
};

Answer AnswerOf(const std::string& what, Phase phase, const httplib::Result& res) {
  Answer a;
  a.what = what;
  a.phase = phase;
  if (!res) {
    a.transport_error = httplib::to_string(res.error());
    return a;
  }
  a.status = res->status;
  a.retry_after = res->get_header_value("Retry-After");
  a.body = res->body;
  return a;
}

// Signs in with the password: the pre-login CSRF token, then POST /api/v1/login.
std::vector<Answer> SignIn(httplib::Client& client, Phase phase, const std::string& name) {
  std::vector<Answer> answers;
  auto session = client.Get("/api/v1/session");
  answers.push_back(AnswerOf("GET /api/v1/session", phase, session));
  if (!session || session->status != 200) return answers;
  const Json info = Json::parse(session->body, nullptr, false);
  const std::string set_cookie = session->get_header_value("Set-Cookie");
  if (!info.is_object() || set_cookie.empty()) return answers;
  const std::string csrf = info.value("csrf_token", "");
  auto login =
      client.Post("/api/v1/login", {{"Cookie", set_cookie.substr(0, set_cookie.find(';'))}},
                  Json{{"name", name}, {"password", kPassword}, {"csrf_token", csrf}}.dump(),
                  "application/json");
  answers.push_back(AnswerOf("POST /api/v1/login", phase, login));
  return answers;
}

TEST_F(DatabaseRestartTest, RequestsDuringARestartAnswer503AndNothingIsLost) {
  int port = 0;
  std::unique_ptr<ChildProcess> serve = StartServe(port);
  ASSERT_GT(port, 1);

  std::atomic<Phase> phase{Phase::kBefore};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::vector<Answer> answers;
  std::map<std::int64_t, std::string> acknowledged;  // id -> method
  std::set<std::string> refused_methods;             // uploads answered 503
  const auto record = [&](const Answer& a) {
    const std::lock_guard<std::mutex> lock(mutex);
    answers.push_back(a);
  };
  const auto client_for = [&] {
    auto client = std::make_unique<httplib::Client>("127.0.0.1", port);
    client->set_connection_timeout(5, 0);
    client->set_read_timeout(30, 0);
    return client;
  };

  std::vector<std::thread> clients;
  for (int u = 0; u < kUploaders; ++u) {
    clients.emplace_back([&, u] {
      auto client = client_for();
      const httplib::Headers auth = {{"Authorization", "Bearer " + tokens_[u]}};
      for (int i = 0; !stop.load(); ++i) {
        const Phase now = phase.load();
        std::string method = "u";
        method.append(std::to_string(u)).append("-").append(std::to_string(i));
        // Each upload its own bytes: a stored file can be told from another.
        httplib::MultipartFormDataItems items = {
            {"file", testing::ValPrediction(world_, 0.001 * (u * 1000 + i + 1)), "pred.txt",
             "text/plain"},
            {"method", method, "", ""},
            {"split", "val", "", ""},
            {"public", "true", "", ""}};
        const Answer a =
            AnswerOf("upload " + method, now, client->Post("/api/v1/submissions", auth, items));
        record(a);
        if (a.status == 202) {
          const Json body = Json::parse(a.body, nullptr, false);
          const std::lock_guard<std::mutex> lock(mutex);
          if (body.is_object() && body.contains("id")) {
            acknowledged[body["id"].get<std::int64_t>()] = method;
          } else {
            ADD_FAILURE() << "a 202 without an id: " << a.body;
          }
        } else if (a.status == 503) {
          const std::lock_guard<std::mutex> lock(mutex);
          refused_methods.insert(method);
        }
        record(AnswerOf("GET /api/v1/submissions", phase.load(),
                        client->Get("/api/v1/submissions", auth)));
        std::this_thread::sleep_for(milliseconds(40));
      }
    });
  }
  clients.emplace_back([&] {
    auto client = client_for();
    while (!stop.load()) {
      record(AnswerOf("GET /api/v1/leaderboard", phase.load(),
                      client->Get("/api/v1/leaderboard?split=val")));
      std::this_thread::sleep_for(milliseconds(20));
    }
  });
  clients.emplace_back([&] {
    auto client = client_for();
    while (!stop.load()) {
      for (const Answer& a : SignIn(*client, phase.load(), "user" + std::to_string(kUploaders))) {
        record(a);
      }
      std::this_thread::sleep_for(milliseconds(100));
    }
  });

  const auto acknowledged_count = [&] {
    const std::lock_guard<std::mutex> lock(mutex);
    return acknowledged.size();
  };
  // Some uploads go through first, then the database is down for 2 s under the requests.
  for (int i = 0; i < 200 && acknowledged_count() < 3; ++i)
    std::this_thread::sleep_for(milliseconds(50));
  ASSERT_TRUE(cluster_->Stop());
  phase.store(Phase::kOutage);
  std::this_thread::sleep_for(seconds(2));
  phase.store(Phase::kAfter);
  ASSERT_TRUE(cluster_->Start());
  // Bounded recovery: uploads succeed again within 30 s (at most a few hundred tries).
  const std::size_t before_recovery = acknowledged_count();
  for (int i = 0; i < 600 && acknowledged_count() < before_recovery + 2 * kUploaders; ++i) {
    std::this_thread::sleep_for(milliseconds(50));
  }
  std::this_thread::sleep_for(seconds(1));
  stop.store(true);
  for (std::thread& client : clients) client.join();

  ASSERT_TRUE(serve->running()) << "rio10 serve died: " << serve->Stderr();
  int outage_answers = 0, outage_503 = 0;
  std::map<std::string, int> ok_after;  // request kind -> successes after the restart
  for (const Answer& a : answers) {
    const bool success = a.status >= 200 && a.status < 300;
    EXPECT_TRUE(success || IsRetryable503(a)) << Describe(a);
    if (a.phase == Phase::kOutage) {
      ++outage_answers;
      if (a.status == 503) ++outage_503;
    }
    if (a.phase == Phase::kAfter && success) ++ok_after[a.what.substr(0, a.what.find(" u"))];
  }
  std::map<std::string, int> tally;  // "phase kind status" -> answers (printed for the log)
  for (const Answer& a : answers) {
    ++tally[std::to_string(static_cast<int>(a.phase)) + " " + a.what.substr(0, a.what.find(" u")) +
            " " + std::to_string(a.status)];
  }
  for (const auto& [key, n] : tally) std::printf("phase/request/status %s: %d\n", key.c_str(), n);
  // The outage was seen by the clients (database calls answered 503), and every kind of
  // request works again afterwards on the same serve process.
  EXPECT_GT(outage_answers, 0);
  EXPECT_GT(outage_503, 0);
  for (const char* kind : {"upload", "GET /api/v1/submissions", "GET /api/v1/leaderboard",
                           "GET /api/v1/session", "POST /api/v1/login"}) {
    EXPECT_GT(ok_after[kind], 0) << kind << " never succeeded after the restart";
  }
  EXPECT_GE(acknowledged.size(), before_recovery + 2 * kUploaders)
      << "uploads did not succeed again after the restart";

  // Every acknowledged upload is stored under its id and method, and gets scored; no upload
  // answered 503 left a submission behind.
  Expected<sql::Database> db = OpenLeaderboardDatabase(uri_);
  ASSERT_TRUE(db.ok()) << db.message();
  EXPECT_EQ(Count("SELECT COUNT(*) FROM submissions"),
            static_cast<std::int64_t>(acknowledged.size()));
  for (const auto& [id, method] : acknowledged) {
    sql::Query row(db->Prepare("SELECT method FROM submissions WHERE id = ?1"));
    row.Bind(1, id);
    Expected<bool> found = row.Step();
    ASSERT_TRUE(found.ok()) << found.message();
    ASSERT_TRUE(*found) << "acknowledged submission " << id << " (" << method << ") is lost";
    EXPECT_EQ(row.GetString(0), method);
  }
  for (const std::string& method : refused_methods) {
    EXPECT_EQ(Count("SELECT COUNT(*) FROM submissions WHERE method = '" + method + "'"), 0)
        << "upload " << method << " was answered 503 but stored";
  }
  // Upload bytes no submission refers to (stored, then the enqueue failed): printed, not
  // refused; they are content-addressed, so a retry of the same file reuses them.
  std::printf("upload bytes without a submission: %lld\n",
              static_cast<long long>(Count("SELECT COUNT(*) FROM uploads u WHERE NOT EXISTS "
                                           "(SELECT 1 FROM submissions s WHERE "
                                           "s.content_sha256 = u.content_sha256)")));
  const auto settle = std::chrono::steady_clock::now() + seconds(120);
  while (Count("SELECT COUNT(*) FROM submissions WHERE status IN ('queued', 'running')") != 0 &&
         std::chrono::steady_clock::now() < settle) {
    std::this_thread::sleep_for(milliseconds(200));
  }
  EXPECT_EQ(Count("SELECT COUNT(*) FROM submissions WHERE status = 'finished' AND "
                  "(SELECT COUNT(*) FROM results r WHERE r.submission_id = submissions.id) = 1"),
            static_cast<std::int64_t>(acknowledged.size()))
      << "every acknowledged upload is scored exactly once";
  EXPECT_TRUE(serve->running()) << serve->Stderr();
}

// A statement that waits for a lock another connection holds ends at the statement timeout:
// a clear error, the connection still usable, no hang.
TEST_F(DatabaseRestartTest, AStatementBlockedByALockEndsAtTheStatementTimeout) {
  Expected<sql::Database> holder = OpenLeaderboardDatabase(uri_);
  ASSERT_TRUE(holder.ok()) << holder.message();
  LeaderboardDbOptions short_timeout;
  short_timeout.statement_timeout = milliseconds(300);
  Expected<sql::Database> waiter = OpenLeaderboardDatabase(uri_, short_timeout);
  ASSERT_TRUE(waiter.ok()) << waiter.message();
  ASSERT_TRUE(holder->Exec("BEGIN; LOCK TABLE users IN ACCESS EXCLUSIVE MODE").ok());
  const auto started = std::chrono::steady_clock::now();
  const Expected<std::int64_t> blocked = sql::QueryInt64(*waiter, "SELECT COUNT(*) FROM users");
  const auto waited = std::chrono::steady_clock::now() - started;
  ASSERT_FALSE(blocked.ok());
  EXPECT_NE(blocked.message().find("statement timeout"), std::string::npos) << blocked.message();
  EXPECT_LT(waited, seconds(20)) << "the statement waited for the lock instead of timing out";
  EXPECT_FALSE(waiter->Broken());
  ASSERT_TRUE(holder->Exec("COMMIT").ok());
  const Expected<std::int64_t> after = sql::QueryInt64(*waiter, "SELECT COUNT(*) FROM users");
  ASSERT_TRUE(after.ok()) << after.message();
  EXPECT_EQ(*after, kUploaders + 1);
}

// The same through `rio10 serve --db-statement-timeout-ms`: a request whose statement waits for
// the lock answers 503 with Retry-After once the timeout cancels it, and works after the lock.
TEST_F(DatabaseRestartTest, ARequestBlockedByALockAnswers503AtTheStatementTimeout) {
  int port = 0;
  std::unique_ptr<ChildProcess> serve = StartServe(port, {"--db-statement-timeout-ms", "300"});
  ASSERT_GT(port, 1);
  httplib::Client client("127.0.0.1", port);
  client.set_read_timeout(20, 0);
  const httplib::Headers auth = {{"Authorization", "Bearer " + tokens_[0]}};
  auto before = client.Get("/api/v1/submissions", auth);
  ASSERT_TRUE(before);
  ASSERT_EQ(before->status, 200) << before->body;

  Expected<sql::Database> holder = OpenLeaderboardDatabase(uri_);
  ASSERT_TRUE(holder.ok()) << holder.message();
  ASSERT_TRUE(holder->Exec("BEGIN; LOCK TABLE users, api_tokens IN ACCESS EXCLUSIVE MODE").ok());
  const Answer blocked =
      AnswerOf("GET /api/v1/submissions", Phase::kOutage, client.Get("/api/v1/submissions", auth));
  EXPECT_TRUE(IsRetryable503(blocked)) << Describe(blocked);
  EXPECT_NE(blocked.body.find("statement timeout"), std::string::npos) << blocked.body;
  ASSERT_TRUE(holder->Exec("COMMIT").ok());
  auto after = client.Get("/api/v1/submissions", auth);
  ASSERT_TRUE(after);
  EXPECT_EQ(after->status, 200) << after->body;
  EXPECT_TRUE(serve->running()) << serve->Stderr();
}

}  // namespace
}  // namespace rio10
