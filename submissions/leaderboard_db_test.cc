// Opening and migrating the leaderboard database on both backends (tests/testing/
// postgres_cluster.h): a fresh database, an older version keeping its rows, a newer version
// refused untouched, the compiled migrations against the .sql files, and opening an up-to-date
// database while another connection holds the migration lock.
#include "submissions/leaderboard_db.h"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <sstream>

#include "submissions/postgres_db.h"
#include "submissions/sqlite_db.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using testing::DbBackend;

std::filesystem::path CopyFixture(const testing::TempDir& dir, const std::string& name) {
  const std::filesystem::path source =
      testing::SourceDir() / "tests/fixtures/leaderboard_db" / name;
  const std::filesystem::path target = dir / name;
  std::filesystem::copy_file(source, target);
  return target;
}

std::int64_t Count(sql::Database& db, const std::string& sql) {
  sql::Query query(db.Prepare(sql));
  EXPECT_TRUE(*query.Step());
  return query.GetInt64(0);
}

// Rows of a one-column query, one a line.
std::string Lines(sql::Database& db, const std::string& sql) {
  sql::Query query(db.Prepare(sql));
  std::string lines;
  while (true) {
    Expected<bool> row = query.Step();
    if (!row.ok()) return "error: " + row.message();
    if (!*row) return lines;
    lines += query.GetString(0) + "\n";
  }
}

class LeaderboardDbTest : public testing::BackendTest {
 protected:
  bool Postgres() const { return GetParam() == DbBackend::kPostgres; }

  // A connection with no settings and no migrations: what the database holds as it is.
  sql::Database OpenRaw() {
    Expected<sql::Database> db = Postgres() ? postgres::Connect(database_)
                                            : sqlite::Open(database_, sqlite::OpenMode::kReadWrite);
    EXPECT_TRUE(db.ok()) << db.message();
    return std::move(*db);
  }

  std::int64_t LeaderboardTables(sql::Database& db) {
    const std::string names =
        " IN ('users', 'api_tokens', 'sessions', 'submissions', 'results', 'deployment')";
    return Count(db, Postgres() ? "SELECT COUNT(*) FROM information_schema.tables WHERE "
                                  "table_schema = current_schema() AND table_name" +
                                      names
                                : "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND "
                                  "name" +
                                      names);
  }

  // The database at schema version 1 with one user `alice` (id 1) and one queued val
  // submission (id 7, "Grove v2"). SQLite: the fixture file written by the sqlite3 CLI;
  // PostgreSQL: migration 1 applied and stamped by hand, the same rows inserted.
  void WriteVersion1WithData() {
    if (!Postgres()) {
      std::filesystem::copy_file(
          testing::SourceDir() / "tests/fixtures/leaderboard_db" / "v1_with_data.sqlite",
          database_);
      return;
    }
    sql::Database db = OpenRaw();
    Expected<sql::Transaction> transaction =
        sql::Transaction::Begin(db, sql::Transaction::Mode::kImmediate);
    ASSERT_TRUE(transaction.ok()) << transaction.message();
    const Migration& first = LeaderboardMigrations(sql::Backend::kPostgres).front();
    ASSERT_EQ(first.version, 1);
    ASSERT_TRUE(db.Exec(first.sql).ok());
    ASSERT_TRUE(db.connection().WriteSchemaVersion(1).ok());
    ASSERT_TRUE(db.Exec("INSERT INTO users (id, name, created_at) VALUES (1, 'alice', 1)").ok());
    ASSERT_TRUE(db.Exec("INSERT INTO submissions (id, user_id, split, method, content_sha256, "
                        "file_name, validation_json, created_at) VALUES (7, 1, 'val', "
                        "'Grove v2', 'abc', 'pred.txt', '{}', 2)")
                    .ok());
    ASSERT_TRUE(transaction->Commit().ok());
    EXPECT_EQ(*ReadSchemaVersion(db), 1);
  }
};

