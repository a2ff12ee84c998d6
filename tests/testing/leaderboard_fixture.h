// Tests only (header-only): a migrated leaderboard database with two users, ann (id 1) and
// ben (id 2), for tests of the queue, the board and the workers; and one number read from a
// database the way a test outside the process under test reads it; ann's queued val upload.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "submissions/crypto.h"
#include "submissions/job_queue.h"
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

// The single integer `sql` selects from the database at `location` (opened and migrated),
// -1 when it cannot be opened or the query fails.
inline std::int64_t QueryCount(const std::filesystem::path& location, const std::string& sql) {
  Expected<sql::Database> db = OpenLeaderboardDatabase(location);
  if (!db.ok()) return -1;
  const Expected<std::int64_t> value = sql::QueryInt64(*db, sql);
  return value.ok() ? *value : -1;
}

// ann's val submission "pred.txt" (method "m") of a file holding `contents`, queued under
// limits of 100 a day: its id, 0 when it was refused or failed.
inline std::int64_t EnqueueValSubmission(sql::Database& db, const std::string& contents,
                                         std::int64_t now_s) {
  NewSubmission s;
  s.user_id = 1;
  s.split = "val";
  s.method = "m";
  s.content_sha256 = Sha256Hex(contents);
  s.file_name = "pred.txt";
  s.validation_json = "{}";
  const Expected<EnqueueOutcome> outcome = EnqueueSubmission(db, s, now_s, {100, 100});
  return outcome.ok() ? outcome->id.value_or(0) : 0;
}

}  // namespace rio10::testing
