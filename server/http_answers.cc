#include "server/http_answers.h"

#include <utility>

#include "eval/formats/json_file.h"
#include "server/http.h"

namespace rio10 {

void SendJson(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(DumpJson(body), kJsonType);
}

void SendError(httplib::Response& res, int status, std::string_view code, std::string_view message,
               nlohmann::json extra) {
  nlohmann::json body = std::move(extra);
  body["error"] = {{"code", code}, {"message", message}};
  res.status = status;
  res.set_content(DumpJson(body), "application/json");
}

void SendDatabaseUnavailable(httplib::Response& res, std::string_view message) {
  // A restarting database or a full pool: nothing was changed, the client may retry.
  res.set_header("Retry-After", "2");
  SendError(res, 503, "database_unavailable", message);
}

}  // namespace rio10
