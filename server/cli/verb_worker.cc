// `rio10 worker`: a scoring process beside `rio10 serve` (same SQLite database and store on
// one host, or the same PostgreSQL database from any host).
#include <CLI/CLI.hpp>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <optional>

#include "eval/cli_grammar/cli_grammar.h"
#include "server/cli/verbs.h"
#include "server/dataset_fingerprint.h"
#include "server/scoring.h"
#include "server/signal_wait.h"
#include "server/worker_pool.h"
#include "submissions/leaderboard_db.h"

namespace rio10 {
namespace {

Expected<std::string> WorkerFingerprint(const ScoringConfig& scoring, bool quiet) {
  Expected<Dataset> dataset = Dataset::Open(scoring.data_root);
  if (!dataset.ok()) return dataset.error();
  FingerprintOptions options;
  options.quiet = quiet;
  options.val_depth_store = scoring.val_depth_store;
  options.test_depth_store = scoring.test_depth_store;
  return DatasetFingerprint(*dataset, scoring.hidden_gt_dir, options);
}

}  // namespace

int RunWorker(int argc, char** argv) {
  CLI::App app{
      "Claim and score queued leaderboard submissions (any number of these may run "
      "beside `rio10 serve`)",
      "rio10 worker"};
  WorkerPoolOptions options;
  ScoringConfig scoring;
  app.add_option("--db", options.db_path,
                 "leaderboard database: the SQLite file of `rio10 serve`, or its PostgreSQL URI "
                 "postgresql://USER@HOST/DB (workers on other hosts)")
      ->required()
      ->check(CLI::Validator(
          [](std::string& value) -> std::string {
            if (IsPostgresLocation(value) || std::filesystem::is_regular_file(value)) return "";
            return "no such file: " + value;
          },
          "FILE|URI"));
  app.add_option("--data", scoring.data_root, "dataset root")
      ->required()
      ->check(CLI::ExistingDirectory);
  app.add_option("--hidden-gt", scoring.hidden_gt_dir, "folder with test_gt.txt")
      ->required()
      ->check(CLI::ExistingDirectory);
  app.add_option("--store", options.store_dir,
                 "folder of uploaded files; required with SQLite, unused with PostgreSQL")
      ->check(CLI::ExistingDirectory);
  app.add_option("--threads", options.threads, "jobs scored at once")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--score-threads", options.score_threads, "threads per job")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_option("--lease-s", options.queue.lease_s, "scoring lease; renewed while scoring")
      ->check(CLI::Range(1, 86400))
      ->capture_default_str();
  app.add_option("--max-attempts", options.queue.max_attempts, "claims before a job is failed")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  std::size_t max_text_mb = kDefaultMaxUploadTextBytes >> 20;
  app.add_option("--max-text-mb", max_text_mb,
                 "largest decompressed upload to read from the store (MiB): the --max-text-mb "
                 "of `rio10 serve`")
      ->capture_default_str()
      ->check(CLI::Range(1, 16384));
  app.add_option("--debug-score-delay-ms", options.debug_score_delay_ms,
                 "testing only: hold every job this long before scoring")
      ->check(CLI::Range(0, 3600000));
  bool all_cores = false;
  app.add_flag("--all-cores", all_cores,
               "score on every core (a host without `rio10 serve`); by default scoring leaves "
               "the first core to the HTTP threads of a server on the same host");
  std::vector<std::filesystem::path> depth_stores;
  app.add_option("--depth-store", depth_stores,
                 "score a split from its depth store (`rio10 pack-depth`; once for val, once for "
                 "test): its depth maps must equal those `rio10 serve` recorded")
      ->check(CLI::ExistingFile);
  cli::AddQuiet(app, options.quiet);
  if (const std::optional<int> exit_code = cli::Parse(app, argc, argv)) return *exit_code;
  if (Status sorted =
          SortDepthStoresBySplit(depth_stores, scoring.val_depth_store, scoring.test_depth_store);
      !sorted.ok()) {
    std::fprintf(stderr, "rio10 worker: %s\n", sorted.message().c_str());
    return cli::kExitFailed;
  }
  options.max_text_bytes = max_text_mb << 20;
  options.leave_core_for_http = !all_cores;
  if (!IsPostgresLocation(options.db_path) && options.store_dir.empty()) {
    std::fprintf(stderr, "rio10 worker: --store is required with an SQLite --db\n");
    return cli::kExitUsage;
  }
  if (Expected<std::string> fingerprint = WorkerFingerprint(scoring, options.quiet);
      fingerprint.ok()) {
    options.dataset_fingerprint = *fingerprint;
  } else {
    std::fprintf(stderr, "rio10 worker: %s\n", fingerprint.message().c_str());
    return cli::kExitFailed;
  }
  scoring.quiet = options.quiet;
  Expected<Scorer> scorer = MakeEvaluationScorer(scoring);
  if (!scorer.ok()) {
    std::fprintf(stderr, "rio10 worker: %s\n", scorer.message().c_str());
    return cli::kExitFailed;
  }
  SignalWaiter signals;
  Expected<std::unique_ptr<WorkerPool>> pool = WorkerPool::Start(options, *scorer);
  if (!pool.ok()) {
    std::fprintf(stderr, "rio10 worker: %s\n", pool.message().c_str());
    return cli::kExitFailed;
  }
  std::mutex mutex;
  std::condition_variable stopped;
  bool stop = false;
  signals.Start([&] {
    std::lock_guard<std::mutex> lock(mutex);
    stop = true;
    stopped.notify_all();
  });
  if (!options.quiet) std::fprintf(stderr, "rio10 worker: waiting for jobs\n");
  std::unique_lock<std::mutex> lock(mutex);
  stopped.wait(lock, [&] { return stop; });
  (*pool)->Stop();
  return 0;
}

}  // namespace rio10
