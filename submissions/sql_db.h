// The storage interface of the leaderboard database: one Database handle over a backend
// connection (SQLite, submissions/sqlite_db.h, or PostgreSQL, submissions/postgres_db.h),
// statements prepared once per connection and cached by SQL text, a Query per execution
// (resets and clears its bindings when it ends) and a Transaction that rolls back unless
// Commit() ran. Callers write one SQL text for both backends: numbered placeholders `?1`
// (PostgreSQL's backend turns them into `$1`), `INSERT ... ON CONFLICT`, `RETURNING`; what
// differs (row locks, claiming, JSON extraction, the schema version) is asked of the Database.
// Thread safety: one Database per thread; share the database, not handles.
#pragma once

#include <chrono>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "metrics/base/expected.h"

namespace rio10::sql {

enum class Backend { kSqlite, kPostgres };

// A prepared statement of one backend, owned by its connection's cache; used through a Query.
// Bind indices are 1-based, column indices 0-based.
class Statement {
 public:
  virtual ~Statement() = default;
  virtual void BindInt64(int index, std::int64_t value) = 0;
  virtual void BindDouble(int index, double value) = 0;
  virtual void BindText(int index, std::string_view text) = 0;
  virtual void BindBlob(int index, std::string_view bytes) = 0;
  virtual void BindNull(int index) = 0;
  virtual Expected<bool> Step() = 0;
  virtual bool IsNull(int column) const = 0;
  virtual std::int64_t GetInt64(int column) const = 0;  // booleans read as 0/1
  virtual double GetDouble(int column) const = 0;
  virtual std::string GetString(int column) const = 0;  // text or blob bytes
  virtual std::int64_t Changes() const = 0;             // rows changed by the last run
  virtual void Reset() = 0;                             // ends the run, clears the bindings
  // True when the last Step failed on a UNIQUE or PRIMARY KEY constraint (PostgreSQL: SQLSTATE
  // 23505; SQLite: SQLITE_CONSTRAINT_UNIQUE or _PRIMARYKEY), decided from the code, not the text.
  virtual bool ViolatedUnique() const = 0;
};

enum class TransactionMode {
  kDeferred,   // reads first
  kImmediate,  // read-then-write work: SQLite takes the write lock at BEGIN
};

// One backend's connection. Implementations: sqlite_db.cc, postgres_db.cc.
class Connection {
 public:
  virtual ~Connection() = default;
  virtual Status Exec(std::string_view sql) = 0;
  // Throws std::logic_error when the SQL does not compile where the backend can tell at once.
  virtual Statement& Prepare(const std::string& sql) = 0;
  virtual Status Begin(TransactionMode mode) = 0;
  virtual Backend backend() const = 0;
  // The file path or the connection URI without its password (for messages).
  virtual const std::string& location() const = 0;
  // True once the connection is known to be lost (the server restarted): drop it.
  virtual bool Broken() const = 0;
  virtual void SetBusyTimeout(std::chrono::milliseconds timeout) = 0;
  // The schema version (SQLite's PRAGMA user_version; a table in PostgreSQL) and its update
  // inside the migration transaction.
  virtual Expected<int> ReadSchemaVersion() = 0;
  virtual Status WriteSchemaVersion(int version) = 0;
  // Makes concurrent migrations of one database wait for each other (inside a transaction).
  virtual Status LockForMigration() = 0;
  // Appended to a SELECT inside a transaction: locks the rows read until COMMIT ("" in SQLite,
  // whose write transaction already excludes other writers).
  virtual std::string_view RowLockClause() const = 0;
  // Appended to the SELECT that picks a job to claim: other claimers skip the locked row.
  virtual std::string_view SkipLockedClause() const = 0;
  // An SQL expression: the JSON object {member: column's JSON text at member, ...} as text.
  virtual std::string JsonSubset(std::string_view column,
                                 std::initializer_list<std::string_view> members) const = 0;
};

class Database {
 public:
  explicit Database(std::unique_ptr<Connection> connection) : connection_(std::move(connection)) {}
  Database(Database&&) noexcept = default;
  Database& operator=(Database&&) noexcept = default;

