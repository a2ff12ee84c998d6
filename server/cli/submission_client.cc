#include "server/cli/submission_client.h"
#include "metrics/base/file_io.h"

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <thread>

#include "server/http.h"

namespace rio10 {
namespace {

// What failed when `server` did not answer, and how to check it.
Error Unreachable(const std::string& server, const httplib::Result& res) {
  const std::string why = res.error() == httplib::Error::Connection
                              ? "nothing answers there: connection refused or host unreachable"
                              : "HTTP client error: " + httplib::to_string(res.error());
  return Error{"cannot reach the leaderboard at " + server + " (" + why +
               "): check the URL and that `rio10 serve` runs there, e.g. `curl " + server +
               "/healthz` answers {\"status\":\"ok\"}"};
}

// POST /api/v1/submissions; prints the validation text; the submission id once accepted.
Expected<std::int64_t> Upload(httplib::Client& client, const httplib::Headers& auth,
                              const SubmissionUpload& upload, bool quiet) {
  Expected<std::string> bytes = ReadFile(upload.file);
  if (!bytes) return bytes.error();
  httplib::MultipartFormDataItems items = {
      {"file", *bytes, upload.file.filename().string(), "application/octet-stream"},
      {"method", upload.method, "", ""},
      {"split", upload.split, "", ""},
      {"convention", upload.convention, "", ""},
      {"public", upload.is_public ? "true" : "false", "", ""},
      {"description", upload.description, "", ""},
      {"paper_url", upload.paper_url, "", ""},
      {"code_url", upload.code_url, "", ""},
  };
  httplib::Result res = client.Post("/api/v1/submissions", auth, items);
  if (!res) return Unreachable(upload.server, res);
  const nlohmann::json body = nlohmann::json::parse(res->body, nullptr, false);
  if (body.is_object() && body.contains("validation_text") && body["validation_text"].is_string() &&
      (!quiet || res->status != 202)) {
    std::printf("%s", body["validation_text"].get<std::string>().c_str());
  }
  if (res->status != 202) {
    const std::string message = body.is_object() && body.contains("error")
                                    ? body["error"].value("message", res->body)
                                    : res->body;
    return Error{"refused (HTTP " + std::to_string(res->status) + "): " + message};
  }
  const std::int64_t id = body["id"];
  if (quiet) return id;
  std::printf("accepted as submission %lld (%s/api/v1/submissions/%lld)\n",
              static_cast<long long>(id), upload.server.c_str(), static_cast<long long>(id));
  std::fflush(stdout);
  return id;
}

// Polls GET /api/v1/submissions/ID once a second, printing each new status, then the table.
Status WaitForScore(httplib::Client& client, const httplib::Headers& auth, std::int64_t id,
                    const SubmitWaitOptions& wait) {
  const int timeout_s = wait.timeout_s;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
  std::string last_status;
  while (std::chrono::steady_clock::now() < deadline) {
    httplib::Result poll = client.Get("/api/v1/submissions/" + std::to_string(id), auth);
    if (poll && poll->status == 200) {
      const nlohmann::json state = nlohmann::json::parse(poll->body, nullptr, false);
      const std::string status = state.value("status", "");
      if (status != last_status && !wait.quiet) {
        std::fprintf(stderr, "status: %s\n", status.c_str());
        last_status = status;
      }
      if (wait.json && (status == "finished" || status == "failed")) {
        std::printf("%s\n", state.dump(2).c_str());
      }
      if (status == "finished") {
        if (wait.json || wait.quiet) return OkStatus();
        if (state["summary_text"].is_string()) {
          std::printf("%s", state["summary_text"].get<std::string>().c_str());
        } else {
          std::printf("%s\n", state["metrics"].dump(2).c_str());
        }
        return OkStatus();
      }
      if (status == "failed") {
        return Error{"scoring failed: " + (state["reason"].is_string()
                                               ? state["reason"].get<std::string>()
                                               : std::string("(no reason)"))};
      }
    }
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  return Error{"no score after " + std::to_string(timeout_s) +
               " s; check later with GET /api/v1/submissions/" + std::to_string(id)};
}

}  // namespace

bool IsUsableServerUrl(const std::string& server) { return httplib::Client(server).is_valid(); }

Status SubmitAndWait(const SubmissionUpload& upload, const SubmitWaitOptions& wait) {
  httplib::Client client(upload.server);
  client.set_tcp_nodelay(true);  // the body must not wait for the ACK of the headers
  client.set_read_timeout(120, 0);
  client.set_write_timeout(120, 0);
  const httplib::Headers auth = {{"Authorization", "Bearer " + upload.token}};
  const Expected<std::int64_t> id = Upload(client, auth, upload, wait.quiet || wait.json);
  if (!id) return id.error();
  if (wait.no_wait) {
    if (wait.json) std::printf("{\"id\": %lld}\n", static_cast<long long>(*id));
    return OkStatus();
  }
  return WaitForScore(client, auth, *id, wait);
}

}  // namespace rio10
