// Web sessions (docs/API.md, "Sessions"): GET /api/v1/session, POST /api/v1/login (CSRF
// double submit, the LoginLimiter), POST /api/v1/logout.
#include <algorithm>
#include <string>

#include "server/http_answers.h"
#include "server/http_request.h"
#include "server/request_auth.h"
#include "server/routes.h"
#include "server/server_state.h"
#include "server/unix_time.h"
#include "submissions/crypto.h"

#include "server/http.h"

namespace rio10 {
namespace {

using Json = nlohmann::json;

void SessionInfo(ServerState& state, const httplib::Request& req, httplib::Response& res) {
  std::optional<DbPool::Lease> db = state.Db(res);
  if (!db) return;
  const AuthOutcome auth = Authenticate(req, res, **db, Access::kAnyone);
  if (auth.refused) return;
  if (auth.caller) {
    SendJson(res, 200, {{"user", auth.caller->user.name}, {"csrf_token", auth.caller->csrf_token}});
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
    res.set_header("Set-Cookie", std::string(kAnonCsrfCookie) + "=" + token +
                                     CookieFlags(3600, state.options.secure_cookies));
  }
  SendJson(res, 200, {{"user", nullptr}, {"csrf_token", token}});
}

struct LoginForm {
  std::string name;
  std::string password;
  std::string csrf;
};

LoginForm LoginFormOf(const httplib::Request& req) {
  LoginForm form;
  if (req.get_header_value("Content-Type").rfind("application/json", 0) == 0) {
    const Json body = Json::parse(req.body, nullptr, false);
    if (body.is_object()) {
      form.name = body.value("name", "");
      form.password = body.value("password", "");
      form.csrf = body.value("csrf_token", "");
    }
  } else {
    form.name = req.get_param_value("name");
    form.password = req.get_param_value("password");
    form.csrf = req.get_param_value("csrf_token");
  }
  if (form.csrf.empty()) form.csrf = req.get_header_value("X-CSRF-Token");
  return form;
}

void Login(ServerState& state, const httplib::Request& req, httplib::Response& res) {
  const LoginForm form = LoginFormOf(req);
  const auto cookies = ParseCookies(req);
  const auto expected = cookies.find(kAnonCsrfCookie);
  if (expected == cookies.end() || !SecretsEqual(expected->second, form.csrf)) {
    SendError(res, 403, "csrf_failed",
              "missing or wrong CSRF token: reload the login page and try again");
    return;
  }
  const std::int64_t now = NowSeconds();
  const std::string name_key = "name:" + form.name;
  const std::string addr_key = "addr:" + req.remote_addr;
  LoginLimiter& limiter = *state.login_limiter;
  const std::int64_t wait =
      std::max(limiter.BlockedFor(name_key, now), limiter.BlockedFor(addr_key, now));
  if (wait > 0) {
    res.set_header("Retry-After", std::to_string(wait));
    SendError(res, 429, "too_many_login_attempts",
              "too many failed sign-ins; try again in " + std::to_string(wait) + " s");
    return;
  }
  std::optional<DbPool::Lease> db = state.Db(res);
  if (!db) return;
  const Expected<std::optional<User>> user = VerifyPassword(**db, form.name, form.password);
  if (DatabaseFailed(res, user)) return;
  if (!user->has_value()) {
    limiter.RecordFailure(name_key, now);
    limiter.RecordFailure(addr_key, now);
    SendError(res, 401, "bad_credentials", "wrong user name or password");
    return;
  }
  limiter.Clear(name_key);
  const Expected<Session> session =
      CreateSession(**db, **user, now, state.options.session_lifetime_s);
  if (DatabaseFailed(res, session)) return;
  res.set_header("Set-Cookie",
                 std::string(kSessionCookie) + "=" + session->cookie_value +
                     CookieFlags(state.options.session_lifetime_s, state.options.secure_cookies));
  SendJson(res, 200, {{"user", (*user)->name}, {"csrf_token", session->csrf_token}});
}

void Logout(ServerState& state, const httplib::Request& req, httplib::Response& res) {
  std::optional<DbPool::Lease> db = state.Db(res);
  if (!db) return;
  if (Authenticate(req, res, **db, Access::kUserWrite).refused) return;
  const auto cookies = ParseCookies(req);
  const auto found = cookies.find(kSessionCookie);
  if (found != cookies.end()) (void)DeleteSession(**db, found->second);
  res.set_header("Set-Cookie",
                 std::string(kSessionCookie) + "=" + CookieFlags(0, state.options.secure_cookies));
  res.status = 204;
}

}  // namespace

void AddSessionRoutes(httplib::Server& http, ServerState& state) {
  http.Get("/api/v1/session", WithState(state, SessionInfo));
  http.Post("/api/v1/login", WithState(state, Login));
  http.Post("/api/v1/logout", WithState(state, Logout));
}

}  // namespace rio10
