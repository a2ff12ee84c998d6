// The PostgreSQL backend against a real server (tests/testing/postgres_cluster.h): typed binds
// and reads, placeholders, transactions, migrations and the refusal of a newer schema, and a
// connection that notices the server's restart.
#include "submissions/postgres_db.h"

#include <gtest/gtest.h>

#include "submissions/leaderboard_db.h"
#include "tests/testing/backend_test.h"

namespace rio10 {
namespace {

using PostgresDbTest = testing::PostgresTest;

TEST(PostgresPlaceholders, NumberedAndBareBecomeDollarsOutsideLiterals) {
  EXPECT_EQ(postgres::DollarPlaceholders("a = ?1 AND b = ?12"), "a = $1 AND b = $12");
  EXPECT_EQ(postgres::DollarPlaceholders("a = ? AND b = ?"), "a = $1 AND b = $2");
  EXPECT_EQ(postgres::DollarPlaceholders("x = '?1' AND y = ?2"), "x = '?1' AND y = $2");
  EXPECT_TRUE(postgres::IsConnectionUri("postgresql://u@h/db"));
  EXPECT_TRUE(postgres::IsConnectionUri("postgres://u@h/db"));
  EXPECT_FALSE(postgres::IsConnectionUri("/var/lib/rio10/lb.sqlite"));
  EXPECT_EQ(postgres::RedactedUri("postgresql://ann:secret@db.example/lb"),
            "postgresql://ann:***@db.example/lb");
}

TEST_F(PostgresDbTest, BindsAndReadsTypedValuesIncludingNullAndBytes) {
  Expected<sql::Database> db = postgres::Connect(uri_);
  ASSERT_TRUE(db.ok()) << db.message();
  EXPECT_EQ(db->backend(), sql::Backend::kPostgres);
  ASSERT_TRUE(db->Exec("CREATE TABLE t (i BIGINT, d DOUBLE PRECISION, s TEXT, b BYTEA)").ok());
  const std::string bytes("a\0b\x1f\x8b", 5);
  {
    sql::Query insert(db->Prepare("INSERT INTO t VALUES (?1, ?2, ?3, ?4)"));
    insert.Bind(1, std::int64_t{1} << 40).Bind(2, 0.25).Bind(3, "x'y").BindBlob(4, bytes);
    ASSERT_TRUE(insert.Run().ok());
    EXPECT_EQ(insert.Changes(), 1);
  }
  {
    sql::Query insert(db->Prepare("INSERT INTO t VALUES (?1, ?2, ?3, ?4)"));
    insert.Bind(1, std::optional<std::int64_t>()).Bind(2, std::optional<double>(1.5));
    ASSERT_TRUE(insert.Run().ok());  // the bindings of the last run were cleared
  }
  sql::Query select(db->Prepare("SELECT i, d, s, b, i IS NULL FROM t ORDER BY d"));
  ASSERT_TRUE(*select.Step());
  EXPECT_EQ(select.GetInt64(0), std::int64_t{1} << 40);
  EXPECT_EQ(select.GetDouble(1), 0.25);
  EXPECT_EQ(select.GetString(2), "x'y");
  EXPECT_EQ(select.GetString(3), bytes);
  EXPECT_EQ(select.GetInt64(4), 0);  // a boolean reads as 0/1
  ASSERT_TRUE(*select.Step());
  EXPECT_FALSE(select.GetOptionalInt64(0).has_value());
  EXPECT_EQ(select.GetOptionalDouble(1), 1.5);
  EXPECT_FALSE(select.GetOptionalString(2).has_value());
  EXPECT_EQ(select.GetInt64(4), 1);
  EXPECT_FALSE(*select.Step());
}

TEST_F(PostgresDbTest, TransactionRollsBackUnlessCommittedAndErrorsAreValues) {
  Expected<sql::Database> db = postgres::Connect(uri_);
  ASSERT_TRUE(db.ok()) << db.message();
  ASSERT_TRUE(db->Exec("CREATE TABLE t (i BIGINT PRIMARY KEY)").ok());
  {
    Expected<sql::Transaction> tx =
        sql::Transaction::Begin(*db, sql::Transaction::Mode::kImmediate);
    ASSERT_TRUE(tx.ok());
    ASSERT_TRUE(db->Exec("INSERT INTO t VALUES (1)").ok());
  }
  {
    Expected<sql::Transaction> tx = sql::Transaction::Begin(*db, sql::Transaction::Mode::kDeferred);
    ASSERT_TRUE(tx.ok());
    ASSERT_TRUE(db->Exec("INSERT INTO t VALUES (2)").ok());
    ASSERT_TRUE(tx->Commit().ok());
  }
  EXPECT_EQ(*sql::QueryInt64(*db, "SELECT SUM(i) FROM t"), 2);
  sql::Query insert(db->Prepare("INSERT INTO t VALUES (?1)"));
  insert.Bind(1, 2);
  const Status duplicate = insert.Run();
  ASSERT_FALSE(duplicate.ok());
  EXPECT_NE(duplicate.message().find("duplicate key"), std::string::npos) << duplicate.message();
}

TEST_F(PostgresDbTest, MigratesToTheLatestVersionAndRefusesANewerOneUntouched) {
  {
    Expected<sql::Database> db = OpenLeaderboardDatabase(uri_);
    ASSERT_TRUE(db.ok()) << db.message();
    EXPECT_EQ(*ReadSchemaVersion(*db), LatestLeaderboardSchemaVersion());
    EXPECT_EQ(*sql::QueryInt64(*db,
                               "SELECT COUNT(*) FROM information_schema.tables WHERE table_name "
                               "IN ('users', 'api_tokens', 'sessions', 'submissions', 'results', "
                               "'uploads', 'deployment')"),
              7);
    ASSERT_TRUE(db->Exec("UPDATE rio10_schema_version SET version = 99; "
                         "CREATE TABLE future_things (x INTEGER)")
                    .ok());
  }
  Expected<sql::Database> again = OpenLeaderboardDatabase(uri_);
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.message().find("schema version 99"), std::string::npos) << again.message();
  EXPECT_NE(again.message().find("Refusing to start"), std::string::npos) << again.message();
  Expected<sql::Database> raw = postgres::Connect(uri_);
  ASSERT_TRUE(raw.ok());
  EXPECT_EQ(*sql::QueryInt64(*raw, "SELECT MAX(version) FROM rio10_schema_version"), 99);
  EXPECT_EQ(*sql::QueryInt64(*raw, "SELECT COUNT(*) FROM future_things"), 0);
}

TEST_F(PostgresDbTest, TheMigrationsOfBothBackendsHaveTheSameVersions) {
  const std::vector<Migration>& sqlite = LeaderboardMigrations(sql::Backend::kSqlite);
  const std::vector<Migration>& postgres = LeaderboardMigrations(sql::Backend::kPostgres);
  ASSERT_EQ(sqlite.size(), postgres.size());
  for (std::size_t i = 0; i < sqlite.size(); ++i) {
    EXPECT_EQ(sqlite[i].version, postgres[i].version);
    EXPECT_EQ(sqlite[i].file, postgres[i].file);
  }
}

TEST_F(PostgresDbTest, AStatementTimeoutCancelsALongQuery) {
  postgres::ConnectOptions options;
  options.statement_timeout = std::chrono::milliseconds(100);
  Expected<sql::Database> db = postgres::Connect(uri_, options);
  ASSERT_TRUE(db.ok()) << db.message();
  sql::Query sleep(db->Prepare("SELECT pg_sleep(5)"));
  const Status slept = sleep.Run();
  ASSERT_FALSE(slept.ok());
  EXPECT_NE(slept.message().find("statement timeout"), std::string::npos) << slept.message();
  EXPECT_FALSE(db->Broken());
}

// Runs last in this file: it restarts the shared cluster.
TEST_F(PostgresDbTest, ZAConnectionNoticesARestartAndANewOneWorks) {
  Expected<sql::Database> db = OpenLeaderboardDatabase(uri_);
  ASSERT_TRUE(db.ok()) << db.message();
  ASSERT_TRUE(cluster_->Stop());
  ASSERT_TRUE(cluster_->Start());
  const Expected<std::int64_t> lost = sql::QueryInt64(*db, "SELECT COUNT(*) FROM users");
  ASSERT_FALSE(lost.ok());
  EXPECT_TRUE(db->Broken()) << lost.message();
  Expected<sql::Database> fresh = OpenLeaderboardDatabase(uri_);
  ASSERT_TRUE(fresh.ok()) << fresh.message();
  EXPECT_EQ(*sql::QueryInt64(*fresh, "SELECT COUNT(*) FROM users"), 0);
}

}  // namespace
}  // namespace rio10
