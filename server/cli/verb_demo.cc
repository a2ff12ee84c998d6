// `rio10 demo`: the embedded default. Generates a small synthetic RIO10 world, runs the two
// baseline re-localizers, regenerates stats.txt, scores the baselines (reports with the
// challenge breakdown), scores scene retrieval and a "nothing moved" object baseline, then
// starts the leaderboard service with the baselines as entries.
// Each step is the verb a user would run, called with the arguments printed; a rerun reuses
// every output that exists.
// Eigen before httplib.h: <resolv.h>, which httplib includes, defines a macro `_res`.
#include "eval/formats/object_annotations_io.h"
// (the line above must stay first)

#include <httplib.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "metrics/base/file_io.h"
#include "eval/cli/verbs.h"
#include "server/accounts.h"
#include "server/cli/verbs.h"
#include "submissions/leaderboard_db.h"

extern char** environ;

namespace rio10 {
namespace {

namespace fs = std::filesystem;

// Runs a verb in-process with the given arguments after printing the command line.
int RunStep(int (*verb)(int, char**), std::vector<std::string> args) {
  std::string line = "rio10";
  for (const std::string& arg : args) line += " " + arg;
  std::fprintf(stderr, "\n[demo] %s\n", line.c_str());
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  return verb(static_cast<int>(args.size()), argv.data());
}

Expected<std::string> DemoToken(const fs::path& db_path, const fs::path& token_path) {
  if (fs::exists(token_path)) {
    std::FILE* in = std::fopen(token_path.c_str(), "r");
    char buffer[256] = {};
    const bool read = in != nullptr && std::fgets(buffer, sizeof buffer, in) != nullptr;
    if (in != nullptr) std::fclose(in);
    std::string token = read ? buffer : "";
    while (!token.empty() && (token.back() == '\n' || token.back() == '\r')) token.pop_back();
    if (!token.empty()) return token;
  }
  Expected<sqlite::Database> db = OpenLeaderboardDatabase(db_path.string());
  if (!db.ok()) return db.error();
  const std::int64_t now_s = std::chrono::duration_cast<std::chrono::seconds>(
                                 std::chrono::system_clock::now().time_since_epoch())
                                 .count();
  Expected<NewToken> token = AddUser(*db, "baselines", now_s);
  if (!token.ok()) token = ResetToken(*db, "baselines", now_s);
  if (!token.ok()) return token.error();
  const Status written = WriteFileAtomically(token_path, token->token + "\n");
  if (!written.ok()) return written.error();
  fs::permissions(token_path, fs::perms::owner_read | fs::perms::owner_write);
  return token->token;
}

// The "nothing moved" object baseline: the identity for every annotated rigid change, so that
// `rio10 objects` has a prediction file to score (its recall is that of objects that barely
// moved or whose symmetry hides the motion).
Status WriteStaticObjectPredictions(const fs::path& annotations_path, const fs::path& out) {
  Expected<ObjectAnnotations> annotations = ReadObjectAnnotations(annotations_path);
  if (!annotations.ok()) return annotations.error();
  std::string text = "# rescan_id instance_id qw qx qy qz tx ty tz (the identity: nothing moved)\n";
  for (const SceneAnnotation& scene : annotations->scenes) {
    for (const RescanAnnotation& rescan : scene.rescans) {
      for (const RigidChange& change : rescan.rigid) {
        text += rescan.id + " " + std::to_string(change.instance_reference) + " 1 0 0 0 0 0 0\n";
      }
    }
  }
  return WriteFileAtomically(out, text);
}

bool WaitForHealthy(const std::string& host, int port, pid_t server_pid) {
  httplib::Client client(host, port);
  client.set_connection_timeout(1, 0);
  for (int attempt = 0; attempt < 300; ++attempt) {
    int status = 0;
    if (::waitpid(server_pid, &status, WNOHANG) == server_pid) return false;  // it exited
    if (auto res = client.Get("/healthz"); res && res->status == 200) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

}  // namespace

int RunDemo(int argc, char** argv) {
  CLI::App app{
      "The embedded default: generate a synthetic RIO10 world, run the baseline re-localizers, "
      "regenerate stats.txt, score the baselines, scene retrieval and object re-localization, and "
      "serve the camera baselines on a local leaderboard. "
      "A rerun reuses what exists (delete DIR to start over).",
      "rio10 demo"};
  std::string dir = "demo";
  int scenes = 2, frames = 100, port = 8010;
  std::string host = "127.0.0.1";
  bool no_serve = false, exit_after_submit = false, quiet = false;
  app.add_option("--dir", dir, "working folder for the world, predictions, reports, database")
      ->capture_default_str();
  app.add_option("--scenes", scenes, "synthetic rooms to generate")->capture_default_str();
  app.add_option("--frames", frames, "frames per sequence")->capture_default_str();
  app.add_option("--host", host, "leaderboard address")->capture_default_str();
  app.add_option("--port", port, "leaderboard port")->capture_default_str();
  app.add_flag("--no-serve", no_serve, "stop after the offline reports (no leaderboard)");
  app.add_flag("--exit-after-submit", exit_after_submit,
               "start the leaderboard, submit the baselines, print the table, then stop it");
  app.add_flag("--quiet", quiet, "no progress lines in the steps");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  const fs::path work = fs::absolute(dir);
  const fs::path world = work / "world";
  const fs::path hidden = work / "world.hidden";
  const fs::path predictions = work / "predictions";
  const std::vector<std::string> quiet_arg =
      quiet ? std::vector<std::string>{"--quiet"} : std::vector<std::string>{};
  auto with_quiet = [&](std::vector<std::string> args) {
    args.insert(args.end(), quiet_arg.begin(), quiet_arg.end());
    return args;
  };
  std::error_code ec;
  fs::create_directories(predictions, ec);
  if (ec) {
    std::fprintf(stderr, "rio10 demo: cannot create %s: %s\n", predictions.c_str(),
                 ec.message().c_str());
    return 1;
  }

  // 1. The world (skipped when an earlier run made it).
  if (!fs::exists(world / "metadata.json")) {
    if (RunStep(RunSynth, with_quiet({"synth", "--out", world.string(), "--hidden-gt",
                                      hidden.string(), "--scenes", std::to_string(scenes),
                                      "--frames", std::to_string(frames)})) != 0) {
      return 1;
    }
  } else {
    std::fprintf(stderr, "[demo] reusing the world in %s\n", world.c_str());
  }

  // 2. Baselines on both splits.
  const std::vector<std::string> methods = {"retrieval", "pnp"};
  for (const std::string& method : methods) {
    for (const std::string split : {"val", "test"}) {
      const fs::path out = predictions / (method + "_" + split + ".txt");
      if (fs::exists(out)) continue;
      if (RunStep(RunBaseline, with_quiet({"baseline", "--method", method, "--data", world.string(),
                                           "--split", split, "--out", out.string()})) != 0) {
        return 1;
      }
    }
  }

  // 3. stats.txt of both splits (the test poses from the hidden ground truth; resumable by
  // itself). The offline eval reads the val rows; the leaderboard's scorer finds the file in the
  // hidden folder and adds the per-filter results.
  const fs::path stats = work / "stats.txt";
  if (!fs::exists(stats)) {
    if (RunStep(RunStats, with_quiet({"stats", "--data", world.string(), "--split", "val", "test",
                                      "--ground-truth", (hidden / "test_gt.txt").string(),
                                      "--out", stats.string()})) != 0) {
      return 1;
    }
  }
  fs::copy_file(stats, hidden / "stats.txt", fs::copy_options::skip_existing, ec);
  if (ec) {
    std::fprintf(stderr, "rio10 demo: cannot copy %s to %s: %s\n", stats.c_str(),
                 (hidden / "stats.txt").c_str(), ec.message().c_str());
    return 1;
  }

  // 4. Offline scores with the challenge breakdown.
  std::vector<fs::path> reports;
  for (const std::string& method : methods) {
    const fs::path out = work / "eval" / (method + "_val");
    if (RunStep(RunEval, {"eval", "--data", world.string(), "--split", "val", "--stats",
                          stats.string(), "--quiet", "--out", out.string(),
                          (predictions / (method + "_val.txt")).string()}) != 0) {
      return 1;
    }
    reports.push_back(out / "report.html");
  }
  RunStep(RunFilters, {"filters", "--stats", stats.string(), "--errors",
                       (work / "eval" / "pnp_val" / "errors.txt").string()});

  // 5. Scene retrieval (3D-3D and 2D-3D) and object re-localization of the "nothing moved"
  // baseline on the world's annotations.
  const std::string objects_json = (world / "objects.json").string();
  const std::string relationships_json = (world / "relationships.json").string();
  for (const std::string queries : {"rescans", "frames"}) {
    const fs::path out = work / "retrieval" / queries;
    if (RunStep(RunRetrieval, {"retrieval", "--objects", objects_json, "--relationships",
                               relationships_json, "--frames", world.string(), "--queries", queries,
                               "--quiet", "--out", out.string()}) != 0) {
      return 1;
    }
    reports.push_back(out / "report.html");
  }
  const fs::path static_objects = predictions / "objects_static.txt";
  if (const Status written = WriteStaticObjectPredictions(world / "3RScan.json", static_objects);
      !written.ok()) {
    std::fprintf(stderr, "rio10 demo: %s\n", written.message().c_str());
    return 1;
  }
  if (RunStep(RunObjects, {"objects", "--annotations", (world / "3RScan.json").string(),
                           "--predictions", static_objects.string(), "--data", world.string(),
                           "--quiet", "--out", (work / "objects" / "static").string()}) != 0) {
    return 1;
  }
  reports.push_back(work / "objects" / "static" / "report.html");

  std::printf("\nOffline reports:\n");
  for (const fs::path& report : reports) std::printf("  file://%s\n", report.c_str());
  if (no_serve) return 0;

  // 6. The leaderboard with the baselines as entries.
  const fs::path db = work / "leaderboard.sqlite";
  Expected<std::string> token = DemoToken(db, work / "baselines-token.txt");
  if (!token.ok()) {
    std::fprintf(stderr, "rio10 demo: %s\n", token.message().c_str());
    return 1;
  }
  char exe[4096] = {};
  const ssize_t exe_length = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (exe_length <= 0) {
    std::fprintf(stderr, "rio10 demo: cannot find the rio10 executable\n");
    return 1;
  }
  std::vector<std::string> serve_args = {exe,           "serve",
                                         "--data",      world.string(),
                                         "--hidden-gt", hidden.string(),
                                         "--db",        db.string(),
                                         "--store",     (work / "uploads").string(),
                                         "--host",      host,
                                         "--port",      std::to_string(port)};
  std::fprintf(stderr, "\n[demo] rio10");
  for (std::size_t i = 1; i < serve_args.size(); ++i)
    std::fprintf(stderr, " %s", serve_args[i].c_str());
  std::fprintf(stderr, "\n");
  std::vector<char*> serve_argv;
  for (std::string& arg : serve_args) serve_argv.push_back(arg.data());
  serve_argv.push_back(nullptr);
  pid_t server_pid = 0;
  if (::posix_spawn(&server_pid, exe, nullptr, nullptr, serve_argv.data(), environ) != 0) {
    std::fprintf(stderr, "rio10 demo: cannot start rio10 serve\n");
    return 1;
  }
  const std::string url = "http://" + host + ":" + std::to_string(port);
  if (!WaitForHealthy(host, port, server_pid)) {
    std::fprintf(stderr,
                 "rio10 demo: the leaderboard did not come up at %s (port in use? "
                 "try --port)\n",
                 url.c_str());
    ::kill(server_pid, SIGTERM);
    ::waitpid(server_pid, nullptr, 0);
    return 1;
  }
  int failures = 0;
  for (const std::string& method : methods) {
    for (const std::string split : {"val", "test"}) {
      const fs::path marker = work / "submitted" / (method + "_" + split);
      if (fs::exists(marker)) continue;
      const int rc = RunStep(RunSubmit, {"submit", "--server", url, "--token", *token, "--split",
                                         split, "--method", "baseline-" + method, "--public",
                                         "--description", "rio10 " + method + " baseline",
                                         (predictions / (method + "_" + split + ".txt")).string()});
      if (rc == 0) {
        (void)WriteFileAtomically(marker, "submitted\n");
      } else {
        ++failures;
      }
    }
  }
  std::printf("\nLeaderboard: %s/   (API: %s/api/v1/leaderboard?split=val)\n", url.c_str(),
              url.c_str());
  std::printf("Offline reports:\n");
  for (const fs::path& report : reports) std::printf("  file://%s\n", report.c_str());
  if (exit_after_submit) {
    ::kill(server_pid, SIGTERM);
  } else {
    std::printf("The leaderboard runs until Ctrl-C.\n");
    std::fflush(stdout);
  }
  int status = 0;
  ::waitpid(server_pid, &status, 0);
  return failures == 0 ? 0 : 1;
}

}  // namespace rio10
