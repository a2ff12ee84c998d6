// `rio10 submit`: upload a prediction file to a leaderboard, show the validation report, wait
// for the score and print the table.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "server/cli/verbs.h"

// After everything that may include Eigen: <resolv.h> (from httplib) defines `_res`.
#include <httplib.h>

namespace rio10 {

int RunSubmit(int argc, char** argv) {
  CLI::App app{"Upload a pose file to a rio10 leaderboard and wait for its score", "rio10 submit"};
  std::string server, token, split = "val", method, description, paper_url, code_url, file;
  bool is_public = false, no_wait = false;
  int timeout_s = 3600;
  app.add_option("--server", server, "leaderboard URL, e.g. http://127.0.0.1:8010")->required();
  app.add_option("--token", token, "API token from `rio10 admin add-user`")
      ->envname("RIO10_TOKEN")
      ->required();
  app.add_option("--split", split, "val or test")
      ->check(CLI::IsMember({"val", "test"}))
      ->capture_default_str();
  app.add_option("--method", method, "method name shown on the leaderboard")->required();
  app.add_option("--description", description, "one paragraph about the method");
  app.add_option("--paper-url", paper_url, "https:// link to the paper");
  app.add_option("--code-url", code_url, "https:// link to the code");
  app.add_flag("--public", is_public, "show the result on the public leaderboard");
  app.add_flag("--no-wait", no_wait, "return after the upload is accepted");
  app.add_option("--timeout-s", timeout_s, "how long to wait for the score")->capture_default_str();
  app.add_option("PRED.txt", file, "pose file (SPEC section 3), plain or .gz")
      ->required()
      ->check(CLI::ExistingFile);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  std::ifstream in(file, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (!in.good() && !in.eof()) {
    std::fprintf(stderr, "rio10 submit: cannot read %s\n", file.c_str());
    return 1;
  }
  httplib::Client client(server);
  if (!client.is_valid()) {
    std::fprintf(stderr, "rio10 submit: '%s' is not a usable server URL\n", server.c_str());
    return 2;
  }
  client.set_tcp_nodelay(true);  // the body must not wait for the ACK of the headers
  client.set_read_timeout(120, 0);
  client.set_write_timeout(120, 0);
  const httplib::Headers auth = {{"Authorization", "Bearer " + token}};
  const std::string base_name = std::filesystem::path(file).filename().string();
  httplib::MultipartFormDataItems items = {
      {"file", bytes.str(), base_name, "application/octet-stream"},
      {"method", method, "", ""},
      {"split", split, "", ""},
      {"public", is_public ? "true" : "false", "", ""},
      {"description", description, "", ""},
      {"paper_url", paper_url, "", ""},
      {"code_url", code_url, "", ""},
  };
  httplib::Result res = client.Post("/api/v1/submissions", auth, items);
  if (!res) {
    std::fprintf(stderr, "rio10 submit: cannot reach %s: %s\n", server.c_str(),
                 httplib::to_string(res.error()).c_str());
    return 1;
  }
  const nlohmann::json body = nlohmann::json::parse(res->body, nullptr, false);
  if (body.is_object() && body.contains("validation_text") && body["validation_text"].is_string()) {
    std::printf("%s", body["validation_text"].get<std::string>().c_str());
  }
  if (res->status != 202) {
    const std::string message = body.is_object() && body.contains("error")
                                    ? body["error"].value("message", res->body)
                                    : res->body;
    std::fprintf(stderr, "rio10 submit: refused (HTTP %d): %s\n", res->status, message.c_str());
    return 1;
  }
  const std::int64_t id = body["id"];
  std::printf("accepted as submission %lld (%s/api/v1/submissions/%lld)\n",
              static_cast<long long>(id), server.c_str(), static_cast<long long>(id));
  std::fflush(stdout);
  if (no_wait) return 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
  std::string last_status;
  while (std::chrono::steady_clock::now() < deadline) {
    httplib::Result poll = client.Get("/api/v1/submissions/" + std::to_string(id), auth);
    if (poll && poll->status == 200) {
      const nlohmann::json state = nlohmann::json::parse(poll->body, nullptr, false);
      const std::string status = state.value("status", "");
      if (status != last_status) {
        std::fprintf(stderr, "status: %s\n", status.c_str());
        last_status = status;
      }
      if (status == "finished") {
        if (state["summary_text"].is_string()) {
          std::printf("%s", state["summary_text"].get<std::string>().c_str());
        } else {
          std::printf("%s\n", state["metrics"].dump(2).c_str());
        }
        return 0;
      }
      if (status == "failed") {
        std::fprintf(stderr, "rio10 submit: scoring failed: %s\n",
                     state["reason"].is_string() ? state["reason"].get<std::string>().c_str()
                                                 : "(no reason)");
        return 1;
      }
    }
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  std::fprintf(stderr,
               "rio10 submit: no score after %d s; check later with GET "
               "/api/v1/submissions/%lld\n",
               timeout_s, static_cast<long long>(id));
  return 1;
}

}  // namespace rio10
