#include "submissions/sqlite_db.h"

#include <sqlite3.h>

#include <stdexcept>
#include <unordered_map>
#include <utility>

namespace rio10::sqlite {

struct Statement::Impl {
  sqlite3* db = nullptr;
  sqlite3_stmt* stmt = nullptr;
  std::string sql;
};

Statement::~Statement() {
  if (impl_ && impl_->stmt) sqlite3_finalize(impl_->stmt);
}

struct Database::Impl {
  sqlite3* db = nullptr;
  std::filesystem::path path;
  std::unordered_map<std::string, std::unique_ptr<Statement>> statements;
  ~Impl() {
    statements.clear();  // finalize every statement before closing
    if (db) sqlite3_close_v2(db);
  }
};

namespace {

Error SqliteError(sqlite3* db, std::string_view what) {
  return Error{std::string(what) + ": " + (db ? sqlite3_errmsg(db) : "out of memory")};
}

}  // namespace

Query::Query(Statement& statement) : statement_(statement) {}

Query::~Query() {
  sqlite3_reset(statement_.impl_->stmt);
  sqlite3_clear_bindings(statement_.impl_->stmt);
}

Query& Query::Bind(int index, std::int64_t value) {
  sqlite3_bind_int64(statement_.impl_->stmt, index, value);
  return *this;
}
Query& Query::Bind(int index, double value) {
  sqlite3_bind_double(statement_.impl_->stmt, index, value);
  return *this;
}
Query& Query::Bind(int index, std::string_view text) {
  sqlite3_bind_text64(statement_.impl_->stmt, index, text.data(), text.size(), SQLITE_TRANSIENT,
                      SQLITE_UTF8);
  return *this;
}
Query& Query::BindBlob(int index, std::string_view bytes) {
  sqlite3_bind_blob64(statement_.impl_->stmt, index, bytes.data(), bytes.size(), SQLITE_TRANSIENT);
  return *this;
}
Query& Query::BindNull(int index) {
  sqlite3_bind_null(statement_.impl_->stmt, index);
  return *this;
}

Expected<bool> Query::Step() {
  const int rc = sqlite3_step(statement_.impl_->stmt);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  return SqliteError(statement_.impl_->db, "SQL '" + statement_.impl_->sql.substr(0, 60) + "'");
}

Status Query::Run() {
  while (true) {
    Expected<bool> row = Step();
    if (!row.ok()) return row.error();
    if (!*row) return OkStatus();
  }
}

bool Query::IsNull(int column) const {
  return sqlite3_column_type(statement_.impl_->stmt, column) == SQLITE_NULL;
}
std::int64_t Query::GetInt64(int column) const {
  return sqlite3_column_int64(statement_.impl_->stmt, column);
}
double Query::GetDouble(int column) const {
  return sqlite3_column_double(statement_.impl_->stmt, column);
}
std::string Query::GetString(int column) const {
  sqlite3_stmt* stmt = statement_.impl_->stmt;
  const void* data = sqlite3_column_blob(stmt, column);
  const int size = sqlite3_column_bytes(stmt, column);
  if (data == nullptr || size <= 0) return {};
  return std::string(static_cast<const char*>(data), static_cast<std::size_t>(size));
}
std::optional<std::int64_t> Query::GetOptionalInt64(int column) const {
  if (IsNull(column)) return std::nullopt;
  return GetInt64(column);
}
std::optional<double> Query::GetOptionalDouble(int column) const {
  if (IsNull(column)) return std::nullopt;
  return GetDouble(column);
}
std::optional<std::string> Query::GetOptionalString(int column) const {
  if (IsNull(column)) return std::nullopt;
  return GetString(column);
}
std::int64_t Query::Changes() const { return sqlite3_changes64(statement_.impl_->db); }
std::int64_t Query::LastInsertRowId() const {
  return sqlite3_last_insert_rowid(statement_.impl_->db);
}

Database::Database() : impl_(std::make_unique<Impl>()) {}
Database::Database(Database&&) noexcept = default;
Database& Database::operator=(Database&&) noexcept = default;
Database::~Database() = default;

Expected<Database> Database::Open(const std::filesystem::path& path, OpenMode mode) {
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
  Database database;
  database.impl_->path = path;
  const int rc = sqlite3_open_v2(path.c_str(), &database.impl_->db, flags, nullptr);
  if (rc != SQLITE_OK) {
    return SqliteError(database.impl_->db, "cannot open database " + path.string());
  }
  sqlite3_extended_result_codes(database.impl_->db, 1);
  return database;
}

Status Database::Exec(std::string_view sql) {
  const std::string text(sql);
  char* message = nullptr;
  const int rc = sqlite3_exec(impl_->db, text.c_str(), nullptr, nullptr, &message);
  if (rc != SQLITE_OK) {
    std::string why = message ? message : sqlite3_errstr(rc);
    sqlite3_free(message);
    return Error{impl_->path.string() + ": " + why};
  }
  return OkStatus();
}

Statement& Database::Prepare(const std::string& sql) {
  auto found = impl_->statements.find(sql);
  if (found != impl_->statements.end()) return *found->second;
  std::unique_ptr<Statement> statement(new Statement());  // private constructor
  statement->impl_ = std::make_unique<Statement::Impl>();
  statement->impl_->db = impl_->db;
  statement->impl_->sql = sql;
  const int rc = sqlite3_prepare_v3(impl_->db, sql.c_str(), static_cast<int>(sql.size()),
                                    SQLITE_PREPARE_PERSISTENT, &statement->impl_->stmt, nullptr);
  if (rc != SQLITE_OK) {
    throw std::logic_error("cannot prepare '" + sql + "': " + sqlite3_errmsg(impl_->db));
  }
  Statement& result = *statement;
  impl_->statements.emplace(sql, std::move(statement));
  return result;
}

void Database::SetBusyTimeout(std::chrono::milliseconds timeout) {
  sqlite3_busy_timeout(impl_->db, static_cast<int>(timeout.count()));
}

const std::filesystem::path& Database::path() const { return impl_->path; }

Expected<Transaction> Transaction::Begin(Database& db, Mode mode) {
  const char* sql = mode == Mode::kImmediate   ? "BEGIN IMMEDIATE"
                    : mode == Mode::kExclusive ? "BEGIN EXCLUSIVE"
                                               : "BEGIN DEFERRED";
  Status begun = db.Exec(sql);
  if (!begun.ok()) return begun.error();
  return Transaction(db);
}

Transaction::Transaction(Transaction&& other) noexcept : db_(other.db_), open_(other.open_) {
  other.open_ = false;
}

Transaction::~Transaction() {
  if (open_) (void)db_->Exec("ROLLBACK");
}

Status Transaction::Commit() {
  Status committed = db_->Exec("COMMIT");
  if (committed.ok()) open_ = false;
  return committed;
}

}  // namespace rio10::sqlite
