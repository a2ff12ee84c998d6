// One SQLite connection per concurrent request (connections are not shared across threads):
// a leased connection goes back to the pool when the lease ends.
#pragma once

#include <filesystem>
#include <memory>
#include <mutex>
#include <vector>

#include "metrics/base/expected.h"
#include "submissions/sqlite_db.h"

namespace rio10 {

class DbPool {
 public:
  explicit DbPool(std::filesystem::path path) : path_(std::move(path)) {}

  class Lease {
   public:
    Lease(DbPool& pool, std::unique_ptr<sqlite::Database> db) : pool_(pool), db_(std::move(db)) {}
    ~Lease() {
      if (db_) pool_.Return(std::move(db_));
    }
    Lease(Lease&&) = default;
    sqlite::Database& operator*() { return *db_; }
    sqlite::Database* operator->() { return db_.get(); }

   private:
    DbPool& pool_;
    std::unique_ptr<sqlite::Database> db_;
  };

  // A free connection, or a new one (opened like every process opens the database).
  Expected<Lease> Acquire();

 private:
  void Return(std::unique_ptr<sqlite::Database> db);
  std::filesystem::path path_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<sqlite::Database>> free_;
};

}  // namespace rio10
