#include "submissions/leaderboard_db.h"

#include "metrics/base/embedded_text.h"
#include "submissions/postgres_db.h"
#include "submissions/sqlite_db.h"

#include <cstddef>
#include <iterator>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace rio10 {
namespace {

struct MigrationSource {
  int version;
  std::string_view file;
  const std::string_view* chunks;  // the file's bytes in order (cmake/EmbedFile.cmake)
  const std::size_t* chunk_count;
};

}  // namespace
}  // namespace rio10

#include "leaderboard_migrations.inc"

namespace rio10 {

namespace {

std::vector<Migration> Joined(const MigrationSource* sources, std::size_t count) {
  std::vector<Migration> list;
  for (std::size_t i = 0; i < count; ++i) {
    // Kept for the life of the process: Migration holds views.
    static std::vector<std::unique_ptr<std::string>> texts;
    texts.push_back(std::make_unique<std::string>(
        JoinEmbeddedChunks(sources[i].chunks, *sources[i].chunk_count)));
    list.push_back({sources[i].version, sources[i].file, *texts.back()});
  }
  return list;
}

Error NewerSchema(const std::string& location, int version, int latest) {
  return Error{location + ": the database has schema version " + std::to_string(version) +
               " but this rio10 knows versions up to " + std::to_string(latest) +
               "; it was written by a newer rio10. Refusing to start (the database is left "
               "untouched): run the newer rio10, or restore a backup."};
}

}  // namespace

const std::vector<Migration>& LeaderboardMigrations(sql::Backend backend) {
  static const std::vector<Migration> sqlite =
      Joined(kMigrationSources, std::size(kMigrationSources));
  static const std::vector<Migration> postgres =
      Joined(kPostgresMigrationSources, std::size(kPostgresMigrationSources));
  return backend == sql::Backend::kPostgres ? postgres : sqlite;
}

int LatestLeaderboardSchemaVersion() { return LeaderboardMigrations().back().version; }

Expected<int> ReadSchemaVersion(sql::Database& db) { return db.connection().ReadSchemaVersion(); }

Status MigrateLeaderboardDatabase(sql::Database& db) {
  const int latest = LatestLeaderboardSchemaVersion();
  // Up to date: no write transaction and no migration lock, so a process frozen while it
  // opens a connection (SIGSTOP, a paused VM) cannot block every other process's opening.
  Expected<int> current = ReadSchemaVersion(db);
  if (!current.ok()) return current.error();
  if (*current > latest) return NewerSchema(db.location(), *current, latest);
  if (*current == latest) return OkStatus();
  for (const Migration& migration : LeaderboardMigrations(db.backend())) {
    Expected<sql::Transaction> transaction =
        sql::Transaction::Begin(db, sql::Transaction::Mode::kImmediate);
    if (!transaction.ok()) return transaction.error();
    if (Status locked = db.connection().LockForMigration(); !locked.ok()) return locked;
    Expected<int> version = ReadSchemaVersion(db);
    if (!version.ok()) return version.error();
    if (*version > latest) return NewerSchema(db.location(), *version, latest);
    if (*version >= migration.version) continue;
    if (*version != migration.version - 1) {
      return Error{db.location() + ": schema version " + std::to_string(*version) +
                   " has no migration to " + std::to_string(migration.version)};
    }
    Status applied = db.Exec(migration.sql);
    if (!applied.ok()) {
      return Error{"migration " + std::string(migration.file) + " failed: " + applied.message()};
    }
    Status stamped = db.connection().WriteSchemaVersion(migration.version);
    if (!stamped.ok()) return stamped.error();
    Status committed = transaction->Commit();
    if (!committed.ok()) return committed.error();
  }
  // A database that was already at or beyond the latest version is checked above; one whose
  // loop never ran (no migrations) cannot happen: versions start at 1.
  Expected<int> final_version = ReadSchemaVersion(db);
  if (!final_version.ok()) return final_version.error();
  if (*final_version > latest) return NewerSchema(db.location(), *final_version, latest);
  return OkStatus();
}

bool IsPostgresLocation(const std::filesystem::path& location) {
  return postgres::IsConnectionUri(location.native());
}

Expected<sql::Database> OpenLeaderboardDatabase(const std::filesystem::path& location,
                                                const LeaderboardDbOptions& options) {
  if (IsPostgresLocation(location)) {
    postgres::ConnectOptions connect;
    connect.statement_timeout = options.statement_timeout;
    Expected<sql::Database> db = postgres::Connect(location.native(), connect);
    if (!db.ok()) return db.error();
    db->SetBusyTimeout(options.busy_timeout);
    Status migrated = MigrateLeaderboardDatabase(*db);
    if (!migrated.ok()) return migrated.error();
    return db;
  }
  Expected<sql::Database> db = sqlite::Open(
      location, options.create ? sqlite::OpenMode::kReadWriteCreate : sqlite::OpenMode::kReadWrite);
  if (!db.ok()) return db.error();
  db->SetBusyTimeout(options.busy_timeout);
  // Check the version before changing anything (journal mode included) on a newer file.
  Expected<int> version = ReadSchemaVersion(*db);
  if (!version.ok()) return version.error();
  if (*version > LatestLeaderboardSchemaVersion()) {
    return NewerSchema(location.string(), *version, LatestLeaderboardSchemaVersion());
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
