// `rio10 serve`: the leaderboard web service with in-process scoring workers.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "eval/cli_grammar/cli_grammar.h"
#include "server/cli/verbs.h"
#include "server/leaderboard_server.h"
#include "server/scoring.h"
#include "server/signal_wait.h"
#include "submissions/leaderboard_db.h"

namespace rio10 {
namespace {

// <dir of the executable>/web when it holds the built pages (build/rio10 -> build/web).
std::optional<std::filesystem::path> DefaultWebDir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return std::nullopt;
  const std::filesystem::path web = exe.parent_path() / "web";
  if (!std::filesystem::is_regular_file(web / "pages" / "leaderboard.html", ec))
    return std::nullopt;
  return web;
}

// The options that are not ServerOptions fields as typed.
struct ServeArguments {
  std::string web_dir;
  bool no_web = false;
  std::size_t max_upload_mb = ServerOptions{}.max_upload_bytes >> 20;
  std::size_t max_text_mb = ServerOptions{}.max_decompressed_bytes >> 20;
  std::vector<std::filesystem::path> depth_stores;
  int db_statement_timeout_ms = 30000;
};

void AddServeOptions(CLI::App& app, ServerOptions& options, ServeArguments& args) {
  app.add_option("--data", options.data_root, "dataset root (frames of val and test)")
      ->required()
      ->check(CLI::ExistingDirectory);
  app.add_option("--hidden-gt", options.hidden_gt_dir,
                 "folder with test_gt.txt (and optional val_gt.txt, stats.txt); never served")
      ->required()
      ->check(CLI::ExistingDirectory);
  app.add_option("--db", options.db_path,
                 "leaderboard database: an SQLite file (created if missing) or a PostgreSQL "
                 "URI postgresql://USER@HOST/DB (docs/DEPLOYMENT.md)")
      ->required();
  app.add_option("--store", options.store_dir,
                 "folder for uploaded files (by content hash); required with SQLite, unused "
                 "with PostgreSQL (uploads live in the database)");
  app.add_option("--db-statement-timeout-ms", args.db_statement_timeout_ms,
                 "PostgreSQL: cancel a request's statement after this long (the request gets "
                 "503 with Retry-After)")
      ->check(CLI::Range(1, 3600000))
      ->capture_default_str();
  app.add_option("--db-connections", options.db_connections,
                 "database connections of the HTTP threads, at most (then 503 with Retry-After)")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  app.add_option("--web", args.web_dir,
                 "folder of the built pages (pages/*.html, *.js, *.css: `node web/build.mjs "
                 "--outdir DIR`); default: web/ next to the rio10 executable (the CMake build "
                 "writes build/web/) if it holds pages/, else only the API is served");
  app.add_flag("--no-web", args.no_web, "serve only the API, no pages");
  app.add_option("--host", options.host, "address to listen on")->capture_default_str();
  app.add_option("--port", options.port, "port (0: any free port, printed)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  app.add_option("--workers", options.scoring_workers,
                 "scoring threads inside the server (0: only `rio10 worker` processes score)")
      ->capture_default_str()
      ->check(CLI::Range(0, 64));
  app.add_option("--score-threads", options.score_threads, "threads per scoring job")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  app.add_option("--http-threads", options.http_threads, "HTTP thread pool size")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  app.add_option("--max-upload-mb", args.max_upload_mb, "maximum request body (MiB)")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  app.add_option("--max-text-mb", args.max_text_mb, "maximum size of a decompressed upload (MiB)")
      ->capture_default_str()
      ->check(CLI::Range(1, 16384));
  app.add_option("--test-per-day", options.limits.test_per_day,
                 "test submissions per user per UTC day")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  app.add_option("--jobs-per-user", options.limits.concurrent_per_user,
                 "queued + running submissions per user")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--lease-s", options.queue.lease_s, "scoring lease; renewed while scoring")
      ->check(CLI::Range(1, 86400))
      ->capture_default_str();
  app.add_option("--max-attempts", options.queue.max_attempts,
                 "claims before a job that keeps crashing its worker is failed")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_flag("--secure-cookies", options.secure_cookies, "mark cookies Secure (behind HTTPS)");
  app.add_flag("--behind-proxy", options.behind_proxy,
               "a reverse proxy on this host forwards every request (server/deploy/nginx): take "
               "the client address of requests from 127.0.0.1 from their X-Real-IP header, so "
               "the per-address sign-in limit counts each client, not the proxy");
  app.add_option("--debug-score-delay-ms", options.debug_score_delay_ms,
                 "testing only: hold every job this long before scoring")
      ->check(CLI::Range(0, 3600000));
  app.add_option("--depth-store", args.depth_stores,
                 "score a split from its depth store (`rio10 pack-depth`; once for val, once for "
                 "test); workers must score from the same depth maps")
      ->check(CLI::ExistingFile);
  cli::AddQuiet(app, options.quiet);
}

// Sets options.web_dir from --web / --no-web (default: DefaultWebDir); the message of a bad
// argument.
std::optional<std::string> ResolveWebDir(const ServeArguments& args, ServerOptions& options) {
  if (!args.web_dir.empty() && args.no_web) return "--web and --no-web exclude each other";
  if (args.web_dir.empty()) {
    if (!args.no_web) options.web_dir = DefaultWebDir();
    return std::nullopt;
  }
  if (!std::filesystem::is_regular_file(std::filesystem::path(args.web_dir) / "pages" /
                                        "leaderboard.html")) {
    return "--web " + args.web_dir + ": no pages/leaderboard.html (build the pages with `node " +
           "web/build.mjs --outdir " + args.web_dir + "`)";
  }
  options.web_dir = args.web_dir;
  return std::nullopt;
}

// The scorer, the server, then serving until SIGINT/SIGTERM.
Status ServeUntilStopped(const ServerOptions& options) {
  ScoringConfig scoring;
  scoring.data_root = options.data_root;
  scoring.hidden_gt_dir = options.hidden_gt_dir;
  scoring.val_depth_store = options.val_depth_store;
  scoring.test_depth_store = options.test_depth_store;
  scoring.quiet = options.quiet;
  Expected<Scorer> scorer = MakeEvaluationScorer(scoring);
  if (!scorer.ok()) return scorer.error();
  SignalWaiter signals;
  Expected<std::unique_ptr<LeaderboardServer>> server = LeaderboardServer::Start(options, *scorer);
  if (!server.ok()) return server.error();
  LeaderboardServer* running = server->get();
  signals.Start([running] { running->Stop(); });
  std::printf("rio10 serve: listening on http://%s:%d/\n", options.host.c_str(), running->port());
  if (!options.quiet) {
    std::fprintf(stderr, "rio10 serve: %s%s\n",
                 options.web_dir ? "pages from " : "no pages (API only)",
                 options.web_dir ? options.web_dir->c_str() : "");
  }
  std::fflush(stdout);
  running->Run();
  return OkStatus();
}

}  // namespace

