#include "submissions/postgres_db.h"

#include <libpq-fe.h>

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <unordered_map>
#include <utility>
#include <vector>

namespace rio10::postgres {
namespace {

// Type oids of pg_type.h (server headers are not installed with libpq-dev).
constexpr Oid kBoolOid = 16;
constexpr Oid kByteaOid = 17;
constexpr Oid kInt8Oid = 20;
constexpr Oid kTextOid = 25;
constexpr Oid kFloat8Oid = 701;
constexpr std::string_view kUniqueViolation = "23505";  // SQLSTATE unique_violation

std::string Trimmed(const char* message) {
  std::string text = message ? message : "";
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

int CountParameters(std::string_view sql) {
  int count = 0;
  bool in_literal = false;
  for (std::size_t i = 0; i < sql.size(); ++i) {
    if (sql[i] == '\'') in_literal = !in_literal;
    if (in_literal || sql[i] != '$') continue;
    int value = 0;
    std::size_t j = i + 1;
    while (j < sql.size() && sql[j] >= '0' && sql[j] <= '9') value = value * 10 + (sql[j++] - '0');
    count = std::max(count, value);
  }
  return count;
}

class PgConnection;

class PgStatement final : public sql::Statement {
 public:
  PgStatement(PgConnection& connection, std::string sql);
  ~PgStatement() override { Clear(); }

  void BindInt64(int index, std::int64_t value) override {
    Set(index, std::to_string(value), kInt8Oid, 0);
  }
  void BindDouble(int index, double value) override {
    char text[64];
    std::snprintf(text, sizeof(text), "%.17g", value);
    Set(index, text, kFloat8Oid, 0);
  }
  void BindText(int index, std::string_view text) override {
    Set(index, std::string(text), kTextOid, 0);
  }
  void BindBlob(int index, std::string_view bytes) override {
    Set(index, std::string(bytes), kByteaOid, 1);
  }
  void BindNull(int index) override {
    if (Slot(index)) {
      values_[index - 1].reset();
      types_[index - 1] = 0;
    }
  }
  Expected<bool> Step() override;
  bool IsNull(int column) const override {
    return result_ == nullptr || PQgetisnull(result_, row_, column) != 0;
  }
  std::int64_t GetInt64(int column) const override {
    if (IsNull(column)) return 0;
    const char* text = PQgetvalue(result_, row_, column);
    if (PQftype(result_, column) == kBoolOid) return text[0] == 't' ? 1 : 0;
    return std::strtoll(text, nullptr, 10);
  }
  double GetDouble(int column) const override {
    if (IsNull(column)) return 0.0;
    return std::strtod(PQgetvalue(result_, row_, column), nullptr);
  }
  std::string GetString(int column) const override {
    if (IsNull(column)) return {};
    const char* text = PQgetvalue(result_, row_, column);
    if (PQftype(result_, column) != kByteaOid) {
      return std::string(text, static_cast<std::size_t>(PQgetlength(result_, row_, column)));
    }
    std::size_t size = 0;
    unsigned char* bytes = PQunescapeBytea(reinterpret_cast<const unsigned char*>(text), &size);
    if (bytes == nullptr) return {};
    std::string out(reinterpret_cast<const char*>(bytes), size);
    PQfreemem(bytes);
    return out;
  }
  std::int64_t Changes() const override { return changes_; }
  bool ViolatedUnique() const override { return violated_unique_; }
  void Reset() override {
    Clear();
    violated_unique_ = false;
    std::fill(values_.begin(), values_.end(), std::nullopt);
    std::fill(types_.begin(), types_.end(), Oid{0});
    std::fill(formats_.begin(), formats_.end(), 0);
  }

 private:
  bool Slot(int index) const { return index >= 1 && index <= static_cast<int>(values_.size()); }
  void Set(int index, std::string value, Oid type, int format) {
    if (!Slot(index)) return;  // like SQLite: binding a missing index has no effect
    values_[index - 1] = std::move(value);
    types_[index - 1] = type;
    formats_[index - 1] = format;
  }
  void Clear() {
    if (result_ != nullptr) PQclear(result_);
    result_ = nullptr;
    row_ = -1;
  }

  PgConnection& connection_;
  std::string sql_;
  std::vector<std::optional<std::string>> values_;
  std::vector<Oid> types_;
  std::vector<int> formats_;
  PGresult* result_ = nullptr;
  int row_ = -1;
  std::int64_t changes_ = 0;
  bool violated_unique_ = false;
};

class PgConnection final : public sql::Connection {
 public:
  PgConnection(PGconn* conn, std::string location) : conn_(conn), location_(std::move(location)) {}
  ~PgConnection() override {
    statements_.clear();
    PQfinish(conn_);
  }

  PGconn* conn() { return conn_; }

  Error Failure(std::string_view what, PGresult* result) {
    std::string message = Trimmed(result ? PQresultErrorMessage(result) : PQerrorMessage(conn_));
    if (message.empty()) message = Trimmed(PQerrorMessage(conn_));
    // No SQLSTATE (libpq's own failure: the socket closed), a connection exception (08) or
    // a server shutdown (57P01-57P03): the connection is lost.
    const char* state = result ? PQresultErrorField(result, PG_DIAG_SQLSTATE) : nullptr;
    const std::string sqlstate = state ? state : "";
    if (PQstatus(conn_) == CONNECTION_BAD || sqlstate.empty() || sqlstate.rfind("08", 0) == 0 ||
        sqlstate.rfind("57P0", 0) == 0) {
      broken_ = true;
      message = "the database connection was lost (" + message + ")";
    }
    return Error{location_ + ": " + std::string(what) + ": " + message};
  }

  Status Exec(std::string_view sql) override {
    const std::string text(sql);
    PGresult* result = PQexec(conn_, text.c_str());
    const ExecStatusType status = result ? PQresultStatus(result) : PGRES_FATAL_ERROR;
    if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
      Error error = Failure("SQL '" + text.substr(0, 60) + "'", result);
      PQclear(result);
      return error;
    }
    PQclear(result);
    return OkStatus();
  }

  sql::Statement& Prepare(const std::string& sql) override {
    auto found = statements_.find(sql);
    if (found != statements_.end()) return *found->second;
    auto statement = std::make_unique<PgStatement>(*this, DollarPlaceholders(sql));
    sql::Statement& result = *statement;
    statements_.emplace(sql, std::move(statement));
    return result;
  }

  // READ COMMITTED; read-then-write work locks its rows (RowLockClause) or claims with
  // SkipLockedClause, so no serialisation failures need retrying.
  Status Begin(sql::TransactionMode) override { return Exec("BEGIN"); }
  sql::Backend backend() const override { return sql::Backend::kPostgres; }
  const std::string& location() const override { return location_; }
  bool Broken() const override { return broken_ || PQstatus(conn_) == CONNECTION_BAD; }
  void SetBusyTimeout(std::chrono::milliseconds timeout) override {
    (void)Exec("SET lock_timeout = " + std::to_string(timeout.count()));
  }

  Expected<int> ReadSchemaVersion() override {
    sql::Query exists(Prepare("SELECT to_regclass('rio10_schema_version') IS NOT NULL"));
    Expected<bool> row = exists.Step();
    if (!row.ok()) return row.error();
    if (!*row || exists.GetInt64(0) == 0) return 0;
    sql::Query version(Prepare("SELECT COALESCE(MAX(version), 0) FROM rio10_schema_version"));
    row = version.Step();
    if (!row.ok()) return row.error();
    return static_cast<int>(version.GetInt64(0));
  }
  Status WriteSchemaVersion(int version) override {
    return Exec(
        "CREATE TABLE IF NOT EXISTS rio10_schema_version (version INTEGER NOT NULL); "
        "DELETE FROM rio10_schema_version; INSERT INTO rio10_schema_version VALUES (" +
        std::to_string(version) + ")");
  }
  // A transaction-scoped advisory lock (the key spells "rio10mig").
  Status LockForMigration() override { return Exec("SELECT pg_advisory_xact_lock(7235257851)"); }
  std::string_view RowLockClause() const override { return " FOR UPDATE"; }
  std::string_view SkipLockedClause() const override { return " FOR UPDATE SKIP LOCKED"; }
  std::string JsonSubset(std::string_view column,
                         std::initializer_list<std::string_view> members) const override {
    std::string sql = "json_build_object(";
    bool first = true;
    for (std::string_view member : members) {
      if (!first) sql += ", ";
      first = false;
      sql.append("'").append(member).append("', (").append(column).append(")::json -> '");
      sql.append(member).append("'");
    }
    return sql + ")::text";
  }

 private:
  PGconn* conn_;
  std::string location_;
  bool broken_ = false;
  std::unordered_map<std::string, std::unique_ptr<PgStatement>> statements_;
};

PgStatement::PgStatement(PgConnection& connection, std::string sql)
    : connection_(connection), sql_(std::move(sql)) {
  const int count = CountParameters(sql_);
  values_.resize(static_cast<std::size_t>(count));
  types_.resize(static_cast<std::size_t>(count), 0);
  formats_.resize(static_cast<std::size_t>(count), 0);
}

Expected<bool> PgStatement::Step() {
  if (result_ == nullptr) {
    violated_unique_ = false;
    std::vector<const char*> values(values_.size(), nullptr);
    std::vector<int> lengths(values_.size(), 0);
    for (std::size_t i = 0; i < values_.size(); ++i) {
      if (!values_[i]) continue;
      values[i] = values_[i]->data();
      lengths[i] = static_cast<int>(values_[i]->size());
    }
    result_ = PQexecParams(connection_.conn(), sql_.c_str(), static_cast<int>(values_.size()),
                           types_.data(), values.data(), lengths.data(), formats_.data(), 0);
    const ExecStatusType status = result_ ? PQresultStatus(result_) : PGRES_FATAL_ERROR;
    if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
      const char* state = result_ ? PQresultErrorField(result_, PG_DIAG_SQLSTATE) : nullptr;
      violated_unique_ = state != nullptr && std::string_view(state) == kUniqueViolation;
      Error error = connection_.Failure("SQL '" + sql_.substr(0, 60) + "'", result_);
      Clear();
      changes_ = 0;
      return error;
    }
    const char* tuples = PQcmdTuples(result_);
    changes_ = tuples && *tuples ? std::strtoll(tuples, nullptr, 10) : 0;
    row_ = -1;
  }
  ++row_;
  return row_ < PQntuples(result_);
}

}  // namespace

