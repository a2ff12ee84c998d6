// Start-up of the leaderboard server: the database, the store, the dataset and its split
// frames, the val ground truth, the socket and the in-process workers. The routes are in
// route_table.cc and the *_routes.cc files.
#include "server/leaderboard_server.h"

#include <sys/socket.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "eval/dataset/ground_truth.h"
#include "eval/formats/pose_file.h"
#include "server/dataset_fingerprint.h"
#include "server/http_server.h"
#include "server/routes.h"
#include "server/server_state.h"
#include "server/unix_time.h"
#include "submissions/deployment_facts.h"
#include "submissions/leaderboard_db.h"

#include "server/http.h"

namespace rio10 {
namespace {

// The hidden ground truth, read at start with the rules of `rio10 eval` so a broken file
// refuses the start instead of failing every job: test_gt.txt (required), val_gt.txt or the
// public pose.txt files; both kept for the convention hints of uploads.
Status LoadHiddenGroundTruth(const ServerOptions& options, ServerState& state) {
  const std::filesystem::path test_gt = options.hidden_gt_dir / "test_gt.txt";
  if (!std::filesystem::is_regular_file(test_gt)) {
    return Error{"--hidden-gt " + options.hidden_gt_dir.string() +
                 ": no test_gt.txt (the hidden test ground truth, pose-file format)"};
  }
  Expected<std::vector<PoseRecord>> test = LoadGroundTruth(*state.dataset, Split::kTest, test_gt);
  if (!test.ok()) return Error{"--hidden-gt: " + test.message()};
  state.test_ground_truth = std::move(*test);
  std::optional<std::filesystem::path> val_gt = options.hidden_gt_dir / "val_gt.txt";
  if (!std::filesystem::is_regular_file(*val_gt)) val_gt.reset();
  Expected<std::vector<PoseRecord>> val = LoadGroundTruth(*state.dataset, Split::kVal, val_gt);
  if (!val.ok()) return Error{"val ground truth: " + val.message()};
  state.val_ground_truth = std::move(*val);
  return OkStatus();
}

// The database holds token digests and password hashes, the store every upload: readable by
// the service's user only (SQLite gives its -wal and -shm files the database file's mode).
Status KeepPrivate(const ServerOptions& options) {
  namespace fs = std::filesystem;
  if (IsPostgresLocation(options.db_path)) return OkStatus();  // the database keeps both
  std::error_code ec;
  fs::permissions(options.db_path, fs::perms::owner_read | fs::perms::owner_write,
                  fs::perm_options::replace, ec);
  if (ec) return Error{options.db_path.string() + ": cannot make it private: " + ec.message()};
  fs::permissions(options.store_dir, fs::perms::owner_all, fs::perm_options::replace, ec);
  if (ec) return Error{options.store_dir.string() + ": cannot make it private: " + ec.message()};
  return OkStatus();
}

// What `rio10 worker` processes compare with their own dataset before claiming jobs.
Status RecordFingerprint(const ServerOptions& options, ServerState& state) {
  FingerprintOptions fingerprint_options;
  fingerprint_options.quiet = options.quiet;
  fingerprint_options.val_depth_store = options.val_depth_store;
  fingerprint_options.test_depth_store = options.test_depth_store;
  Expected<std::string> fingerprint =
      DatasetFingerprint(*state.dataset, options.hidden_gt_dir, fingerprint_options);
  if (!fingerprint.ok()) return fingerprint.error();
  Expected<sql::Database> db = OpenLeaderboardDatabase(options.db_path);
  if (!db.ok()) return db.error();
  return RecordDeploymentFact(*db, kDatasetFingerprintKey, *fingerprint, NowSeconds());
}

// The database (migrated), the store, the dataset, its split frames and the val ground truth.
Status OpenData(const ServerOptions& options, ServerState& state) {
  Expected<sql::Database> db = OpenLeaderboardDatabase(options.db_path);
  if (!db.ok()) return db.error();
  LeaderboardDbOptions pooled;
  pooled.statement_timeout = options.db_statement_timeout;
  state.db_pool = std::make_unique<DbPool>(options.db_path, options.db_connections,
                                           std::chrono::seconds(5), pooled);
  Expected<UploadStore> store =
      IsPostgresLocation(options.db_path)
          ? Expected<UploadStore>(UploadStore::InDatabase(options.max_decompressed_bytes))
          : UploadStore::Open(options.store_dir, options.max_decompressed_bytes);
  if (!store.ok()) return store.error();
  // Files an upload wrote before the process died or the database was lost (upload_store.h).
  if (Expected<int> orphans = store->RemoveOrphans(*db); !orphans.ok()) {
    std::fprintf(stderr, "warning: upload files without a submission were not removed: %s\n",
                 orphans.message().c_str());
  } else if (*orphans > 0 && !options.quiet) {
    std::fprintf(stderr, "removed %d upload file(s) that no submission references\n", *orphans);
  }
  if (Status owned = KeepPrivate(options); !owned.ok()) return owned;
  state.store.emplace(std::move(*store));
  Expected<Dataset> dataset = Dataset::Open(options.data_root);
  if (!dataset.ok()) return dataset.error();
  state.dataset.emplace(std::move(*dataset));
  Expected<std::vector<FrameId>> val = state.dataset->ListFrames(Split::kVal);
  if (!val.ok()) return Error{"--data " + options.data_root.string() + ": " + val.message()};
  state.val_frames = std::move(*val);
  Expected<std::vector<FrameId>> test = state.dataset->ListFrames(Split::kTest);
  if (!test.ok()) return Error{"--data " + options.data_root.string() + ": " + test.message()};
  state.test_frames = std::move(*test);
  if (Status loaded = LoadHiddenGroundTruth(options, state); !loaded.ok()) return loaded;
  return RecordFingerprint(options, state);
}

void ConfigureHttp(const ServerOptions& options, httplib::Server& http) {
  http.new_task_queue = [threads = options.http_threads] {
    return new httplib::ThreadPool(static_cast<std::size_t>(threads));  // httplib's interface
  };
  http.set_read_timeout(options.read_timeout_s, 0);
  http.set_write_timeout(options.write_timeout_s, 0);
  http.set_keep_alive_max_count(static_cast<std::size_t>(options.keep_alive_max_count));
  // httplib writes the status line and headers, then the body: without TCP_NODELAY the body
  // waits for the client's delayed ACK (~40 ms per answer on a keep-alive connection).
  http.set_tcp_nodelay(true);
  http.set_payload_max_length(options.max_upload_bytes);
}

// The bound port, listening with a backlog of SOMAXCONN (httplib 0.11 listens with 5, and a
// burst of connections beyond it was reset: http_server.h).
Expected<int> BindPort(const ServerOptions& options, HttpServer& http) {
  if (options.port == 0) {
    const int port = http.bind_to_any_port(options.host);
    if (port <= 0) return Error{"cannot bind to " + options.host + " (any port)"};
    return port;
  }
  errno = 0;
  if (!http.bind_to_port(options.host, options.port)) {
    const std::string where = options.host + ":" + std::to_string(options.port);
    if (errno == EADDRINUSE) {
      return Error{"port " + std::to_string(options.port) + " on " + options.host +
                   " is already in use by another process (another `rio10 serve`?): stop it, "
                   "or pass another --port (--port 0 picks a free one)"};
    }
    return Error{"cannot listen on " + where + ": " +
                 (errno != 0 ? std::string(std::strerror(errno)) : std::string("bind failed")) +
                 " (--port 0 picks a free port)"};
  }
  return options.port;
}

Expected<int> Bind(const ServerOptions& options, HttpServer& http) {
  Expected<int> port = BindPort(options, http);
  if (port.ok() && !http.RaiseListenBacklog()) {
    return Error{"cannot listen on " + options.host + " with a backlog of " +
                 std::to_string(SOMAXCONN)};
  }
  return port;
}

Expected<std::unique_ptr<WorkerPool>> StartWorkers(const ServerOptions& options, Scorer scorer) {
  WorkerPoolOptions pool;
  pool.db_path = options.db_path;
  pool.store_dir = options.store_dir;
  pool.threads = options.scoring_workers;
  pool.score_threads = options.score_threads;
  pool.queue = options.queue;
  pool.role = "serve";
  pool.leave_core_for_http = !options.legacy_board_and_scoring;
  pool.debug_score_delay_ms = options.debug_score_delay_ms;
  pool.max_text_bytes = options.max_decompressed_bytes;
  pool.quiet = options.quiet;
  return WorkerPool::Start(pool, std::move(scorer));
}

}  // namespace

struct LeaderboardServer::Impl {
  ServerState state;
  HttpServer http;
  int bound_port = 0;
};

Expected<std::unique_ptr<LeaderboardServer>> LeaderboardServer::Start(const ServerOptions& options,
                                                                      Scorer scorer) {
  std::unique_ptr<LeaderboardServer> server(new LeaderboardServer());  // private constructor
  server->impl_ = std::make_unique<Impl>();
  Impl& impl = *server->impl_;
  ServerState& state = impl.state;
  state.options = options;
  state.login_limiter = std::make_unique<LoginLimiter>(options.login);
  if (Status opened = OpenData(options, state); !opened.ok()) return opened.error();
  ConfigureHttp(options, impl.http);
  AddRoutes(impl.http, state);
  Expected<int> port = Bind(options, impl.http);
  if (!port.ok()) return port.error();
  impl.bound_port = *port;
  if (options.scoring_workers > 0) {
    Expected<std::unique_ptr<WorkerPool>> workers = StartWorkers(options, std::move(scorer));
    if (!workers.ok()) return workers.error();
    state.workers = std::move(*workers);
  }
  return server;
}

LeaderboardServer::~LeaderboardServer() {
  if (!impl_) return;
  Stop();
  if (impl_->state.workers) impl_->state.workers->Stop();
}

int LeaderboardServer::port() const { return impl_->bound_port; }

void LeaderboardServer::Run() { impl_->http.listen_after_bind(); }

void LeaderboardServer::Stop() { impl_->http.stop(); }

}  // namespace rio10
