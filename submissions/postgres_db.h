// The PostgreSQL backend of the storage interface (sql_db.h) over libpq: `?N` placeholders
// become `$N`, parameters travel as text (bytea as binary), results come back as text (bytea
// unescaped, booleans as 0/1). A statement that fails because the server went away marks the
// connection Broken(); the pool (server/db_pool.h) drops it and the next request reconnects.
#pragma once

#include <chrono>
#include <string>
#include <string_view>

#include "metrics/base/expected.h"
#include "submissions/sql_db.h"

namespace rio10::postgres {

struct ConnectOptions {
  // SET statement_timeout: a statement running longer is cancelled (0: no limit).
  std::chrono::milliseconds statement_timeout{30000};
  int connect_timeout_s = 5;
};

// True for a libpq connection URI (postgresql://... or postgres://...).
bool IsConnectionUri(std::string_view location);
// The URI with any password replaced by "***" (for messages and logs).
std::string RedactedUri(std::string_view uri);
// The SQL text with SQLite's `?N` and `?` placeholders outside string literals as `$N`.
std::string DollarPlaceholders(std::string_view sql);

Expected<sql::Database> Connect(std::string_view uri, const ConnectOptions& options = {});

}  // namespace rio10::postgres
