#include "submissions/sqlite_db.h"

#include <sqlite3.h>

#include <stdexcept>
#include <unordered_map>
#include <utility>

namespace rio10::sqlite {
namespace {

Error SqliteError(sqlite3* db, std::string_view what) {
  return Error{std::string(what) + ": " + (db ? sqlite3_errmsg(db) : "out of memory")};
}

class SqliteStatement final : public sql::Statement {
 public:
  SqliteStatement(sqlite3* db, sqlite3_stmt* stmt, std::string sql)
      : db_(db), stmt_(stmt), sql_(std::move(sql)) {}
  ~SqliteStatement() override { sqlite3_finalize(stmt_); }

  void BindInt64(int index, std::int64_t value) override {
    sqlite3_bind_int64(stmt_, index, value);
  }
  void BindDouble(int index, double value) override { sqlite3_bind_double(stmt_, index, value); }
  void BindText(int index, std::string_view text) override {
    sqlite3_bind_text64(stmt_, index, text.data(), text.size(), SQLITE_TRANSIENT, SQLITE_UTF8);
  }
  void BindBlob(int index, std::string_view bytes) override {
    sqlite3_bind_blob64(stmt_, index, bytes.data(), bytes.size(), SQLITE_TRANSIENT);
  }
  void BindNull(int index) override { sqlite3_bind_null(stmt_, index); }

  Expected<bool> Step() override {
    const int rc = sqlite3_step(stmt_);
    violated_unique_ = rc == SQLITE_CONSTRAINT_UNIQUE || rc == SQLITE_CONSTRAINT_PRIMARYKEY;
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    return SqliteError(db_, "SQL '" + sql_.substr(0, 60) + "'");
  }

  bool IsNull(int column) const override {
    return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
  }
  std::int64_t GetInt64(int column) const override { return sqlite3_column_int64(stmt_, column); }
  double GetDouble(int column) const override { return sqlite3_column_double(stmt_, column); }
  std::string GetString(int column) const override {
    const void* data = sqlite3_column_blob(stmt_, column);
    const int size = sqlite3_column_bytes(stmt_, column);
    if (data == nullptr || size <= 0) return {};
    return std::string(static_cast<const char*>(data), static_cast<std::size_t>(size));
  }
  std::int64_t Changes() const override { return sqlite3_changes64(db_); }
  bool ViolatedUnique() const override { return violated_unique_; }
  void Reset() override {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
    violated_unique_ = false;
  }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_;
  std::string sql_;
  bool violated_unique_ = false;  // of the last Step (extended result codes are on)
};

class SqliteConnection final : public sql::Connection {
 public:
  SqliteConnection(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
  ~SqliteConnection() override {
    statements_.clear();  // finalize every statement before closing
    if (db_) sqlite3_close_v2(db_);
  }

  Status Exec(std::string_view sql) override {
    const std::string text(sql);
    char* message = nullptr;
    const int rc = sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &message);
    if (rc != SQLITE_OK) {
      std::string why = message ? message : sqlite3_errstr(rc);
      sqlite3_free(message);
      return Error{path_ + ": " + why};
    }
    return OkStatus();
  }

  sql::Statement& Prepare(const std::string& sql) override {
    auto found = statements_.find(sql);
    if (found != statements_.end()) return *found->second;
    sqlite3_stmt* stmt = nullptr;
    const int rc = sqlite3_prepare_v3(db_, sql.c_str(), static_cast<int>(sql.size()),
                                      SQLITE_PREPARE_PERSISTENT, &stmt, nullptr);
    if (rc != SQLITE_OK) {
      throw std::logic_error("cannot prepare '" + sql + "': " + sqlite3_errmsg(db_));
    }
    auto statement = std::make_unique<SqliteStatement>(db_, stmt, sql);
    sql::Statement& result = *statement;
    statements_.emplace(sql, std::move(statement));
    return result;
  }

  Status Begin(sql::TransactionMode mode) override {
    return Exec(mode == sql::TransactionMode::kImmediate ? "BEGIN IMMEDIATE" : "BEGIN DEFERRED");
  }
  sql::Backend backend() const override { return sql::Backend::kSqlite; }
  const std::string& location() const override { return path_; }
  bool Broken() const override { return false; }
  void SetBusyTimeout(std::chrono::milliseconds timeout) override {
    sqlite3_busy_timeout(db_, static_cast<int>(timeout.count()));
  }

  Expected<int> ReadSchemaVersion() override {
    sql::Query query(Prepare("PRAGMA user_version"));
    Expected<bool> row = query.Step();
    if (!row.ok()) return row.error();
    if (!*row) return Error{path_ + ": PRAGMA user_version returned no row"};
    return static_cast<int>(query.GetInt64(0));
  }
  Status WriteSchemaVersion(int version) override {
    return Exec("PRAGMA user_version = " + std::to_string(version));
  }
  // BEGIN IMMEDIATE already holds the write lock.
  Status LockForMigration() override { return OkStatus(); }
  std::string_view RowLockClause() const override { return ""; }
  std::string_view SkipLockedClause() const override { return ""; }

  std::string JsonSubset(std::string_view column,
                         std::initializer_list<std::string_view> members) const override {
    std::string sql = "json_object(";
    bool first = true;
    for (std::string_view member : members) {
      if (!first) sql += ", ";
      first = false;
      sql.append("'").append(member).append("', json(json_extract(").append(column);
      sql.append(", '$.").append(member).append("'))");
    }
    return sql + ")";
  }

 private:
  sqlite3* db_;
  std::string path_;
  std::unordered_map<std::string, std::unique_ptr<SqliteStatement>> statements_;
};

}  // namespace

Expected<sql::Database> Open(const std::filesystem::path& path, OpenMode mode) {
  int flags = SQLITE_OPEN_NOMUTEX;
  switch (mode) {
    case OpenMode::kReadWriteCreate:
      flags |= SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
      break;
    case OpenMode::kReadWrite:
      flags |= SQLITE_OPEN_READWRITE;
      break;
    case OpenMode::kReadOnly:
      flags |= SQLITE_OPEN_READONLY;
      break;
  }
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &db, flags, nullptr);
  if (rc != SQLITE_OK) {
    Error error = SqliteError(db, "cannot open database " + path.string());
    sqlite3_close_v2(db);
    return error;
  }
  sqlite3_extended_result_codes(db, 1);
  return sql::Database(std::make_unique<SqliteConnection>(db, path.string()));
}

}  // namespace rio10::sqlite
