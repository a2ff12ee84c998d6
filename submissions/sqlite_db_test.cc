#include "submissions/sqlite_db.h"

#include <gtest/gtest.h>

#include "tests/testing/temp_dir.h"

namespace rio10::sqlite {
namespace {

using sql::Database;
using sql::Query;
using sql::Statement;
using sql::Transaction;

TEST(SqliteDb, BindsAndReadsTypedValuesIncludingNull) {
  testing::TempDir dir;
  Expected<Database> db = Open(dir / "a.sqlite");
  ASSERT_TRUE(db.ok()) << db.message();
  ASSERT_TRUE(db->Exec("CREATE TABLE t (i INTEGER, d REAL, s TEXT, b BLOB)").ok());
  {
    Query insert(db->Prepare("INSERT INTO t VALUES (?1, ?2, ?3, ?4)"));
    insert.Bind(1, std::int64_t{1} << 40)
        .Bind(2, 0.25)
        .Bind(3, "x'y")
        .BindBlob(4, std::string("a\0b", 3));
    ASSERT_TRUE(insert.Run().ok());
    EXPECT_EQ(insert.Changes(), 1);
  }
  {
    Query insert(db->Prepare("INSERT INTO t VALUES (?1, ?2, ?3, ?4)"));
    insert.Bind(1, std::optional<std::int64_t>()).Bind(2, std::optional<double>(1.5));
    ASSERT_TRUE(insert.Run().ok());  // unbound ?3 ?4 are NULL: bindings were cleared
  }
  Query select(db->Prepare("SELECT i, d, s, b FROM t ORDER BY rowid"));
  ASSERT_TRUE(*select.Step());
  EXPECT_EQ(select.GetInt64(0), std::int64_t{1} << 40);
  EXPECT_EQ(select.GetDouble(1), 0.25);
  EXPECT_EQ(select.GetString(2), "x'y");
  EXPECT_EQ(select.GetString(3), std::string("a\0b", 3));
  ASSERT_TRUE(*select.Step());
  EXPECT_FALSE(select.GetOptionalInt64(0).has_value());
  EXPECT_EQ(select.GetOptionalDouble(1), 1.5);
  EXPECT_FALSE(select.GetOptionalString(2).has_value());
  EXPECT_FALSE(*select.Step());
}

TEST(SqliteDb, StatementsAreCachedBySqlText) {
  testing::TempDir dir;
  Expected<Database> db = Open(dir / "a.sqlite");
  ASSERT_TRUE(db.ok());
  Statement& first = db->Prepare("SELECT 1");
  Statement& second = db->Prepare("SELECT 1");
  EXPECT_EQ(&first, &second);
  EXPECT_NE(&first, &db->Prepare("SELECT 2"));
  EXPECT_THROW(db->Prepare("SELEC nonsense"), std::logic_error);
}

TEST(SqliteDb, TransactionRollsBackUnlessCommitted) {
  testing::TempDir dir;
  Expected<Database> db = Open(dir / "a.sqlite");
  ASSERT_TRUE(db.ok());
  ASSERT_TRUE(db->Exec("CREATE TABLE t (i INTEGER)").ok());
  {
    Expected<Transaction> tx = Transaction::Begin(*db, Transaction::Mode::kImmediate);
    ASSERT_TRUE(tx.ok());
    ASSERT_TRUE(db->Exec("INSERT INTO t VALUES (1)").ok());
  }  // destroyed without Commit
  {
    Expected<Transaction> tx = Transaction::Begin(*db, Transaction::Mode::kDeferred);
    ASSERT_TRUE(tx.ok());
    ASSERT_TRUE(db->Exec("INSERT INTO t VALUES (2)").ok());
    ASSERT_TRUE(tx->Commit().ok());
  }
  Query count(db->Prepare("SELECT group_concat(i) FROM t"));
  ASSERT_TRUE(*count.Step());
  EXPECT_EQ(count.GetString(0), "2");
}

TEST(SqliteDb, ImmediateTransactionsExcludeEachOther) {
  testing::TempDir dir;
  Expected<Database> a = Open(dir / "a.sqlite");
  Expected<Database> b = Open(dir / "a.sqlite");
  ASSERT_TRUE(a.ok() && b.ok());
  b->SetBusyTimeout(std::chrono::milliseconds(0));
  Expected<Transaction> first = Transaction::Begin(*a, Transaction::Mode::kImmediate);
  ASSERT_TRUE(first.ok());
  Expected<Transaction> second = Transaction::Begin(*b, Transaction::Mode::kImmediate);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.message().find("locked"), std::string::npos) << second.message();
}

TEST(SqliteDb, ConstraintViolationIsAnErrorValue) {
  testing::TempDir dir;
  Expected<Database> db = Open(dir / "a.sqlite");
  ASSERT_TRUE(db.ok());
  ASSERT_TRUE(db->Exec("CREATE TABLE t (i INTEGER PRIMARY KEY)").ok());
  ASSERT_TRUE(db->Exec("INSERT INTO t VALUES (1)").ok());
  Query insert(db->Prepare("INSERT INTO t VALUES (?1)"));
  insert.Bind(1, 1);
  Status status = insert.Run();
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("UNIQUE"), std::string::npos) << status.message();
}

TEST(SqliteDb, OpeningAMissingFileReadOnlyFails) {
  testing::TempDir dir;
  Expected<Database> db = Open(dir / "missing.sqlite", OpenMode::kReadOnly);
  ASSERT_FALSE(db.ok());
  EXPECT_NE(db.message().find("missing.sqlite"), std::string::npos);
}

}  // namespace
}  // namespace rio10::sqlite
