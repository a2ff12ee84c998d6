#include "submissions/leaderboard_db.h"

#include <string>

namespace rio10 {
namespace {

// Byte-for-byte copies of schemas/migrations/*.sql (leaderboard_db_test checks that they match
// the files): the binary must not depend on the source tree at run time.
constexpr std::string_view kMigration0001 =
    R"sql(-- Leaderboard database, schema version 1 (PRAGMA user_version = 1).
-- Times are Unix seconds (UTC). Secrets (API tokens, session ids) are stored only as
-- SHA-256 hex digests; passwords as libsodium crypto_pwhash_str (argon2id) strings.

CREATE TABLE users (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  password_hash TEXT,                  -- NULL: no web login until a password is set
  disabled INTEGER NOT NULL DEFAULT 0, -- 1: tokens, sessions and logins refused
  created_at INTEGER NOT NULL
);

CREATE TABLE api_tokens (
  id INTEGER PRIMARY KEY,
  user_id INTEGER NOT NULL REFERENCES users(id),
  token_sha256 TEXT NOT NULL UNIQUE,
  created_at INTEGER NOT NULL,
  revoked_at INTEGER                   -- NULL while valid
);
CREATE INDEX api_tokens_user ON api_tokens(user_id);

CREATE TABLE sessions (
  id_sha256 TEXT PRIMARY KEY,          -- digest of the HttpOnly cookie value
  user_id INTEGER NOT NULL REFERENCES users(id),
  csrf_token TEXT NOT NULL,            -- sent back in every form post
  created_at INTEGER NOT NULL,
  expires_at INTEGER NOT NULL
);

CREATE TABLE submissions (
  id INTEGER PRIMARY KEY,
  user_id INTEGER NOT NULL REFERENCES users(id),
  split TEXT NOT NULL CHECK (split IN ('val', 'test')),
  method TEXT NOT NULL,
  description TEXT NOT NULL DEFAULT '',
  paper_url TEXT NOT NULL DEFAULT '',
  code_url TEXT NOT NULL DEFAULT '',
  public INTEGER NOT NULL DEFAULT 0,
  content_sha256 TEXT NOT NULL,        -- the stored upload (decompressed text)
  file_name TEXT NOT NULL,
  validation_json TEXT NOT NULL,       -- the validation report at acceptance
  status TEXT NOT NULL DEFAULT 'queued'
    CHECK (status IN ('queued', 'running', 'finished', 'failed')),
  reason TEXT,                         -- for 'failed': what the user can do about it
  attempts INTEGER NOT NULL DEFAULT 0, -- claims so far
  lease_owner TEXT,                    -- worker holding the job while 'running'
  lease_expires_at INTEGER,            -- a running job past this is re-queued
  created_at INTEGER NOT NULL,
  started_at INTEGER,
  finished_at INTEGER,
  deleted_at INTEGER                   -- soft delete: still counts against the daily quota
);
CREATE INDEX submissions_queue ON submissions(status, id);
CREATE INDEX submissions_user ON submissions(user_id, split, created_at);

CREATE TABLE results (
  submission_id INTEGER PRIMARY KEY REFERENCES submissions(id),
  summary_json TEXT NOT NULL,          -- summary.json (schemas/summary.schema.json)
  summary_text TEXT NOT NULL,
  errors_text TEXT,                    -- `frame_id dt dr dcre` lines; val only, NULL for test
  worker TEXT NOT NULL,
  created_at INTEGER NOT NULL
);
)sql";

}  // namespace

const std::vector<Migration>& LeaderboardMigrations() {
  static const std::vector<Migration> migrations = {
      {1, "0001_initial.sql", kMigration0001},
  };
  return migrations;
}

int LatestLeaderboardSchemaVersion() { return LeaderboardMigrations().back().version; }

Expected<int> ReadSchemaVersion(sqlite::Database& db) {
  sqlite::Query query(db.Prepare("PRAGMA user_version"));
  Expected<bool> row = query.Step();
  if (!row.ok()) return row.error();
  if (!*row) return Error{db.path().string() + ": PRAGMA user_version returned no row"};
  return static_cast<int>(query.GetInt64(0));
}

Status MigrateLeaderboardDatabase(sqlite::Database& db) {
  const int latest = LatestLeaderboardSchemaVersion();
  for (const Migration& migration : LeaderboardMigrations()) {
    Expected<sqlite::Transaction> transaction =
        sqlite::Transaction::Begin(db, sqlite::Transaction::Mode::kImmediate);
    if (!transaction.ok()) return transaction.error();
    Expected<int> version = ReadSchemaVersion(db);
    if (!version.ok()) return version.error();
    if (*version > latest) {
      return Error{db.path().string() + ": the database has schema version " +
                   std::to_string(*version) + " but this rio10 knows versions up to " +
                   std::to_string(latest) +
                   "; it was written by a newer rio10. Refusing to start (the file is left "
                   "untouched): run the newer rio10, or restore a backup."};
    }
    if (*version >= migration.version) continue;
    if (*version != migration.version - 1) {
      return Error{db.path().string() + ": schema version " + std::to_string(*version) +
                   " has no migration to " + std::to_string(migration.version)};
    }
    Status applied = db.Exec(migration.sql);
    if (!applied.ok()) {
      return Error{"migration " + std::string(migration.file) + " failed: " + applied.message()};
    }
    Status stamped = db.Exec("PRAGMA user_version = " + std::to_string(migration.version));
    if (!stamped.ok()) return stamped.error();
    Status committed = transaction->Commit();
    if (!committed.ok()) return committed.error();
  }
  // A database that was already at or beyond the latest version is checked above; one whose
  // loop never ran (no migrations) cannot happen: versions start at 1.
  Expected<int> final_version = ReadSchemaVersion(db);
  if (!final_version.ok()) return final_version.error();
  if (*final_version > latest) {
    return Error{db.path().string() + ": the database has schema version " +
                 std::to_string(*final_version) + " but this rio10 knows versions up to " +
                 std::to_string(latest) + "; refusing to start (the file is left untouched)."};
  }
  return OkStatus();
}

Expected<sqlite::Database> OpenLeaderboardDatabase(const std::filesystem::path& path,
                                                   const LeaderboardDbOptions& options) {
  Expected<sqlite::Database> db = sqlite::Database::Open(
      path, options.create ? sqlite::OpenMode::kReadWriteCreate : sqlite::OpenMode::kReadWrite);
  if (!db.ok()) return db.error();
  db->SetBusyTimeout(options.busy_timeout);
  // Check the version before changing anything (journal mode included) on a newer file.
  Expected<int> version = ReadSchemaVersion(*db);
  if (!version.ok()) return version.error();
  if (*version > LatestLeaderboardSchemaVersion()) {
    return Error{path.string() + ": the database has schema version " + std::to_string(*version) +
                 " but this rio10 knows versions up to " +
                 std::to_string(LatestLeaderboardSchemaVersion()) +
                 "; it was written by a newer rio10. Refusing to start (the file is left "
                 "untouched): run the newer rio10, or restore a backup."};
  }
  for (const char* pragma :
       {"PRAGMA journal_mode = WAL", "PRAGMA foreign_keys = ON", "PRAGMA synchronous = NORMAL"}) {
    Status set = db->Exec(pragma);
    if (!set.ok()) return set.error();
  }
  Status migrated = MigrateLeaderboardDatabase(*db);
  if (!migrated.ok()) return migrated.error();
  return db;
}

}  // namespace rio10
