// Authenticate on hand-built requests against a real database (an SQLite file and a fresh
// PostgreSQL database): the one path every route uses for tokens, session cookies and CSRF
// (docs/API.md, "Authentication").
#include "server/request_auth.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "submissions/leaderboard_db.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/leaderboard_backend_test.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/temp_dir.h"

#include "server/http.h"

namespace rio10 {
namespace {

using Json = nlohmann::json;

class RequestAuthTest : public testing::LeaderboardBackendTest {
 protected:
  void SetUp() override {
    LeaderboardBackendTest::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    Expected<NewToken> ann = AddUser(*db_, "ann", 0);
    ASSERT_TRUE(ann.ok()) << ann.message();
    token_ = ann->token;
    Expected<Session> session = CreateSession(*db_, ann->user, 0, 4'000'000'000);
    ASSERT_TRUE(session.ok()) << session.message();
    session_ = *session;
  }
  static httplib::Request With(const std::string& header, const std::string& value) {
    httplib::Request req;
    if (!header.empty()) req.headers.emplace(header, value);
    return req;
  }
  httplib::Request WithSession() const {
    return With("Cookie",
                "theme=dark; " + std::string(kSessionCookie) + "=" + session_.cookie_value);
  }
  static std::string CodeOf(const httplib::Response& res) {
    return Json::parse(res.body)["error"]["code"].get<std::string>();
  }

  std::string token_;
  Session session_;
};

TEST_P(RequestAuthTest, ATokenOrASessionNamesTheCaller) {
  httplib::Response res;
  const AuthOutcome by_token =
      Authenticate(With("Authorization", "Bearer " + token_), res, *db_, Access::kUserWrite);
  ASSERT_FALSE(by_token.refused) << res.body;
  EXPECT_EQ(by_token.caller->user.name, "ann");
  EXPECT_FALSE(by_token.caller->via_session);  // tokens need no CSRF token
  const AuthOutcome by_cookie = Authenticate(WithSession(), res, *db_, Access::kUser);
  ASSERT_FALSE(by_cookie.refused) << res.body;
  EXPECT_TRUE(by_cookie.caller->via_session);
  EXPECT_EQ(by_cookie.caller->csrf_token, session_.csrf_token);
}

TEST_P(RequestAuthTest, ABadTokenIsRefusedEvenWhereAnonymousCallersAreWelcome) {
  for (const std::string& header : {std::string("Bearer rio10_") + std::string(64, '0'),
                                    std::string("Basic YW5uOng="), "Bearer " + token_ + "x"}) {
    for (const Access access : {Access::kAnyone, Access::kUser, Access::kUserWrite}) {
      httplib::Response res;
      const AuthOutcome outcome = Authenticate(With("Authorization", header), res, *db_, access);
      EXPECT_TRUE(outcome.refused) << header;
      EXPECT_EQ(res.status, 401);
      EXPECT_EQ(CodeOf(res), "invalid_token");
    }
  }
}

TEST_P(RequestAuthTest, AnonymousCallersPassOnlyWhereAllowed) {
  httplib::Response res;
  const AuthOutcome anyone = Authenticate(With("", ""), res, *db_, Access::kAnyone);
  EXPECT_FALSE(anyone.refused);
  EXPECT_FALSE(anyone.caller);
  EXPECT_TRUE(res.body.empty());
  const AuthOutcome user = Authenticate(With("", ""), res, *db_, Access::kUser);
  EXPECT_TRUE(user.refused);
  EXPECT_EQ(res.status, 401);
  EXPECT_EQ(CodeOf(res), "unauthorized");
  // An unknown session cookie is anonymous, not an error.
  httplib::Response stale;
  const AuthOutcome unknown =
      Authenticate(With("Cookie", std::string(kSessionCookie) + "=" + std::string(64, 'a')), stale,
                   *db_, Access::kAnyone);
  EXPECT_FALSE(unknown.refused);
  EXPECT_FALSE(unknown.caller);
}

TEST_P(RequestAuthTest, CookieWritesNeedTheSessionsCsrfToken) {
  httplib::Response res;
  EXPECT_TRUE(Authenticate(WithSession(), res, *db_, Access::kUserWrite).refused);
  EXPECT_EQ(res.status, 403);
  EXPECT_EQ(CodeOf(res), "csrf_failed");
  httplib::Response wrong;
  EXPECT_TRUE(
      Authenticate(WithSession(), wrong, *db_, Access::kUserWrite, std::string(64, 'f')).refused);
  httplib::Response form;
  EXPECT_FALSE(
      Authenticate(WithSession(), form, *db_, Access::kUserWrite, session_.csrf_token).refused);
  httplib::Request header = WithSession();
  header.headers.emplace("X-CSRF-Token", session_.csrf_token);
  httplib::Response ok;
  EXPECT_FALSE(Authenticate(header, ok, *db_, Access::kUserWrite).refused);
}

RIO10_INSTANTIATE_BACKENDS(RequestAuthTest);

TEST(CookieFlags, AreStrictAndSecureOnRequest) {
  EXPECT_EQ(CookieFlags(60, false), "; Path=/; HttpOnly; SameSite=Strict; Max-Age=60");
  EXPECT_EQ(CookieFlags(0, true), "; Path=/; HttpOnly; SameSite=Strict; Max-Age=0; Secure");
}

}  // namespace
}  // namespace rio10
