#include "server/accounts.h"

#include <sodium.h>

#include "submissions/crypto.h"

namespace rio10 {
namespace {

using sql::Query;

constexpr const char* kUserColumns =
    "SELECT id, name, disabled, password_hash IS NOT NULL, created_at FROM users ";

User ReadUser(const Query& query) {
  User user;
  user.id = query.GetInt64(0);
  user.name = query.GetString(1);
  user.disabled = query.GetInt64(2) != 0;
  user.has_password = query.GetInt64(3) != 0;
  user.created_at = query.GetInt64(4);
  return user;
}

Expected<std::optional<User>> FindUser(sql::Database& db, std::string_view name) {
  Query query(db.Prepare(std::string(kUserColumns) + "WHERE name = ?1"));
  query.Bind(1, name);
  Expected<bool> row = query.Step();
  if (!row.ok()) return row.error();
  if (!*row) return std::optional<User>();
  return std::optional<User>(ReadUser(query));
}

Error UserExists(std::string_view name) {
  std::string message = "a user named '";
  message.append(name).append("' already exists (use reset-token for a new token)");
  return Error{std::move(message)};
}

Error NoSuchUser(std::string_view name) {
  std::string message = "no user named '";
  message.append(name).append("' (see `rio10 admin list`)");
  return Error{std::move(message)};
}

Expected<std::string> IssueToken(sql::Database& db, std::int64_t user_id, std::int64_t now_s) {
  std::string token = "rio10_";
  token.append(RandomHexToken(32));
  Query insert(
      db.Prepare("INSERT INTO api_tokens (user_id, token_sha256, created_at) VALUES (?1, ?2, ?3)"));
  insert.Bind(1, user_id).Bind(2, Sha256Hex(token)).Bind(3, now_s);
  Status inserted = insert.Run();
  if (!inserted.ok()) return inserted.error();
  return token;
}

}  // namespace

bool IsValidUserName(std::string_view name) {
  if (name.empty() || name.size() > 40) return false;
  auto alnum = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
  };
  if (!alnum(name[0])) return false;
  for (char c : name) {
    if (!alnum(c) && c != '_' && c != '.' && c != '-') return false;
  }
  return true;
}

Expected<NewToken> AddUser(sql::Database& db, std::string_view name, std::int64_t now_s) {
  if (!IsValidUserName(name)) {
    std::string message = "user name '";
    message.append(name).append(
        "' is not allowed: use 1-40 letters, digits, '_', '.' or '-', starting with a letter "
        "or digit");
    return Error{std::move(message)};
  }
  Expected<sql::Transaction> tx = sql::Transaction::Begin(db, sql::Transaction::Mode::kImmediate);
  if (!tx.ok()) return tx.error();
  Expected<std::optional<User>> existing = FindUser(db, name);
  if (!existing.ok()) return existing.error();
  if (existing->has_value()) return UserExists(name);
  NewToken result;
  {
    Query insert(db.Prepare("INSERT INTO users (name, created_at) VALUES (?1, ?2) RETURNING id"));
    insert.Bind(1, name).Bind(2, now_s);
    Expected<bool> row = insert.Step();
    // PostgreSQL: a concurrent AddUser of the name committed after our FindUser.
    if (!row.ok() && insert.ViolatedUnique()) return UserExists(name);
    if (!row.ok()) return row.error();
    result.user.id = insert.GetInt64(0);
  }
  result.user.name = std::string(name);
  result.user.created_at = now_s;
  Expected<std::string> token = IssueToken(db, result.user.id, now_s);
  if (!token.ok()) return token.error();
  result.token = std::move(*token);
  Status committed = tx->Commit();
  if (!committed.ok()) return committed.error();
  return result;
}

namespace {

// Every web session of the user ends: after new credentials or a disable, log in again.
Status EndSessionsOf(sql::Database& db, std::int64_t user_id) {
  Query drop(db.Prepare("DELETE FROM sessions WHERE user_id = ?1"));
  drop.Bind(1, user_id);
  return drop.Run();
}

}  // namespace

Expected<NewToken> ResetToken(sql::Database& db, std::string_view name, std::int64_t now_s) {
  Expected<sql::Transaction> tx = sql::Transaction::Begin(db, sql::Transaction::Mode::kImmediate);
  if (!tx.ok()) return tx.error();
  Expected<std::optional<User>> user = FindUser(db, name);
  if (!user.ok()) return user.error();
  if (!user->has_value()) return NoSuchUser(name);
  Query revoke(db.Prepare(
      "UPDATE api_tokens SET revoked_at = ?2 WHERE user_id = ?1 AND revoked_at IS NULL"));
  revoke.Bind(1, (*user)->id).Bind(2, now_s);
  Status revoked = revoke.Run();
  if (!revoked.ok()) return revoked.error();
  if (Status ended = EndSessionsOf(db, (*user)->id); !ended.ok()) return ended.error();
  Expected<std::string> token = IssueToken(db, (*user)->id, now_s);
  if (!token.ok()) return token.error();
  Status committed = tx->Commit();
  if (!committed.ok()) return committed.error();
  return NewToken{**user, std::move(*token)};
}

Status DisableUser(sql::Database& db, std::string_view name) {
  Query query(db.Prepare("UPDATE users SET disabled = 1 WHERE name = ?1"));
  query.Bind(1, name);
  Status run = query.Run();
  if (!run.ok()) return run;
  if (query.Changes() == 0) return NoSuchUser(name);
  Expected<std::optional<User>> user = FindUser(db, name);
  if (!user.ok()) return user.error();
  return EndSessionsOf(db, (*user)->id);
}

