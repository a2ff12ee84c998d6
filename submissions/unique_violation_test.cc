// Query::ViolatedUnique on both backends (an SQLite file and a fresh PostgreSQL database) with
// the real schema: set by a duplicate UNIQUE or PRIMARY KEY value, from the backend's code
// (SQLSTATE 23505, SQLITE_CONSTRAINT_UNIQUE/_PRIMARYKEY), and by nothing else.
#include <gtest/gtest.h>

#include "submissions/leaderboard_db.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/leaderboard_backend_test.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

class UniqueViolationTest : public testing::LeaderboardBackendTest {
 protected:
  // Runs the insert of a user row; returns whether it failed and ViolatedUnique afterwards.
  std::pair<bool, bool> InsertUser(std::optional<std::int64_t> id, std::string_view name,
                                   std::optional<std::int64_t> created_at) {
    if (!id) {
      sql::Query insert(db_->Prepare("INSERT INTO users (name, created_at) VALUES (?1, ?2)"));
      insert.Bind(1, name).Bind(2, created_at);
      const Status run = insert.Run();
      return {!run.ok(), insert.ViolatedUnique()};
    }
    sql::Query insert(db_->Prepare("INSERT INTO users (id, name, created_at) VALUES (?1, ?2, ?3)"));
    insert.Bind(1, *id).Bind(2, name).Bind(3, created_at);
    const Status run = insert.Run();
    return {!run.ok(), insert.ViolatedUnique()};
  }
};

TEST_P(UniqueViolationTest, IsSetByADuplicateKeyOnly) {
  EXPECT_EQ(InsertUser(7, "ann", 0), std::make_pair(false, false));
  EXPECT_EQ(InsertUser(std::nullopt, "ann", 0), std::make_pair(true, true));  // UNIQUE name
  EXPECT_EQ(InsertUser(7, "ben", 0), std::make_pair(true, true));             // PRIMARY KEY
  // Another constraint (NOT NULL) fails without it; a later success clears it.
  EXPECT_EQ(InsertUser(std::nullopt, "ben", std::nullopt), std::make_pair(true, false));
  EXPECT_EQ(InsertUser(std::nullopt, "ann", 0), std::make_pair(true, true));
  EXPECT_EQ(InsertUser(8, "ben", 0), std::make_pair(false, false));
  // A foreign key failure is not a duplicate either.
  sql::Query token(db_->Prepare(
      "INSERT INTO api_tokens (user_id, token_sha256, created_at) VALUES (999, 'x', 0)"));
  EXPECT_FALSE(token.Run().ok());
  EXPECT_FALSE(token.ViolatedUnique());
}

RIO10_INSTANTIATE_BACKENDS(UniqueViolationTest);

}  // namespace
}  // namespace rio10
