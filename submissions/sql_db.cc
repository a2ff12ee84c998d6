#include "submissions/sql_db.h"

namespace rio10::sql {

Status Query::Run() {
  while (true) {
    Expected<bool> row = Step();
    if (!row.ok()) return row.error();
    if (!*row) return OkStatus();
  }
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

Expected<Transaction> Transaction::Begin(Database& db, Mode mode) {
  Status begun = db.connection().Begin(mode);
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

Expected<std::int64_t> QueryInt64(Database& db, const std::string& sql) {
  Query query(db.Prepare(sql));
  Expected<bool> row = query.Step();
  if (!row.ok()) return row.error();
  if (!*row) return Error{"no row for '" + sql.substr(0, 60) + "'"};
  return query.GetInt64(0);
}

}  // namespace rio10::sql