TEST_P(LeaderboardDbTest, CompiledMigrationsMatchTheSqlFiles) {
  const sql::Backend backend = Postgres() ? sql::Backend::kPostgres : sql::Backend::kSqlite;
  const std::filesystem::path folder =
      testing::SourceDir() / (Postgres() ? "schemas/migrations/postgresql" : "schemas/migrations");
  int expected_version = 1;
  for (const Migration& migration : LeaderboardMigrations(backend)) {
    EXPECT_EQ(migration.version, expected_version++);
    EXPECT_EQ(migration.sql, testing::ReadTextFile(folder / std::string(migration.file)))
        << migration.file << " differs from its compiled copy";
  }
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    files += entry.path().extension() == ".sql" ? 1 : 0;
  }
  EXPECT_EQ(files, LeaderboardMigrations(backend).size()) << "a .sql file is not compiled in";
  EXPECT_EQ(LeaderboardMigrations(backend).back().version, LatestLeaderboardSchemaVersion());
  EXPECT_EQ(LatestLeaderboardSchemaVersion(), 3);
}

TEST_P(LeaderboardDbTest, CreatesAFreshDatabaseAndReopensIt) {
  {
    Expected<sql::Database> db = OpenLeaderboardDatabase(database_);
    ASSERT_TRUE(db.ok()) << db.message();
    EXPECT_EQ(*ReadSchemaVersion(*db), 3);
    EXPECT_EQ(LeaderboardTables(*db), 6);
    ASSERT_TRUE(db->Exec("INSERT INTO users (name, created_at) VALUES ('bob', 1)").ok());
  }
  Expected<sql::Database> again = OpenLeaderboardDatabase(database_);
  ASSERT_TRUE(again.ok()) << again.message();
  EXPECT_EQ(*ReadSchemaVersion(*again), 3);
  EXPECT_EQ(Count(*again, "SELECT COUNT(*) FROM users"), 1);
}

// Version 2 adds the pose convention: the rows of a version 1 database read as camera-to-world.
TEST_P(LeaderboardDbTest, MigratesAVersion1DatabaseKeepingItsRows) {
  WriteVersion1WithData();
  Expected<sql::Database> db = OpenLeaderboardDatabase(database_);
  ASSERT_TRUE(db.ok()) << db.message();
  EXPECT_EQ(*ReadSchemaVersion(*db), 3);
  EXPECT_EQ(LeaderboardTables(*db), 6);
  sql::Query query(
      db->Prepare("SELECT u.name, s.method, s.status, s.convention FROM submissions s JOIN users "
                  "u ON u.id = s.user_id WHERE s.id = 7"));
  ASSERT_TRUE(*query.Step());
  EXPECT_EQ(query.GetString(0), "alice");
  EXPECT_EQ(query.GetString(1), "Grove v2");
  EXPECT_EQ(query.GetString(2), "queued");
  EXPECT_EQ(query.GetString(3), "camera-to-world");
  EXPECT_EQ(Count(*db, "SELECT COUNT(*) FROM submissions WHERE convention != 'camera-to-world'"),
            0);
  // The column refuses a name the parser does not know.
  EXPECT_FALSE(db->Exec("UPDATE submissions SET convention = 'cam2world' WHERE id = 7").ok());
}

