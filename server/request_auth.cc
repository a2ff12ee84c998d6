#include "server/request_auth.h"

#include <strings.h>

#include "server/http_answers.h"
#include "server/http_request.h"
#include "server/unix_time.h"
#include "submissions/crypto.h"

#include "server/http.h"

namespace rio10 {
namespace {

// The caller from the Authorization header or the session cookie; nullopt when anonymous.
// `bad_token`: an Authorization header that names no enabled user's unrevoked token.
struct Identity {
  std::optional<Caller> caller;
  bool bad_token = false;
};

// The user of a `Bearer` token (the scheme is case-insensitive, RFC 9110 11.1); nullopt for
// anything else: another scheme, no token, a repeated header, a mistyped or revoked token.
Expected<std::optional<User>> TokenUser(const httplib::Request& req, sql::Database& db) {
  if (req.get_header_value_count("Authorization") != 1) return std::optional<User>();
  const std::string authorization = req.get_header_value("Authorization");
  constexpr std::string_view kScheme = "bearer ";
  if (authorization.size() <= kScheme.size() ||
      strncasecmp(authorization.c_str(), kScheme.data(), kScheme.size()) != 0) {
    return std::optional<User>();
  }
  return AuthenticateToken(db, std::string_view(authorization).substr(kScheme.size()));
}

Expected<Identity> Identify(const httplib::Request& req, sql::Database& db) {
  if (req.has_header("Authorization")) {
    Expected<std::optional<User>> user = TokenUser(req, db);
    if (!user.ok()) return user.error();
    if (!user->has_value()) return Identity{std::nullopt, true};
    return Identity{Caller{**user, false, ""}, false};
  }
  const auto cookies = ParseCookies(req);
  const auto session_cookie = cookies.find(kSessionCookie);
  if (session_cookie == cookies.end()) return Identity{};
  Expected<std::optional<Session>> session =
      LookupSession(db, session_cookie->second, NowSeconds());
  if (!session.ok()) return session.error();
  if (!session->has_value()) return Identity{};
  return Identity{Caller{(*session)->user, true, (*session)->csrf_token}, false};
}

AuthOutcome Refuse(httplib::Response& res, int status, std::string_view code,
                   std::string_view message) {
  SendError(res, status, code, message);
  return AuthOutcome{std::nullopt, true};
}

AuthOutcome RefuseInvalidToken(httplib::Response& res) {
  return Refuse(res, 401, "invalid_token",
                "the API token is not valid (revoked, mistyped or the account is disabled); "
                "send `Authorization: Bearer rio10_...` with the token `rio10 admin` printed");
}

}  // namespace

AuthOutcome Authenticate(const httplib::Request& req, httplib::Response& res, sql::Database& db,
                         Access access, std::string_view form_csrf) {
  Expected<Identity> identity = Identify(req, db);
  if (DatabaseFailed(res, identity)) return AuthOutcome{std::nullopt, true};
  if (identity->bad_token) return RefuseInvalidToken(res);
  std::optional<Caller>& caller = identity->caller;
  if (access == Access::kAnyone) return AuthOutcome{std::move(caller), false};
  if (!caller) {
    return Refuse(res, 401, "unauthorized",
                  "sign in at /login or send `Authorization: Bearer TOKEN`");
  }
  if (access == Access::kUserWrite && caller->via_session) {
    std::string sent = req.get_header_value("X-CSRF-Token");
    if (sent.empty()) sent = form_csrf;
    if (!SecretsEqual(sent, caller->csrf_token)) {
      return Refuse(res, 403, "csrf_failed",
                    "missing or wrong CSRF token: reload the page and submit the form again");
    }
  }
  return AuthOutcome{std::move(caller), false};
}

bool RefuseInvalidAuthorization(const httplib::Request& req, httplib::Response& res,
                                sql::Database& db) {
  if (!req.has_header("Authorization")) return false;
  const Expected<std::optional<User>> user = TokenUser(req, db);
  if (DatabaseFailed(res, user)) return true;
  if (user->has_value()) return false;
  RefuseInvalidToken(res);
  return true;
}

std::string CookieFlags(std::int64_t max_age_s, bool secure) {
  return "; Path=/; HttpOnly; SameSite=Strict; Max-Age=" + std::to_string(max_age_s) +
         (secure ? "; Secure" : "");
}

}  // namespace rio10