Expected<std::vector<User>> ListUsers(sql::Database& db) {
  Query query(db.Prepare(std::string(kUserColumns) + "ORDER BY name"));
  std::vector<User> users;
  while (true) {
    Expected<bool> row = query.Step();
    if (!row.ok()) return row.error();
    if (!*row) break;
    users.push_back(ReadUser(query));
  }
  return users;
}

Status SetPassword(sql::Database& db, std::string_view name, std::string_view password) {
  EnsureSodium();
  if (password.size() < 8 || password.size() > 256) {
    return Error{"the password must have 8 to 256 bytes"};
  }
  std::string hash(crypto_pwhash_STRBYTES, '\0');
  if (crypto_pwhash_str(hash.data(), password.data(), password.size(),
                        crypto_pwhash_OPSLIMIT_INTERACTIVE,
                        crypto_pwhash_MEMLIMIT_INTERACTIVE) != 0) {
    return Error{"out of memory while hashing the password"};
  }
  hash.resize(std::char_traits<char>::length(hash.c_str()));
  Query query(db.Prepare("UPDATE users SET password_hash = ?2 WHERE name = ?1"));
  query.Bind(1, name).Bind(2, hash);
  Status run = query.Run();
  if (!run.ok()) return run;
  if (query.Changes() == 0) return NoSuchUser(name);
  Expected<std::optional<User>> user = FindUser(db, name);
  if (!user.ok()) return user.error();
  return EndSessionsOf(db, (*user)->id);
}

Expected<std::optional<User>> AuthenticateToken(sql::Database& db, std::string_view token) {
  if (token.size() != 70 || token.substr(0, 6) != "rio10_") return std::optional<User>();
  Query query(
      db.Prepare("SELECT u.id, u.name, u.disabled, u.password_hash IS NOT NULL, u.created_at "
                 "FROM api_tokens t JOIN users u ON u.id = t.user_id "
                 "WHERE t.token_sha256 = ?1 AND t.revoked_at IS NULL AND u.disabled = 0"));
  query.Bind(1, Sha256Hex(token));
  Expected<bool> row = query.Step();
  if (!row.ok()) return row.error();
  if (!*row) return std::optional<User>();
  return std::optional<User>(ReadUser(query));
}

Expected<std::optional<User>> VerifyPassword(sql::Database& db, std::string_view name,
                                             std::string_view password) {
  EnsureSodium();
  std::optional<User> found;
  std::string hash;
  {
    Query query(
        db.Prepare("SELECT id, name, disabled, password_hash IS NOT NULL, created_at, "
                   "password_hash FROM users WHERE name = ?1"));
    query.Bind(1, name);
    Expected<bool> row = query.Step();
    if (!row.ok()) return row.error();
    if (*row && !query.IsNull(5)) {
      found = ReadUser(query);
      hash = query.GetString(5);
    }
  }
  if (!found) {
    // Burn comparable time for unknown users.
    static const std::string dummy = [] {
      std::string h(crypto_pwhash_STRBYTES, '\0');
      if (crypto_pwhash_str(h.data(), "dummy-password", 14, crypto_pwhash_OPSLIMIT_INTERACTIVE,
                            crypto_pwhash_MEMLIMIT_INTERACTIVE) != 0) {
        h[0] = '\0';
      }
      return h;
    }();
    const int ignored = crypto_pwhash_str_verify(dummy.c_str(), password.data(), password.size());
    (void)ignored;
    return std::optional<User>();
  }
  const bool match = crypto_pwhash_str_verify(hash.c_str(), password.data(), password.size()) == 0;
  if (!match || found->disabled) return std::optional<User>();
  return found;
}

Expected<Session> CreateSession(sql::Database& db, const User& user, std::int64_t now_s,
                                std::int64_t lifetime_s) {
  Session session;
  session.user = user;
  session.cookie_value = RandomHexToken(32);
  session.csrf_token = RandomHexToken(32);
  session.expires_at = now_s + lifetime_s;
  Query insert(
      db.Prepare("INSERT INTO sessions (id_sha256, user_id, csrf_token, created_at, expires_at) "
                 "VALUES (?1, ?2, ?3, ?4, ?5)"));
  insert.Bind(1, Sha256Hex(session.cookie_value))
      .Bind(2, user.id)
      .Bind(3, session.csrf_token)
      .Bind(4, now_s)
      .Bind(5, session.expires_at);
  Status inserted = insert.Run();
  if (!inserted.ok()) return inserted.error();
  return session;
}

Expected<std::optional<Session>> LookupSession(sql::Database& db, std::string_view cookie_value,
                                               std::int64_t now_s) {
  if (cookie_value.size() != 64) return std::optional<Session>();
  Query query(
      db.Prepare("SELECT u.id, u.name, u.disabled, u.password_hash IS NOT NULL, u.created_at, "
                 "s.csrf_token, s.expires_at FROM sessions s JOIN users u ON u.id = s.user_id "
                 "WHERE s.id_sha256 = ?1 AND s.expires_at > ?2 AND u.disabled = 0"));
  query.Bind(1, Sha256Hex(cookie_value)).Bind(2, now_s);
  Expected<bool> row = query.Step();
  if (!row.ok()) return row.error();
  if (!*row) return std::optional<Session>();
  Session session;
  session.user = ReadUser(query);
  session.csrf_token = query.GetString(5);
  session.expires_at = query.GetInt64(6);
  return std::optional<Session>(std::move(session));
}

Status DeleteSession(sql::Database& db, std::string_view cookie_value) {
  Query query(db.Prepare("DELETE FROM sessions WHERE id_sha256 = ?1"));
  query.Bind(1, Sha256Hex(cookie_value));
  return query.Run();
}

}  // namespace rio10