TEST_P(LeaderboardDbTest, RefusesANewerVersionAndLeavesTheDatabaseUntouched) {
  // SQLite: the fixture's bytes; PostgreSQL: the version, the columns of every table, the rows.
  std::function<std::string()> snapshot;
  if (Postgres()) {
    {
      Expected<sql::Database> db = OpenLeaderboardDatabase(database_);
      ASSERT_TRUE(db.ok()) << db.message();
      ASSERT_TRUE(db->Exec("INSERT INTO users (name, created_at) VALUES ('carol', 1)").ok());
    }
    sql::Database raw = OpenRaw();
    ASSERT_TRUE(raw.Exec("CREATE TABLE future_things (x BIGINT)").ok());
    ASSERT_TRUE(raw.connection().WriteSchemaVersion(99).ok());
    snapshot = [this] {
      sql::Database db = OpenRaw();
      return Lines(db, "SELECT version::text FROM rio10_schema_version") +
             Lines(db,
                   "SELECT table_name || '.' || column_name FROM information_schema.columns "
                   "WHERE table_schema = current_schema() ORDER BY 1") +
             Lines(db, "SELECT name FROM users ORDER BY id");
    };
  } else {
    std::filesystem::remove(database_);
    std::filesystem::copy_file(
        testing::SourceDir() / "tests/fixtures/leaderboard_db/v99_future.sqlite", database_);
    snapshot = [this] { return testing::ReadTextFile(database_); };
  }
  const std::string before = snapshot();
  ASSERT_FALSE(before.empty());
  Expected<sql::Database> db = OpenLeaderboardDatabase(database_);
  ASSERT_FALSE(db.ok());
  EXPECT_NE(db.message().find("schema version 99"), std::string::npos) << db.message();
  EXPECT_NE(db.message().find("up to 3"), std::string::npos) << db.message();
  EXPECT_NE(db.message().find("Refusing to start"), std::string::npos) << db.message();
  EXPECT_EQ(snapshot(), before);
}

// A process frozen (SIGSTOP, a paused VM) while it opens a connection must not stop the others
// from opening theirs: an up-to-date database takes neither the write lock nor the migration
// lock. Before, the frozen worker of server/crash_recovery_test.cc blocked every open.
TEST_P(LeaderboardDbTest, AnUpToDateDatabaseOpensWhileAnotherConnectionHoldsTheMigrationLock) {
  {
    Expected<sql::Database> db = OpenLeaderboardDatabase(database_);
    ASSERT_TRUE(db.ok()) << db.message();
  }
  Expected<sql::Database> holder = OpenLeaderboardDatabase(database_);
  ASSERT_TRUE(holder.ok()) << holder.message();
  Expected<sql::Transaction> held =
      sql::Transaction::Begin(*holder, sql::Transaction::Mode::kImmediate);
  ASSERT_TRUE(held.ok()) << held.message();
  ASSERT_TRUE(holder->connection().LockForMigration().ok());
  LeaderboardDbOptions quick;
  quick.busy_timeout = std::chrono::milliseconds(300);
  quick.statement_timeout = std::chrono::milliseconds(3000);
  Expected<sql::Database> other = OpenLeaderboardDatabase(database_, quick);
  ASSERT_TRUE(other.ok()) << other.message();
  EXPECT_EQ(*ReadSchemaVersion(*other), 3);
  EXPECT_EQ(Count(*other, "SELECT COUNT(*) FROM users"), 0);
}

RIO10_INSTANTIATE_BACKENDS(LeaderboardDbTest);

// SQLite only: an empty file written by the sqlite3 CLI, and the WAL journal mode.
TEST(LeaderboardDb, MigratesAnEmptyVersion0SqliteFile) {
  testing::TempDir dir;
  const auto path = CopyFixture(dir, "v0_empty.sqlite");
  Expected<sql::Database> db = OpenLeaderboardDatabase(path);
  ASSERT_TRUE(db.ok()) << db.message();
  EXPECT_EQ(*ReadSchemaVersion(*db), 3);
  EXPECT_EQ(Count(*db,
                  "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND name IN "
                  "('users', 'api_tokens', 'sessions', 'submissions', 'results')"),
            5);
  sql::Query mode(db->Prepare("PRAGMA journal_mode"));
  ASSERT_TRUE(*mode.Step());
  EXPECT_EQ(mode.GetString(0), "wal");
}

// SQLite only: `create` is about the file; a PostgreSQL database is created by its server.
TEST(LeaderboardDb, WithoutCreateAMissingFileIsAnError) {
  testing::TempDir dir;
  LeaderboardDbOptions options;
  options.create = false;
  EXPECT_FALSE(OpenLeaderboardDatabase(dir / "none.sqlite", options).ok());
  EXPECT_FALSE(std::filesystem::exists(dir / "none.sqlite"));
}

}  // namespace
}  // namespace rio10
