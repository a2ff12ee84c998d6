// `rio10 submit`: upload a prediction file to a leaderboard, show the validation report, wait
// for the score and print the table (server/cli/submission_client.h).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>

#include "eval/cli_grammar/cli_grammar.h"

#include "server/cli/submission_client.h"
#include "server/cli/verbs.h"

namespace rio10 {
namespace {

void AddSubmitOptions(CLI::App& app, SubmissionUpload& upload, SubmitWaitOptions& wait,
                      std::string& file) {
  app.add_option("--server", upload.server, "leaderboard URL, e.g. http://127.0.0.1:8010")
      ->required();
  app.add_option("--token", upload.token, "API token from `rio10 admin add-user`")
      ->envname("RIO10_TOKEN")
      ->required();
  cli::AddSplit(app, upload.split, {"val", "test"}, "the split the file predicts");
  cli::AddConvention(app, upload.convention);  // stored with the submission, shown on its page
  app.add_option("--method", upload.method, "method name shown on the leaderboard")->required();
  app.add_option("--description", upload.description, "one paragraph about the method");
  app.add_option("--paper-url", upload.paper_url, "https:// link to the paper");
  app.add_option("--code-url", upload.code_url, "https:// link to the code");
  app.add_flag("--public", upload.is_public, "show the result on the public leaderboard");
  app.add_flag("--no-wait", wait.no_wait, "return after the upload is accepted");
  app.add_option("--timeout-s", wait.timeout_s, "how long to wait for the score")
      ->check(CLI::Range(1, 7 * 86400))
      ->capture_default_str();
  cli::AddQuiet(app, wait.quiet);
  cli::AddJson(app, wait.json, "the submission's final state (GET /api/v1/submissions/ID)");
  cli::AddPoseFile(app, file, "the pose file (docs/FORMATS.md#pose-files), plain or .gz")
      ->check(CLI::ExistingFile);
}

}  // namespace

int RunSubmit(int argc, char** argv) {
  CLI::App app{"Upload a pose file to a rio10 leaderboard and wait for its score", "rio10 submit"};
  SubmissionUpload upload;
  SubmitWaitOptions wait;
  std::string file;
  AddSubmitOptions(app, upload, wait, file);
  if (const std::optional<int> exit_code = cli::Parse(app, argc, argv)) return *exit_code;
  upload.file = file;
  if (!IsUsableServerUrl(upload.server)) {
    std::fprintf(stderr,
                 "rio10 submit: '%s' is not a usable server URL (expected http://HOST:PORT, e.g. "
                 "http://127.0.0.1:8010)\n",
                 upload.server.c_str());
    return cli::kExitUsage;
  }
  if (Status done = SubmitAndWait(upload, wait); !done) {
    std::fprintf(stderr, "rio10 submit: %s\n", done.message().c_str());
    return cli::kExitFailed;
  }
  return cli::kExitOk;
}

}  // namespace rio10
