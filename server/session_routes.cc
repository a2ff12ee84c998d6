// Web sessions (docs/API.md, "Sessions"): GET /api/v1/session, POST /api/v1/login (CSRF
// double submit, the LoginLimiter), POST /api/v1/logout.
#include <string>
#include <vector>

#include "server/accounts.h"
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
  std::string bad_field;  // a JSON member that is not a string
};

// The fields from the body only (JSON or a urlencoded form) and the X-CSRF-Token header:
// httplib mixes the query string into the form's parameters, and a token or password in a
// URL ends up in logs, history and Referer headers.
LoginForm LoginFormOf(const httplib::Request& req) {
  LoginForm form;
  const std::string type = req.get_header_value("Content-Type");
  if (type.rfind("application/json", 0) == 0) {
    const Json body = Json::parse(req.body, nullptr, false);
    if (body.is_object()) {
      const auto text = [&body, &form](const char* key) {
        const auto found = body.find(key);
        if (found == body.end()) return std::string();
        if (!found->is_string()) form.bad_field = key;
        return found->is_string() ? found->get<std::string>() : std::string();
      };
      form.name = text("name");
      form.password = text("password");
      form.csrf = text("csrf_token");
    }
  } else if (type.rfind("application/x-www-form-urlencoded", 0) == 0) {
    httplib::Params fields;
    httplib::detail::parse_query_text(req.body, fields);
    const auto field = [&fields](const char* name) {
      const auto found = fields.find(name);
      return found == fields.end() ? std::string() : found->second;
    };
    form.name = field("name");
    form.password = field("password");
    form.csrf = field("csrf_token");
  }
  if (form.csrf.empty()) form.csrf = req.get_header_value("X-CSRF-Token");
  return form;
}

void SendLoginRefusal(httplib::Response& res, const LoginLimiter::Admission& admission) {
  const std::string wait = std::to_string(admission.retry_after_s);
  res.set_header("Retry-After", wait);
  if (admission.busy) {
    SendError(res, 503, "server_busy",
              "too many sign-ins are being checked right now; try again in " + wait + " s");
  } else {
    SendError(res, 429, "too_many_login_attempts",
              "too many sign-ins (failed or in progress) for this name or address; try again in " +
                  wait + " s");
  }
}

void Login(ServerState& state, const httplib::Request& req, httplib::Response& res) {
  const LoginForm form = LoginFormOf(req);
  if (!form.bad_field.empty()) {
    SendError(res, 400, "bad_field", "`" + form.bad_field + "` must be a JSON string");
    return;
  }
  const auto cookies = ParseCookies(req);
  const auto expected = cookies.find(kAnonCsrfCookie);
  if (expected == cookies.end() || !SecretsEqual(expected->second, form.csrf)) {
    SendError(res, 403, "csrf_failed",
              "missing or wrong CSRF token: reload the login page and try again");
    return;
  }
  const std::int64_t now = NowSeconds();
  // No account has a name outside the rules (a public rule: telling it reveals nothing), so
  // such a name costs no password check and no key of its own: only the address counts it.
  const bool possible_name = IsValidUserName(form.name);
  std::vector<std::string> keys = {"addr:" + ClientAddress(req, state.options.behind_proxy)};
  if (possible_name) keys.insert(keys.begin(), "name:" + form.name);  // the account first
  LoginLimiter::Admission admission = state.login_limiter->Admit(keys, now);
  if (!admission.attempt) {
    SendLoginRefusal(res, admission);
    return;
  }
  LoginLimiter::Attempt& attempt = *admission.attempt;
  std::optional<DbPool::Lease> db = state.Db(res);
  if (!db) return;
  const Expected<std::optional<User>> user = possible_name
                                                 ? VerifyPassword(**db, form.name, form.password)
                                                 : Expected<std::optional<User>>(std::nullopt);
  if (DatabaseFailed(res, user)) return;
  if (!user->has_value()) {
    attempt.Failed(now);
    SendError(res, 401, "bad_credentials", "wrong user name or password");
    return;
  }
  attempt.Succeeded();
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
