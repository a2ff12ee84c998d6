#include "submissions/leaderboard_db.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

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

TEST(LeaderboardDb, CompiledMigrationsMatchTheSqlFiles) {
  int expected_version = 1;
  for (const Migration& migration : LeaderboardMigrations()) {
    EXPECT_EQ(migration.version, expected_version++);
    EXPECT_EQ(migration.sql, testing::ReadTextFile(testing::SourceDir() / "schemas/migrations" /
                                                   std::string(migration.file)))
        << migration.file << " differs from its compiled copy";
  }
  EXPECT_EQ(LatestLeaderboardSchemaVersion(), 3);
}

TEST(LeaderboardDb, MigratesAnEmptyVersion0Fixture) {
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

// Version 2 adds the pose convention: the rows of a version 1 file read as camera-to-world.
TEST(LeaderboardDb, MigratesAVersion1FixtureKeepingItsRows) {
  testing::TempDir dir;
  const auto path = CopyFixture(dir, "v1_with_data.sqlite");
  Expected<sql::Database> db = OpenLeaderboardDatabase(path);
  ASSERT_TRUE(db.ok()) << db.message();
  EXPECT_EQ(*ReadSchemaVersion(*db), 3);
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

TEST(LeaderboardDb, RefusesANewerVersionAndLeavesTheFileUntouched) {
  testing::TempDir dir;
  const auto path = CopyFixture(dir, "v99_future.sqlite");
  const std::string before = testing::ReadTextFile(path);
  Expected<sql::Database> db = OpenLeaderboardDatabase(path);
  ASSERT_FALSE(db.ok());
  EXPECT_NE(db.message().find("schema version 99"), std::string::npos) << db.message();
  EXPECT_NE(db.message().find("up to 3"), std::string::npos) << db.message();
  EXPECT_NE(db.message().find("Refusing to start"), std::string::npos) << db.message();
  EXPECT_EQ(testing::ReadTextFile(path), before);
  EXPECT_TRUE(std::filesystem::exists(path));
}

TEST(LeaderboardDb, CreatesAFreshDatabaseAndReopensIt) {
  testing::TempDir dir;
  {
    Expected<sql::Database> db = OpenLeaderboardDatabase(dir / "new.sqlite");
    ASSERT_TRUE(db.ok()) << db.message();
    ASSERT_TRUE(db->Exec("INSERT INTO users (name, created_at) VALUES ('bob', 1)").ok());
  }
  Expected<sql::Database> again = OpenLeaderboardDatabase(dir / "new.sqlite");
  ASSERT_TRUE(again.ok()) << again.message();
  EXPECT_EQ(Count(*again, "SELECT COUNT(*) FROM users"), 1);
}

TEST(LeaderboardDb, WithoutCreateAMissingFileIsAnError) {
  testing::TempDir dir;
  LeaderboardDbOptions options;
  options.create = false;
  EXPECT_FALSE(OpenLeaderboardDatabase(dir / "none.sqlite", options).ok());
  EXPECT_FALSE(std::filesystem::exists(dir / "none.sqlite"));
}

}  // namespace
}  // namespace rio10
