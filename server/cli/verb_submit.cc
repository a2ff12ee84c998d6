// `rio10 submit`: upload a prediction file to a leaderboard, show the validation report, wait
// for the score and print the table (server/cli/submission_client.h).
#include <CLI/CLI.hpp>
#include <cstdio>

#include "eval/formats/pose_file.h"
#include "server/cli/submission_client.h"
#include "server/cli/verbs.h"

namespace rio10 {
namespace {

struct SubmitArguments {
  bool no_wait = false;
  int timeout_s = 3600;
};

void AddSubmitOptions(CLI::App& app, SubmissionUpload& upload, SubmitArguments& args) {
  app.add_option("--server", upload.server, "leaderboard URL, e.g. http://127.0.0.1:8010")
      ->required();
  app.add_option("--token", upload.token, "API token from `rio10 admin add-user`")
      ->envname("RIO10_TOKEN")
      ->required();
  app.add_option("--split", upload.split, "val or test")
      ->check(CLI::IsMember({"val", "test"}))
      ->capture_default_str();
  app.add_option("--convention", upload.convention,
                 "pose convention of PRED.txt, as in `rio10 eval`: " + PoseConventionChoices() +
                     " (stored with the submission and shown on its page)")
      ->capture_default_str();
  app.add_option("--method", upload.method, "method name shown on the leaderboard")->required();
  app.add_option("--description", upload.description, "one paragraph about the method");
  app.add_option("--paper-url", upload.paper_url, "https:// link to the paper");
  app.add_option("--code-url", upload.code_url, "https:// link to the code");
  app.add_flag("--public", upload.is_public, "show the result on the public leaderboard");
  app.add_flag("--no-wait", args.no_wait, "return after the upload is accepted");
  app.add_option("--timeout-s", args.timeout_s, "how long to wait for the score")
      ->capture_default_str();
  app.add_option("PRED.txt", upload.file, "pose file (docs/FORMATS.md), plain or .gz")
      ->required()
      ->check(CLI::ExistingFile);
}

}  // namespace

int RunSubmit(int argc, char** argv) {
  CLI::App app{"Upload a pose file to a rio10 leaderboard and wait for its score", "rio10 submit"};
  SubmissionUpload upload;
  SubmitArguments args;
  AddSubmitOptions(app, upload, args);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (!ParsePoseConvention(upload.convention)) {
    std::fprintf(stderr, "rio10 submit: --convention must be %s, not '%s'\n",
                 PoseConventionChoices().c_str(), upload.convention.c_str());
    return 2;
  }
  if (!IsUsableServerUrl(upload.server)) {
    std::fprintf(stderr, "rio10 submit: '%s' is not a usable server URL\n", upload.server.c_str());
    return 2;
  }
  if (Status done = SubmitAndWait(upload, args.no_wait, args.timeout_s); !done) {
    std::fprintf(stderr, "rio10 submit: %s\n", done.message().c_str());
    return 1;
  }
  return 0;
}

}  // namespace rio10
