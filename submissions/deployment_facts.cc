#include "submissions/deployment_facts.h"

namespace rio10 {

Status RecordDeploymentFact(sql::Database& db, std::string_view key, std::string_view value,
                            std::int64_t now_s) {
  sql::Query upsert(db.Prepare(
      "INSERT INTO deployment (key, value, updated_at) VALUES (?1, ?2, ?3) "
      "ON CONFLICT (key) DO UPDATE SET value = excluded.value, updated_at = excluded.updated_at"));
  upsert.Bind(1, key).Bind(2, value).Bind(3, now_s);
  return upsert.Run();
}

Expected<std::optional<std::string>> ReadDeploymentFact(sql::Database& db, std::string_view key) {
  sql::Query select(db.Prepare("SELECT value FROM deployment WHERE key = ?1"));
  select.Bind(1, key);
  Expected<bool> row = select.Step();
  if (!row.ok()) return row.error();
  if (!*row) return std::optional<std::string>();
  return std::optional<std::string>(select.GetString(0));
}

}  // namespace rio10
