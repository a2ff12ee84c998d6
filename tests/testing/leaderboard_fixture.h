// Tests only (header-only): a migrated leaderboard database with two users, ann (id 1) and
// ben (id 2), for tests of the queue, the board and the workers.
#pragma once

#include <filesystem>

#include "submissions/leaderboard_db.h"

namespace rio10::testing {

inline Expected<sql::Database> OpenLeaderboardWithUsers(const std::filesystem::path& path) {
  Expected<sql::Database> db = OpenLeaderboardDatabase(path);
  if (!db.ok()) return db;
  const Status users =
      db->Exec("INSERT INTO users (id, name, created_at) VALUES (1, 'ann', 0), (2, 'ben', 0)");
  if (!users.ok()) return users.error();
  return db;
}

}  // namespace rio10::testing
