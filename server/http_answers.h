// The JSON answers of the API (docs/API.md): successes, and every error as
// {"error": {"code", "message"}} plus optional members. HTTP status codes appear only in
// server/ (never in submissions/ or below).
#pragma once

#include <nlohmann/json.hpp>
#include <string_view>

#include "metrics/base/expected.h"

namespace httplib {
struct Response;
}

namespace rio10 {

// httplib 0.11 compresses every answer whose type is exactly "application/json" (or text/*)
// for a client that accepts it, brotli first at quality 11: 360 ms for a 57 KB leaderboard,
// on every request of every browser. With the charset parameter it leaves the body alone;
// the leaderboard sends a gzip body it compressed once per rebuild instead.
inline constexpr const char* kJsonType = "application/json; charset=utf-8";

void SendJson(httplib::Response& res, int status, const nlohmann::json& body);
void SendError(httplib::Response& res, int status, std::string_view code, std::string_view message,
               nlohmann::json extra = nlohmann::json::object());
// 503 `database_unavailable` with Retry-After: 2 (the database restarts, or every pooled
// connection is busy).
void SendDatabaseUnavailable(httplib::Response& res, std::string_view message);

// True, with the 503 `database_unavailable` answer set, when a database call failed.
template <typename T>
bool DatabaseFailed(httplib::Response& res, const Expected<T>& result) {
  if (result.ok()) return false;
  SendDatabaseUnavailable(res, result.message());
  return true;
}

}  // namespace rio10