  // Runs one or more statements without results (schema scripts, settings).
  Status Exec(std::string_view sql) { return connection_->Exec(sql); }
  // The cached prepared statement for this SQL text.
  Statement& Prepare(const std::string& sql) { return connection_->Prepare(sql); }
  void SetBusyTimeout(std::chrono::milliseconds timeout) { connection_->SetBusyTimeout(timeout); }
  const std::string& location() const { return connection_->location(); }
  Backend backend() const { return connection_->backend(); }
  bool Broken() const { return connection_->Broken(); }
  Connection& connection() { return *connection_; }
  const Connection& connection() const { return *connection_; }

 private:
  std::unique_ptr<Connection> connection_;
};

// One execution of a Statement.
class Query {
 public:
  explicit Query(Statement& statement) : statement_(statement) {}
  ~Query() { statement_.Reset(); }
  Query(const Query&) = delete;
  Query& operator=(const Query&) = delete;

  Query& Bind(int index, std::int64_t value) {
    statement_.BindInt64(index, value);
    return *this;
  }
  Query& Bind(int index, int value) { return Bind(index, static_cast<std::int64_t>(value)); }
  Query& Bind(int index, double value) {
    statement_.BindDouble(index, value);
    return *this;
  }
  Query& Bind(int index, std::string_view text) {
    statement_.BindText(index, text);
    return *this;
  }
  Query& Bind(int index, const char* text) { return Bind(index, std::string_view(text)); }
  Query& Bind(int index, const std::string& text) { return Bind(index, std::string_view(text)); }
  Query& BindBlob(int index, std::string_view bytes) {
    statement_.BindBlob(index, bytes);
    return *this;
  }
  Query& BindNull(int index) {
    statement_.BindNull(index);
    return *this;
  }
  template <typename T>
  Query& Bind(int index, const std::optional<T>& value) {
    return value ? Bind(index, *value) : BindNull(index);
  }

  // Advances to the next row: true when a row is available, false when done; errors (a
  // constraint violation, a busy database after the timeout, a lost connection) carry the
  // backend's message.
  Expected<bool> Step() { return statement_.Step(); }
  // Steps to completion, ignoring rows.
  Status Run();

  bool IsNull(int column) const { return statement_.IsNull(column); }
  std::int64_t GetInt64(int column) const { return statement_.GetInt64(column); }
  double GetDouble(int column) const { return statement_.GetDouble(column); }
  std::string GetString(int column) const { return statement_.GetString(column); }
  std::optional<std::int64_t> GetOptionalInt64(int column) const;
  std::optional<double> GetOptionalDouble(int column) const;
  std::optional<std::string> GetOptionalString(int column) const;
  std::int64_t Changes() const { return statement_.Changes(); }
  // After a failed Step or Run: the row would have duplicated a unique key (a concurrent
  // writer got there first), so the caller can answer "already exists".
  bool ViolatedUnique() const { return statement_.ViolatedUnique(); }

 private:
  Statement& statement_;
};

class Transaction {
 public:
  using Mode = TransactionMode;
  // Use Begin(); the constructor is private so a failed BEGIN is a value, not an exception.
  static Expected<Transaction> Begin(Database& db, Mode mode);
  Transaction(Transaction&& other) noexcept;
  Transaction& operator=(Transaction&&) = delete;
  ~Transaction();  // ROLLBACK unless Commit() succeeded
  Status Commit();

 private:
  explicit Transaction(Database& db) : db_(&db) {}
  Database* db_;
  bool open_ = true;
};

// The first row's first column of a query without parameters as an integer (counts, tests).
Expected<std::int64_t> QueryInt64(Database& db, const std::string& sql);

}  // namespace rio10::sql
