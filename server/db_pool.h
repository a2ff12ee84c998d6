// The database connections of one server process: a connection per concurrent request
// (connections are not shared across threads), at most `max_connections` open at once (a
// request waits up to `acquire_timeout` for a free one, then gets the 503 answer). A leased
// connection goes back to the pool when the lease ends; a lost one (a PostgreSQL restart) is
// dropped together with the idle ones, which share its fate, and the next request reconnects.
#pragma once

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <memory>
#include <mutex>
#include <vector>

#include "metrics/base/expected.h"
#include "submissions/leaderboard_db.h"
#include "submissions/sql_db.h"

namespace rio10 {

class DbPool {
 public:
  explicit DbPool(std::filesystem::path location, int max_connections = 64,
                  std::chrono::milliseconds acquire_timeout = std::chrono::seconds(5),
                  LeaderboardDbOptions db_options = {})
      : location_(std::move(location)),
        max_connections_(max_connections),
        acquire_timeout_(acquire_timeout),
        db_options_(db_options) {}

  class Lease {
   public:
    Lease(DbPool& pool, std::unique_ptr<sql::Database> db) : pool_(pool), db_(std::move(db)) {}
    ~Lease() {
      if (db_) pool_.Return(std::move(db_));
    }
    Lease(Lease&&) = default;
    sql::Database& operator*() { return *db_; }
    sql::Database* operator->() { return db_.get(); }

   private:
    DbPool& pool_;
    std::unique_ptr<sql::Database> db_;
  };

  // A free connection, or a new one (opened like every process opens the database).
  Expected<Lease> Acquire();
  int open_connections() const;

 private:
  void Return(std::unique_ptr<sql::Database> db);
  std::filesystem::path location_;
  int max_connections_;
  std::chrono::milliseconds acquire_timeout_;
  LeaderboardDbOptions db_options_;  // the statement timeout of every connection
  mutable std::mutex mutex_;
  std::condition_variable returned_;
  int open_ = 0;  // leased + free
  std::vector<std::unique_ptr<sql::Database>> free_;
};

}  // namespace rio10
