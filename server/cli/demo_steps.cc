// The steps of `rio10 demo` (server/cli/demo_steps.h).
#include "server/cli/demo_steps.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include "eval/formats/object_annotations_io.h"
#include "server/http.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "eval/cli/verbs.h"
#include "metrics/base/file_io.h"
#include "server/accounts.h"
#include "server/cli/verbs.h"
#include "server/signal_wait.h"
#include "submissions/crypto.h"
#include "submissions/leaderboard_db.h"
#include "submissions/postgres_db.h"

extern char** environ;

namespace rio10 {
namespace {

namespace fs = std::filesystem;

// The `rio10 serve` child while it runs (0 before and after), for the signal thread: a SIGTERM,
// SIGHUP or Ctrl-C to the demo stops it rather than leaving it an orphan.
std::atomic<pid_t> running_server{0};
std::atomic<int> stop_signal{0};

// The command line of a step as printed: the value of --token is not (logs are kept).
std::string PrintedCommand(const std::vector<std::string>& args) {
  std::string line = "rio10";
  for (std::size_t i = 0; i < args.size(); ++i) {
    line += " " + (i > 0 && args[i - 1] == "--token" ? std::string("<token>") : args[i]);
  }
  return line;
}

// Runs a verb in-process with the given arguments after printing the command line.
int RunStep(int (*verb)(int, char**), std::vector<std::string> args) {
  const std::string line = PrintedCommand(args);
  std::fprintf(stderr, "\n[demo] %s\n", line.c_str());
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  return verb(static_cast<int>(args.size()), argv.data());
}

// The leaderboard database of a run, with the token file and the markers of the submitted
// baselines that belong to it: a rerun with another --db makes a token and submits again there.
struct DemoDatabase {
  std::string location;  // a file path or a postgresql:// URI
  bool postgres = false;
  fs::path token_file;
  fs::path submitted_dir;
};

DemoDatabase DemoDatabaseOf(const DemoPaths& paths, const DemoOptions& options) {
  DemoDatabase db;
  const fs::path default_file = (paths.work / "leaderboard.sqlite").lexically_normal();
  db.postgres = IsPostgresLocation(options.db);
  db.location = options.db.empty() ? default_file.string()
                : db.postgres      ? options.db
                                   : fs::absolute(options.db).lexically_normal().string();
  std::string suffix;
  if (db.location != default_file.string()) {
    suffix = Sha256Hex(db.location);
    suffix.resize(12);
    suffix.insert(suffix.begin(), '-');
  }
  db.token_file = paths.work / ("baselines-token" + suffix + ".txt");
  db.submitted_dir = paths.work / ("submitted" + suffix);
  return db;
}

Expected<std::string> DemoToken(const std::string& db_location, const fs::path& token_path) {
  if (fs::exists(token_path)) {
    std::FILE* in = std::fopen(token_path.c_str(), "r");
    char buffer[256] = {};
    const bool read = in != nullptr && std::fgets(buffer, sizeof buffer, in) != nullptr;
    if (in != nullptr) std::fclose(in);
    std::string token = read ? buffer : "";
    while (!token.empty() && (token.back() == '\n' || token.back() == '\r')) token.pop_back();
    if (!token.empty()) return token;
  }
  Expected<sql::Database> db = OpenLeaderboardDatabase(db_location);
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

const std::vector<std::string> kMethods = {"retrieval", "pnp"};

// RunStep, failing with the command's name when the verb does.
Status Step(int (*verb)(int, char**), std::vector<std::string> args) {
  const std::string name = args.front();
  const int code = RunStep(verb, std::move(args));
  if (code != 0) return Error{"rio10 " + name + " failed (exit code " + std::to_string(code) + ")"};
  return OkStatus();
}

std::vector<std::string> WithQuiet(const DemoOptions& options, std::vector<std::string> args) {
  if (options.quiet) args.push_back("--quiet");
  return args;
}

// Submits every baseline prediction file not submitted by an earlier run; the failures.
int SubmitDemoBaselines(const DemoPaths& paths, const DemoDatabase& db, const std::string& url,
                        const std::string& token) {
  int failures = 0;
  for (const std::string& method : kMethods) {
    for (const std::string split : {"val", "test"}) {
      const fs::path marker = db.submitted_dir / (method + "_" + split);
      if (fs::exists(marker)) continue;
      const int rc = RunStep(
          RunSubmit, {"submit", "--server", url, "--token", token, "--split", split, "--method",
                      "baseline-" + method, "--public", "--description",
                      "rio10 " + method + " baseline", paths.Predictions(method, split).string()});
      if (rc == 0) {
        (void)WriteFileAtomically(marker, "submitted\n");
      } else {
        ++failures;
      }
    }
  }
  return failures;
}

// `rio10 serve ...` as a child process of this executable, once /healthz answers.
Expected<pid_t> StartDemoServer(const DemoPaths& paths, const DemoOptions& options,
                                const DemoDatabase& db) {
  char exe[4096] = {};
  const ssize_t exe_length = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (exe_length <= 0) return Error{"cannot find the rio10 executable"};
  std::vector<std::string> serve_args = {exe,           "serve",
                                         "--data",      paths.world.string(),
                                         "--hidden-gt", paths.hidden.string(),
                                         "--db",        db.location,
                                         "--host",      options.host,
                                         "--port",      std::to_string(options.port)};
  // With PostgreSQL the uploads live in the database.
  if (!db.postgres) {
    serve_args.push_back("--store");
    serve_args.push_back((paths.work / "uploads").string());
  }
  std::fprintf(stderr, "\n[demo] rio10");
  for (std::size_t i = 1; i < serve_args.size(); ++i) {
    const bool uri = serve_args[i - 1] == "--db" && db.postgres;
    std::fprintf(stderr, " %s",
                 uri ? postgres::RedactedUri(serve_args[i]).c_str() : serve_args[i].c_str());
  }
  std::fprintf(stderr, "\n");
  std::vector<char*> serve_argv;
  for (std::string& arg : serve_args) serve_argv.push_back(arg.data());
  serve_argv.push_back(nullptr);
  // The child starts with no signal blocked (the demo blocks the stop signals for its waiter).
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK);
  pid_t server_pid = 0;
  const int spawned =
      ::posix_spawn(&server_pid, exe, nullptr, &attributes, serve_argv.data(), environ);
  posix_spawnattr_destroy(&attributes);
  if (spawned != 0) return Error{"cannot start rio10 serve"};
  running_server = server_pid;
  if (!WaitForHealthy(options.host, options.port, server_pid)) {
    ::kill(server_pid, SIGTERM);
    ::waitpid(server_pid, nullptr, 0);
    running_server = 0;
    return Error{"the leaderboard did not come up at http://" + options.host + ":" +
                 std::to_string(options.port) + " (port in use? try --port)"};
  }
  return server_pid;
}

void PrintReports(const std::vector<fs::path>& reports) {
  std::printf("Offline reports:\n");
  for (const fs::path& report : reports) std::printf("  file://%s\n", report.c_str());
}

std::string MetricText(const nlohmann::json& value) {
  if (!value.is_number()) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", value.get<double>());
  return text;
}

// The board of `split` as the leaderboard page shows it: rank, method, user, the metrics.
void PrintLeaderboardTable(const std::string& host, int port, const std::string& split) {
  httplib::Client client(host, port);
  client.set_read_timeout(30, 0);
  const httplib::Result res = client.Get("/api/v1/leaderboard?split=" + split);
  const nlohmann::json board =
      res && res->status == 200 ? nlohmann::json::parse(res->body, nullptr, false) : nullptr;
  if (!board.is_object() || !board["metrics"].is_array() || !board["entries"].is_array()) {
    std::printf("\n%s leaderboard: not available (%s)\n", split.c_str(),
                res ? ("HTTP " + std::to_string(res->status)).c_str()
                    : httplib::to_string(res.error()).c_str());
    return;
  }
  std::printf("\n%s leaderboard:\n%-4s %-22s %-10s", split.c_str(), "rank", "method", "user");
  for (const nlohmann::json& metric : board["metrics"]) {
    std::printf(" %16s", metric.value("label", metric.value("key", "?")).c_str());
  }
  std::printf("\n");
  for (const nlohmann::json& entry : board["entries"]) {
    std::printf("%-4d %-22s %-10s", entry.value("rank", 0), entry.value("method", "?").c_str(),
                entry.value("user", "?").c_str());
    for (const nlohmann::json& metric : board["metrics"]) {
      const std::string key = metric.value("key", "");
      const nlohmann::json& metrics = entry["metrics"];
      std::printf(
          " %16s",
          MetricText(metrics.is_object() && metrics.contains(key) ? metrics[key] : nlohmann::json())
              .c_str());
    }
    std::printf("\n");
  }
  if (board["entries"].empty()) std::printf("(no finished public submission yet)\n");
}

// The signal thread: stop the leaderboard child if it runs (the main thread then returns),
// else end the demo at once, as the signal would have.
void OnDemoSignal(int signal) {
  stop_signal = signal;
  const pid_t server = running_server.load();
  if (server > 0) {
    ::kill(server, SIGTERM);
    return;
  }
  std::fflush(stdout);
  std::_Exit(128 + signal);
}

}  // namespace

DemoPaths::DemoPaths(const fs::path& work_dir)
    : work(fs::absolute(work_dir)),
      world(work / "world"),
      hidden(work / "world.hidden"),
      predictions(work / "predictions"),
      stats(work / "stats.txt") {}

fs::path DemoPaths::Predictions(const std::string& method, const std::string& split) const {
  return predictions / (method + "_" + split + ".txt");
}

Status MakeDemoWorld(const DemoPaths& paths, const DemoOptions& options) {
  if (fs::exists(paths.world / "metadata.json")) {
    std::fprintf(stderr, "[demo] reusing the world in %s\n", paths.world.c_str());
    return OkStatus();
  }
  return Step(RunSynth,
              WithQuiet(options, {"synth", "--out", paths.world.string(), "--hidden-gt",
                                  paths.hidden.string(), "--scenes", std::to_string(options.scenes),
                                  "--frames", std::to_string(options.frames)}));
}

Status RunDemoBaselines(const DemoPaths& paths, const DemoOptions& options) {
  for (const std::string& method : kMethods) {
    for (const std::string split : {"val", "test"}) {
      const fs::path out = paths.Predictions(method, split);
      if (fs::exists(out)) continue;
      if (Status s = Step(RunBaseline, WithQuiet(options, {"baseline", "--method", method, "--data",
                                                           paths.world.string(), "--split", split,
                                                           "--out", out.string()}));
          !s) {
        return s;
      }
    }
  }
  return OkStatus();
}

// The test poses come from the hidden ground truth; `rio10 stats` resumes by itself. The
// offline eval reads the val rows; the leaderboard's scorer finds the file in the hidden folder.
Status MakeDemoStats(const DemoPaths& paths, const DemoOptions& options) {
  if (!fs::exists(paths.stats)) {
    if (Status s = Step(RunStats, WithQuiet(options, {"stats", "--data", paths.world.string(),
                                                      "--split", "val", "test", "--ground-truth",
                                                      (paths.hidden / "test_gt.txt").string(),
                                                      "--out", paths.stats.string()}));
        !s) {
      return s;
    }
  }
  std::error_code ec;
  fs::copy_file(paths.stats, paths.hidden / "stats.txt", fs::copy_options::skip_existing, ec);
  if (ec) {
    return Error{"cannot copy " + paths.stats.string() + " to " +
                 (paths.hidden / "stats.txt").string() + ": " + ec.message()};
  }
  return OkStatus();
}

Expected<std::vector<fs::path>> ScoreDemoBaselines(const DemoPaths& paths) {
  std::vector<fs::path> reports;
  for (const std::string& method : kMethods) {
    const fs::path out = paths.work / "eval" / (method + "_val");
    if (Status s =
            Step(RunEval, {"eval", "--data", paths.world.string(), "--split", "val", "--stats",
                           paths.stats.string(), "--sequence-lengths", "10,30,100", "--quiet",
                           "--out", out.string(), paths.Predictions(method, "val").string()});
        !s) {
      return s.error();
    }
    reports.push_back(out / "report.html");
  }
  RunStep(RunFilters, {"filters", "--stats", paths.stats.string(), "--errors",
                       (paths.work / "eval" / "pnp_val" / "errors.txt").string()});
  // The methods side by side (the paper's Tbl. 8.1 / 8.4 rows), from the eval outputs above.
  std::vector<std::string> compare = {"compare", "--data",  paths.world.string(), "--split",
                                      "val",     "--stats", paths.stats.string(), "--quiet"};
  for (const std::string& method : kMethods) {
    compare.push_back((paths.work / "eval" / (method + "_val")).string());
    compare.push_back("--name");
    compare.push_back(method);
  }
  compare.push_back("--out");
  compare.push_back((paths.work / "compare").string());
  if (Status s = Step(RunCompare, compare); !s) return s.error();
  reports.push_back(paths.work / "compare" / "report.html");
  return reports;
}

Expected<std::vector<fs::path>> ScoreDemoRetrievalAndObjects(const DemoPaths& paths) {
  std::vector<fs::path> reports;
  const std::string objects_json = (paths.world / "objects.json").string();
  const std::string relationships_json = (paths.world / "relationships.json").string();
  for (const std::string queries : {"rescans", "frames"}) {
    const fs::path out = paths.work / "retrieval" / queries;
    if (Status s = Step(RunRetrieval, {"retrieval", "--objects", objects_json, "--relationships",
                                       relationships_json, "--frames", paths.world.string(),
                                       "--queries", queries, "--quiet", "--out", out.string()});
        !s) {
      return s.error();
    }
    reports.push_back(out / "report.html");
  }
  const fs::path annotations = paths.world / "3RScan.json";
  const fs::path static_objects = paths.predictions / "objects_static.txt";
  if (Status s = WriteStaticObjectPredictions(annotations, static_objects); !s) return s.error();
  const fs::path out = paths.work / "objects" / "static";
  if (Status s = Step(RunObjects, {"objects", "--annotations", annotations.string(),
                                   "--predictions", static_objects.string(), "--data",
                                   paths.world.string(), "--quiet", "--out", out.string()});
      !s) {
    return s.error();
  }
  reports.push_back(out / "report.html");
  return reports;
}

Status ServeDemoLeaderboard(const DemoPaths& paths, const DemoOptions& options,
                            const std::vector<fs::path>& reports) {
  const DemoDatabase db = DemoDatabaseOf(paths, options);
  Expected<std::string> token = DemoToken(db.location, db.token_file);
  if (!token) return token.error();
  Expected<pid_t> server_pid = StartDemoServer(paths, options, db);
  if (!server_pid) return server_pid.error();
  const std::string url = "http://" + options.host + ":" + std::to_string(options.port);
  const int failures = SubmitDemoBaselines(paths, db, url, *token);
  if (stop_signal == 0) {
    // The board shows a result within a second of it landing (docs/API.md).
    std::this_thread::sleep_for(std::chrono::seconds(1));
    for (const std::string split : {"val", "test"}) {
      PrintLeaderboardTable(options.host, options.port, split);
    }
  }
  std::printf("\nLeaderboard: %s/   (API: %s/api/v1/leaderboard?split=val)\n", url.c_str(),
              url.c_str());
  PrintReports(reports);
  if (options.exit_after_submit) {
    ::kill(*server_pid, SIGTERM);
  } else if (stop_signal == 0) {
    std::printf("The leaderboard runs until Ctrl-C (or SIGTERM, SIGHUP).\n");
  }
  std::fflush(stdout);
  int status = 0;
  ::waitpid(*server_pid, &status, 0);
  running_server = 0;
  if (stop_signal != 0) {
    std::fprintf(stderr, "[demo] stopped the leaderboard (signal %d)\n", stop_signal.load());
    if (options.exit_after_submit) return Error{"stopped by a signal before the end"};
    return OkStatus();
  }
  if (failures > 0) return Error{std::to_string(failures) + " baseline submission(s) failed"};
  return OkStatus();
}

Status RunDemoPipeline(const DemoOptions& options) {
  SignalWaiter signals;  // before any step starts a thread: they all inherit the blocked mask
  signals.Start(std::function<void(int)>(OnDemoSignal));
  const DemoPaths paths(options.dir);
  std::error_code ec;
  fs::create_directories(paths.predictions, ec);
  if (ec) return Error{"cannot create " + paths.predictions.string() + ": " + ec.message()};
  if (Status s = MakeDemoWorld(paths, options); !s) return s;
  if (Status s = RunDemoBaselines(paths, options); !s) return s;
  if (Status s = MakeDemoStats(paths, options); !s) return s;
  Expected<std::vector<fs::path>> reports = ScoreDemoBaselines(paths);
  if (!reports) return reports.error();
  Expected<std::vector<fs::path>> more = ScoreDemoRetrievalAndObjects(paths);
  if (!more) return more.error();
  reports->insert(reports->end(), more->begin(), more->end());
  if (options.no_serve) {
    std::printf("\n");
    PrintReports(*reports);
    return OkStatus();
  }
  return ServeDemoLeaderboard(paths, options, *reports);
}

}  // namespace rio10
