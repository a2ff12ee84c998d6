// Who is calling (docs/API.md, "Authentication"): a Bearer token or the session cookie, with
// the CSRF token for cookie writes. Every route authenticates through Authenticate, so a bad
// token gets the same 401 `invalid_token` everywhere and is never treated as anonymous.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "server/accounts.h"
#include "submissions/sql_db.h"

namespace httplib {
struct Request;
struct Response;
}  // namespace httplib

namespace rio10 {

inline constexpr const char* kSessionCookie = "rio10_session";
inline constexpr const char* kAnonCsrfCookie = "rio10_csrf";  // the pre-login CSRF token

struct Caller {
  User user;
  bool via_session = false;
  std::string csrf_token;  // of the session
};

enum class Access {
  kAnyone,     // anonymous callers allowed
  kUser,       // a signed-in user
  kUserWrite,  // a signed-in user; cookie callers must send the session's CSRF token
};

struct AuthOutcome {
  std::optional<Caller> caller;  // none: anonymous (only with Access::kAnyone)
  bool refused = false;          // the answer (401, 403 or 503) is set in the response
};

// `form_csrf`: the csrf_token form field, used when there is no X-CSRF-Token header.
AuthOutcome Authenticate(const httplib::Request& req, httplib::Response& res, sql::Database& db,
                         Access access, std::string_view form_csrf = {});

// Before routing, so routes that do not authenticate (the board, /healthz, the pages, the
// login) refuse it too: true, with the 401 `invalid_token` (or 503) set, when an Authorization
// header is present and names no valid token (another scheme, no token, repeated, mistyped,
// revoked; httplib drops a header with an empty value).
bool RefuseInvalidAuthorization(const httplib::Request& req, httplib::Response& res,
                                sql::Database& db);

// "; Path=/; HttpOnly; SameSite=Strict; Max-Age=N" (+ "; Secure").
std::string CookieFlags(std::int64_t max_age_s, bool secure);

}  // namespace rio10
