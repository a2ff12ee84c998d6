// A small RAII layer over SQLite (after MapLibre Native's sqlite3.hpp, STYLE.md): a move-only
// Database, Statements prepared once and cached by SQL text, a Query per execution (resets and
// clears its bindings when it ends) and a Transaction that rolls back unless Commit() ran.
// No sqlite3 type appears here. Lives in submissions/ (not server/) because the job queue in
// this layer needs it and layers only depend downwards.
// Thread safety: one Database per thread (SQLite "multi-thread" mode); share files, not handles.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "metrics/base/expected.h"

namespace rio10::sqlite {

class Database;

// A prepared statement owned by its Database's cache; use it through a Query.
class Statement {
 public:
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

 private:
  friend class Database;
  friend class Query;
  Statement() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One execution of a Statement. Bind indices are 1-based (SQLite's), column indices 0-based.
class Query {
 public:
  explicit Query(Statement& statement);
  ~Query();  // resets the statement and clears its bindings
  Query(const Query&) = delete;
  Query& operator=(const Query&) = delete;

  Query& Bind(int index, std::int64_t value);
  Query& Bind(int index, int value) { return Bind(index, static_cast<std::int64_t>(value)); }
  Query& Bind(int index, double value);
  Query& Bind(int index, std::string_view text);
  Query& Bind(int index, const char* text) { return Bind(index, std::string_view(text)); }
  Query& Bind(int index, const std::string& text) { return Bind(index, std::string_view(text)); }
  Query& BindBlob(int index, std::string_view bytes);
  Query& BindNull(int index);
  template <typename T>
  Query& Bind(int index, const std::optional<T>& value) {
    return value ? Bind(index, *value) : BindNull(index);
  }

  // Advances to the next row: true when a row is available, false when done; errors (a
  // constraint violation, a busy database after the timeout) carry SQLite's message.
  Expected<bool> Step();
  // Steps to completion, ignoring rows.
  Status Run();

  bool IsNull(int column) const;
  std::int64_t GetInt64(int column) const;
  double GetDouble(int column) const;
  std::string GetString(int column) const;  // TEXT or BLOB bytes
  std::optional<std::int64_t> GetOptionalInt64(int column) const;
  std::optional<double> GetOptionalDouble(int column) const;
  std::optional<std::string> GetOptionalString(int column) const;

  // Rows changed by this statement (after Step/Run).
  std::int64_t Changes() const;
  std::int64_t LastInsertRowId() const;

 private:
  Statement& statement_;
};

enum class OpenMode { kReadWriteCreate, kReadWrite, kReadOnly };

class Database {
 public:
  // Opens (or creates) the file. Fails with SQLite's message naming the path.
  static Expected<Database> Open(const std::filesystem::path& path,
                                 OpenMode mode = OpenMode::kReadWriteCreate);
  Database(Database&&) noexcept;
  Database& operator=(Database&&) noexcept;
  ~Database();

  // Runs one or more statements without results (schema scripts, PRAGMAs).
  Status Exec(std::string_view sql);
  // The cached prepared statement for this SQL text, prepared on first use. Throws
  // std::logic_error when the SQL does not compile (a programming error, not user input).
  Statement& Prepare(const std::string& sql);
  void SetBusyTimeout(std::chrono::milliseconds timeout);
  const std::filesystem::path& path() const;

 private:
  Database();
  friend class Transaction;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// BEGIN DEFERRED / IMMEDIATE / EXCLUSIVE, chosen by the caller: read-then-write work takes
// kImmediate so two writers never both read a stale row and then upgrade (SQLITE_BUSY).
class Transaction {
 public:
  enum class Mode { kDeferred, kImmediate, kExclusive };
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

}  // namespace rio10::sqlite
