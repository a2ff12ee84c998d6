// Facts one process of a deployment records for the others in the leaderboard database's
// `deployment` table (schema version 3): key -> value, the last write wins. `rio10 serve`
// records the fingerprint of its dataset; `rio10 worker` compares its own before claiming.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "metrics/base/expected.h"
#include "submissions/sql_db.h"

namespace rio10 {

inline constexpr std::string_view kDatasetFingerprintKey = "dataset_fingerprint";

Status RecordDeploymentFact(sql::Database& db, std::string_view key, std::string_view value,
                            std::int64_t now_s);
Expected<std::optional<std::string>> ReadDeploymentFact(sql::Database& db, std::string_view key);

}  // namespace rio10