int RunServe(int argc, char** argv) {
  CLI::App app{
      "Run the leaderboard web service: JSON API under /api/v1, pages, /healthz, "
      "/metrics, and scoring workers (docs/API.md)",
      "rio10 serve"};
  ServerOptions options;
  ServeArguments args;
  AddServeOptions(app, options, args);
  if (const std::optional<int> exit_code = cli::Parse(app, argc, argv)) return *exit_code;
  if (!IsPostgresLocation(options.db_path) && options.store_dir.empty()) {
    std::fprintf(stderr, "rio10 serve: --store is required with an SQLite --db\n");
    return cli::kExitUsage;
  }
  if (std::optional<std::string> bad = ResolveWebDir(args, options)) {
    std::fprintf(stderr, "rio10 serve: %s\n", bad->c_str());
    return cli::kExitUsage;
  }
  if (Status sorted = SortDepthStoresBySplit(args.depth_stores, options.val_depth_store,
                                             options.test_depth_store);
      !sorted.ok()) {
    std::fprintf(stderr, "rio10 serve: %s\n", sorted.message().c_str());
    return cli::kExitFailed;
  }
  options.db_statement_timeout = std::chrono::milliseconds(args.db_statement_timeout_ms);
  options.max_upload_bytes = args.max_upload_mb << 20;
  options.max_decompressed_bytes = args.max_text_mb << 20;
  if (Status served = ServeUntilStopped(options); !served) {
    std::fprintf(stderr, "rio10 serve: %s\n", served.message().c_str());
    return cli::kExitFailed;
  }
  return cli::kExitOk;
}

}  // namespace rio10
