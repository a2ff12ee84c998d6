// The leaderboard database: opening with the settings every process uses (WAL journal, busy
// timeout, foreign keys) and the forward-only schema migrations of schemas/migrations/*.sql,
// tracked with PRAGMA user_version. A database newer than this binary is refused, never
// modified or deleted.
#pragma once

#include <chrono>
#include <filesystem>
#include <string_view>
#include <vector>

#include "metrics/base/expected.h"
#include "submissions/sqlite_db.h"

namespace rio10 {

struct Migration {
  int version = 0;        // user_version after it ran: 1, 2, ...
  std::string_view file;  // "0001_initial.sql" under schemas/migrations/
  std::string_view sql;   // the file's contents, compiled in
};

// Every migration, in order; versions are 1..N without gaps.
const std::vector<Migration>& LeaderboardMigrations();
int LatestLeaderboardSchemaVersion();

Expected<int> ReadSchemaVersion(sqlite::Database& db);

// Applies the missing migrations inside one BEGIN IMMEDIATE transaction each (so two processes
// starting together migrate once). Fails, touching nothing, when the database's version is
// newer than LatestLeaderboardSchemaVersion(); the message says which versions and why.
Status MigrateLeaderboardDatabase(sqlite::Database& db);

struct LeaderboardDbOptions {
  std::chrono::milliseconds busy_timeout{10000};
  bool create = true;  // create the file when missing
};

// Opens the file, sets WAL mode, busy timeout and foreign keys, and migrates.
Expected<sqlite::Database> OpenLeaderboardDatabase(const std::filesystem::path& path,
                                                   const LeaderboardDbOptions& options = {});

}  // namespace rio10