bool IsConnectionUri(std::string_view location) {
  return location.rfind("postgresql://", 0) == 0 || location.rfind("postgres://", 0) == 0;
}

std::string RedactedUri(std::string_view uri) {
  const std::size_t scheme = uri.find("://");
  if (scheme == std::string_view::npos) return std::string(uri);
  const std::size_t at = uri.find('@', scheme + 3);
  if (at == std::string_view::npos) return std::string(uri);
  const std::size_t colon = uri.find(':', scheme + 3);
  if (colon == std::string_view::npos || colon > at) return std::string(uri);
  return std::string(uri.substr(0, colon + 1)) + "***" + std::string(uri.substr(at));
}

std::string DollarPlaceholders(std::string_view sql) {
  std::string out;
  out.reserve(sql.size() + 8);
  bool in_literal = false;
  int highest = 0;
  for (std::size_t i = 0; i < sql.size(); ++i) {
    const char c = sql[i];
    if (c == '\'') in_literal = !in_literal;
    if (in_literal || c != '?') {
      out += c;
      continue;
    }
    int value = 0;
    std::size_t j = i + 1;
    while (j < sql.size() && sql[j] >= '0' && sql[j] <= '9') value = value * 10 + (sql[j++] - '0');
    if (j == i + 1) value = highest + 1;  // a bare `?`: the next number, as in SQLite
    highest = std::max(highest, value);
    out += '$';
    out += std::to_string(value);
    i = j - 1;
  }
  return out;
}

