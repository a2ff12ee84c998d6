// BackendTest with `db_`: the leaderboard database at `database_`, migrated and opened in SetUp.
// A subclass's SetUp calls LeaderboardBackendTest::SetUp() first and returns when IsSkipped()
// or HasFatalFailure().
#pragma once

#include <gtest/gtest.h>

#include <optional>

#include "submissions/leaderboard_db.h"
#include "tests/testing/backend_test.h"

namespace rio10::testing {

class LeaderboardBackendTest : public BackendTest {
 protected:
  void SetUp() override {
    BackendTest::SetUp();
    if (IsSkipped()) return;
    Expected<sql::Database> db = OpenLeaderboardDatabase(database_);
    ASSERT_TRUE(db.ok()) << db.message();
    db_.emplace(std::move(*db));
  }

  std::optional<sql::Database> db_;
};

}  // namespace rio10::testing
