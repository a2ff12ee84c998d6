// The leaderboard database: opening with the settings every process uses (SQLite: WAL journal,
// busy timeout, foreign keys; PostgreSQL: statement timeout) and the forward-only schema
// migrations of schemas/migrations/*.sql (PostgreSQL: schemas/migrations/postgresql/*.sql,
// the same version numbers), tracked with PRAGMA user_version or a rio10_schema_version
// table. A database newer than this binary is refused, never modified or deleted.
#pragma once

#include <chrono>
#include <filesystem>
#include <string_view>
#include <vector>

#include "metrics/base/expected.h"
#include "submissions/sql_db.h"

namespace rio10 {

struct Migration {
  int version = 0;        // schema version after it ran: 1, 2, ...
  std::string_view file;  // "0001_initial.sql" under schemas/migrations/ (or postgresql/)
  std::string_view sql;   // the file's contents, compiled in
};

// Every migration of a backend, in order; versions are 1..N without gaps, the same N for both.
const std::vector<Migration>& LeaderboardMigrations(sql::Backend backend = sql::Backend::kSqlite);
int LatestLeaderboardSchemaVersion();

Expected<int> ReadSchemaVersion(sql::Database& db);

// Applies the missing migrations inside one write transaction each (so two processes
// starting together migrate once); an up-to-date database is only read, taking no lock.
// Fails, touching nothing, when the database's version is newer than
// LatestLeaderboardSchemaVersion(); the message says which versions and why.
Status MigrateLeaderboardDatabase(sql::Database& db);

struct LeaderboardDbOptions {
  std::chrono::milliseconds busy_timeout{10000};       // SQLite: waiting for the write lock
  std::chrono::milliseconds statement_timeout{30000};  // PostgreSQL: SET statement_timeout
  bool create = true;                                  // SQLite: create the file when missing
};

// True when `--db` names a PostgreSQL database (a postgresql:// connection URI), not a file.
bool IsPostgresLocation(const std::filesystem::path& location);

// Opens the SQLite file or connects to the PostgreSQL URI, applies the settings and migrates.
Expected<sql::Database> OpenLeaderboardDatabase(const std::filesystem::path& location,
                                                const LeaderboardDbOptions& options = {});

}  // namespace rio10
