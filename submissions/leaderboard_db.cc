#include "submissions/leaderboard_db.h"

#include "metrics/base/embedded_text.h"

#include <cstddef>
#include <iterator>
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

const std::vector<Migration>& LeaderboardMigrations() {
  static const std::vector<std::string> texts = [] {
    std::vector<std::string> joined;
    for (const MigrationSource& source : kMigrationSources) {
      joined.push_back(JoinEmbeddedChunks(source.chunks, *source.chunk_count));
    }
    return joined;
  }();
  static const std::vector<Migration> migrations = [] {
    std::vector<Migration> list;
    for (std::size_t i = 0; i < std::size(kMigrationSources); ++i) {
      list.push_back({kMigrationSources[i].version, kMigrationSources[i].file, texts[i]});
    }
    return list;
  }();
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
