// Accounts of the leaderboard: users, API tokens, web passwords and sessions, stored in the
// leaderboard database (schemas/migrations/0001_initial.sql).
//   - API tokens: "rio10_" + 64 hex digits from randombytes_buf; only their SHA-256 is kept,
//     so a leaked database does not leak usable tokens. Shown once by AddUser/ResetToken.
//   - Passwords: libsodium crypto_pwhash_str (argon2id, interactive limits).
//   - Sessions: a random cookie value (stored hashed) and a CSRF token per session.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "metrics/base/expected.h"
#include "submissions/sql_db.h"

namespace rio10 {

struct User {
  std::int64_t id = 0;
  std::string name;
  bool disabled = false;
  bool has_password = false;
  std::int64_t created_at = 0;
};

// 1..40 characters of [A-Za-z0-9_.-], starting with a letter or digit.
bool IsValidUserName(std::string_view name);

struct NewToken {
  User user;
  std::string token;  // the secret, shown once
};

Expected<NewToken> AddUser(sql::Database& db, std::string_view name, std::int64_t now_s);
// Revokes every token of the user and issues a new one.
Expected<NewToken> ResetToken(sql::Database& db, std::string_view name, std::int64_t now_s);
// Refuses tokens, sessions and logins from then on (submissions stay).
Status DisableUser(sql::Database& db, std::string_view name);
Expected<std::vector<User>> ListUsers(sql::Database& db);
// Passwords of 8..256 bytes.
Status SetPassword(sql::Database& db, std::string_view name, std::string_view password);

// The enabled user owning an unrevoked token, or nullopt.
Expected<std::optional<User>> AuthenticateToken(sql::Database& db, std::string_view token);
// The enabled user with that name and password, or nullopt (also for unknown names: the
// same work is done so timing does not tell which).
Expected<std::optional<User>> VerifyPassword(sql::Database& db, std::string_view name,
                                             std::string_view password);

struct Session {
  User user;
  std::string cookie_value;  // only set by CreateSession
  std::string csrf_token;
  std::int64_t expires_at = 0;
};

Expected<Session> CreateSession(sql::Database& db, const User& user, std::int64_t now_s,
                                std::int64_t lifetime_s);
Expected<std::optional<Session>> LookupSession(sql::Database& db, std::string_view cookie_value,
                                               std::int64_t now_s);
Status DeleteSession(sql::Database& db, std::string_view cookie_value);

}  // namespace rio10
