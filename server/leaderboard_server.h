// The leaderboard web service: the JSON API under /api/v1 (docs/API.md), the pages (web/),
// /healthz and /metrics, over cpp-httplib with an explicit thread pool, timeouts and upload
// limits, plus optional in-process scoring workers (worker_pool.h). The test ground truth is
// only read by the scorer; no route serves files from the hidden folder. Start-up is in
// leaderboard_server.cc, the routes in route_table.cc and the *_route(s).cc files (routes.h),
// uploads in submissions/upload_intake.h.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "metrics/base/expected.h"
#include "server/login_limiter.h"
#include "server/worker_pool.h"
#include "submissions/job_queue.h"

namespace rio10 {

struct ServerOptions {
  std::filesystem::path data_root;      // the dataset (frames of val and test)
  std::filesystem::path hidden_gt_dir;  // DIR/test_gt.txt (+ optional DIR/val_gt.txt)
  // The depth stores the scorer reads (ScoringConfig): part of the recorded fingerprint.
  std::optional<std::filesystem::path> val_depth_store;
  std::optional<std::filesystem::path> test_depth_store;
  std::filesystem::path db_path;    // an SQLite file or a postgresql:// URI
  std::filesystem::path store_dir;  // uploads with SQLite (PostgreSQL keeps them itself)
  // PostgreSQL: a request's statement running longer is cancelled (then 503 with Retry-After).
  std::chrono::milliseconds db_statement_timeout{30000};
  int db_connections = 64;  // the database connections of the HTTP threads, at most
  std::optional<std::filesystem::path> web_dir;  // web/ (pages/ and dist/); none: no pages
  std::string host = "127.0.0.1";
  int port = 8010;  // 0: an ephemeral port (see LeaderboardServer::port)
  // One pool thread per open keep-alive connection (docs/PERFORMANCE.md, Leaderboard).
  int http_threads = 128;   // httplib task queue size
  int scoring_workers = 1;  // in-process scoring threads (0: only external workers)
  int score_threads = 1;    // threads per scoring job (--score-threads)
  std::size_t max_upload_bytes = 64u << 20;         // request body, compressed or not
  std::size_t max_decompressed_bytes = 256u << 20;  // after gunzip
  std::size_t max_small_body_bytes = 64u << 10;     // JSON and form bodies of other routes
  SubmissionLimits limits;
  QueueOptions queue;
  int read_timeout_s = 30;
  int write_timeout_s = 30;
  int keep_alive_max_count = 100;
  LoginLimits login;  // failed sign-ins per account name and per address, password checks
  std::int64_t session_lifetime_s = 7 * 24 * 3600;
  bool secure_cookies = false;   // add `Secure` (behind HTTPS)
  bool behind_proxy = false;     // client address from a loopback proxy's X-Real-IP
  int debug_score_delay_ms = 0;  // tests: slow scoring down
  // The benchmark's "before" (tests/bench/server_bench.cc): the board rebuilt on the request
  // path once a second and scoring threads at nice 10 sharing every core.
  bool legacy_board_and_scoring = false;
  // Tests: called with the user id while an upload holds its user's slot, before validation.
  std::function<void(std::int64_t user_id)> debug_upload_hook;
  bool quiet = false;
};

class LeaderboardServer {
 public:
  // Opens (and migrates) the database, the store and the dataset, lists the split frames,
  // binds the socket and starts the scoring workers. Fails with a message naming what is wrong.
  static Expected<std::unique_ptr<LeaderboardServer>> Start(const ServerOptions& options,
                                                            Scorer scorer);
  ~LeaderboardServer();
  LeaderboardServer(const LeaderboardServer&) = delete;
  LeaderboardServer& operator=(const LeaderboardServer&) = delete;

  int port() const;  // the bound port
  // Serves until Stop() (from another thread or a signal handler thread).
  void Run();
  void Stop();

 private:
  LeaderboardServer() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rio10
