#include "server/db_pool.h"

#include "submissions/leaderboard_db.h"

namespace rio10 {

Expected<DbPool::Lease> DbPool::Acquire() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!free_.empty()) {
      std::unique_ptr<sqlite::Database> db = std::move(free_.back());
      free_.pop_back();
      return Lease(*this, std::move(db));
    }
  }
  Expected<sqlite::Database> db = OpenLeaderboardDatabase(path_);
  if (!db.ok()) return db.error();
  return Lease(*this, std::make_unique<sqlite::Database>(std::move(*db)));
}

void DbPool::Return(std::unique_ptr<sqlite::Database> db) {
  const std::lock_guard<std::mutex> lock(mutex_);
  free_.push_back(std::move(db));
}

}  // namespace rio10