Expected<sql::Database> Connect(std::string_view uri, const ConnectOptions& options) {
  const std::string text(uri);
  const std::string timeout = std::to_string(options.connect_timeout_s);
  const char* keys[] = {"dbname", "connect_timeout", "application_name", nullptr};
  const char* values[] = {text.c_str(), timeout.c_str(), "rio10", nullptr};
  PGconn* conn = PQconnectdbParams(keys, values, /*expand_dbname=*/1);
  const std::string location = RedactedUri(uri);
  if (conn == nullptr) return Error{"cannot connect to " + location + ": out of memory"};
  if (PQstatus(conn) != CONNECTION_OK) {
    Error error{"cannot connect to " + location + ": " + Trimmed(PQerrorMessage(conn))};
    PQfinish(conn);
    return error;
  }
  auto connection = std::make_unique<PgConnection>(conn, location);
  // Notices (e.g. "relation already exists, skipping") are not for the service's log.
  PQsetNoticeProcessor(
      conn, [](void*, const char*) {}, nullptr);
  Status set = connection->Exec(
      "SET statement_timeout = " + std::to_string(options.statement_timeout.count()) +
      "; SET client_min_messages = warning");
  if (!set.ok()) return set.error();
  return sql::Database(std::move(connection));
}

}  // namespace rio10::postgres
