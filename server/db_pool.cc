#include "server/db_pool.h"

#include "submissions/leaderboard_db.h"

namespace rio10 {

Expected<DbPool::Lease> DbPool::Acquire() {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    const bool available = returned_.wait_for(
        lock, acquire_timeout_, [&] { return !free_.empty() || open_ < max_connections_; });
    if (!available) {
      return Error{"all " + std::to_string(max_connections_) +
                   " database connections are busy; try again shortly"};
    }
    if (!free_.empty()) {
      std::unique_ptr<sql::Database> db = std::move(free_.back());
      free_.pop_back();
      return Lease(*this, std::move(db));
    }
    ++open_;  // reserved while connecting, outside the lock
  }
  Expected<sql::Database> db = OpenLeaderboardDatabase(location_, db_options_);
  if (!db.ok()) {
    const std::lock_guard<std::mutex> lock(mutex_);
    --open_;
    returned_.notify_one();
    return db.error();
  }
  return Lease(*this, std::make_unique<sql::Database>(std::move(*db)));
}

int DbPool::open_connections() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return open_;
}

void DbPool::Return(std::unique_ptr<sql::Database> db) {
  std::vector<std::unique_ptr<sql::Database>> dropped;  // closed outside the lock
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (db->Broken()) {
      // The server went away: the idle connections are lost too.
      open_ -= 1 + static_cast<int>(free_.size());
      dropped.swap(free_);
      dropped.push_back(std::move(db));
    } else {
      free_.push_back(std::move(db));
    }
  }
  returned_.notify_all();
}

}  // namespace rio10
