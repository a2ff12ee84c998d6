// Leaderboard backends side by side in one run (issue 16, item 7; figures in
// docs/PERFORMANCE.md, "Leaderboard backends"): real `rio10 serve` and `rio10 worker`
// processes on a synthetic world, SQLite on one host (the server's own scoring threads) and
// PostgreSQL (tests/testing/postgres_cluster.h) with the server scoring nothing and 1, 2 and 4
// `rio10 worker` processes. Per variant: N val uploads from a few users, the wall time from
// the first upload until all are scored (submissions scored per minute), while 64 keep-alive
// connections read GET /api/v1/leaderboard (p50, p99, max). Each worker count runs twice:
// as deployed beside a server (scoring leaves the first core to HTTP) and with --all-cores.
// Each connection reads 5 times a second (--reads-per-s), 320 requests/s in all.
// Usage: backend_bench [--uploads 24] [--connections 64] [--reads-per-s 5] [--frames 150]
//                      [--sqlite-workers 2] [--workers 1,2,4]
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include "eval/dataset/dataset.h"
#include "eval/dataset/ground_truth.h"
#include "eval/formats/pose_file.h"
#include "eval/synth/synth_dataset.h"
#include "submissions/leaderboard_db.h"
#include "submissions/sql_db.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/process_test_util.h"
#include "tests/testing/temp_dir.h"

#include "server/http.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using testing::ChildProcess;

constexpr int kUsers = 4;

void Check(bool ok, const std::string& what) {
  if (!ok) {
    std::fprintf(stderr, "backend_bench: %s\n", what.c_str());
    std::exit(1);
  }
}

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

struct BenchOptions {
  int uploads = 24;
  int connections = 64;
  // Each connection's requests per second: unpaced readers would take both cores from scoring.
  double reads_per_s = 5;
  int frames = 150;  // a val job of ~1 s alone
  int sqlite_workers = 2;
  std::vector<int> worker_processes = {1, 2, 4};
};

struct Variant {
  std::string name;
  bool postgres = false;
  int workers = 0;         // server threads (SQLite) or worker processes (PostgreSQL)
  bool all_cores = false;  // `rio10 worker --all-cores`
};

struct Row {
  std::string name, load;
  double scoring_s = 0;
  std::int64_t scored = 0, failed = 0;
  std::size_t requests = 0;
  double p50 = 0, p99 = 0, max = 0;
  int read_failures = 0;
};

// Val predictions near the ground truth, one per upload (distinct files: distinct digests).
std::vector<std::string> Predictions(const std::vector<PoseRecord>& truth, int count) {
  std::mt19937 random(7);
  std::normal_distribution<double> noise(0, 0.05);
  std::vector<std::string> files;
  for (int i = 0; i < count; ++i) {
    std::vector<PoseRecord> noisy = truth;
    for (PoseRecord& record : noisy) {
      record.world_from_cam.translation += Eigen::Vector3d(noise(random), noise(random), 0);
    }
    files.push_back(FormatPoseFile(noisy));
  }
  return files;
}

std::int64_t Count(const std::string& db, const std::string& where) {
  Expected<sql::Database> open = OpenLeaderboardDatabase(db);
  if (!open.ok()) return -1;
  Expected<std::int64_t> n =
      sql::QueryInt64(*open, "SELECT COUNT(*) FROM submissions WHERE " + where);
  return n.ok() ? *n : -1;
}

Row RunVariant(const Variant& variant, const fs::path& dir, const fs::path& data,
               const fs::path& hidden, const std::string& db, const std::vector<std::string>& files,
               const BenchOptions& bench) {
  fs::create_directories(dir);
  const std::string store = (dir / "store").string();
  std::vector<std::string> tokens;
  for (int u = 0; u < kUsers; ++u) {
    const testing::CliRun added =
        testing::RunRio10(dir, {"admin", "--db", db, "add-user", "user" + std::to_string(u)});
    Check(added.exit_code == 0, "add-user: " + added.errors);
    tokens.push_back(added.output.substr(0, added.output.find('\n')));
  }
  // With PostgreSQL the server scores nothing (--workers 0) and keeps uploads in the database.
  const int serve_threads = variant.postgres ? 0 : variant.workers;
  std::vector<std::string> serve_args = {"serve",
                                         "--data",
                                         data.string(),
                                         "--hidden-gt",
                                         hidden.string(),
                                         "--db",
                                         db,
                                         "--port",
                                         "0",
                                         "--no-web",
                                         "--workers",
                                         std::to_string(serve_threads),
                                         "--jobs-per-user",
                                         "100000",
                                         "--quiet"};
  if (!variant.postgres) serve_args.insert(serve_args.end(), {"--store", store});
  std::fflush(stdout);  // a forked child would print what is buffered again
  ChildProcess serve(serve_args, dir / "serve");
  const std::string port_text =
      serve.WaitForOutput(R"(listening on http://127\.0\.0\.1:(\d+)/)", std::chrono::seconds(60));
  Check(!port_text.empty(), "rio10 serve did not start: " + serve.Stderr());
  const int port = std::stoi(port_text);
  std::vector<std::unique_ptr<ChildProcess>> workers;
  if (variant.postgres) {
    for (int w = 0; w < variant.workers; ++w) {
      std::vector<std::string> args = {
          "worker", "--db", db, "--data", data.string(), "--hidden-gt", hidden.string(), "--quiet"};
      if (variant.all_cores) args.push_back("--all-cores");
      std::fflush(stdout);
      workers.push_back(std::make_unique<ChildProcess>(args, dir / ("worker" + std::to_string(w))));
    }
  }

  // The readers: connected (one unmeasured request each) before the uploads start.
  std::atomic<bool> done{false};
  std::atomic<int> ready{0}, read_failures{0};
  std::mutex mutex;
  std::vector<double> latencies;
  std::vector<std::thread> readers;
  for (int c = 0; c < bench.connections; ++c) {
    readers.emplace_back([&] {
      httplib::Client client("127.0.0.1", port);
      client.set_keep_alive(true);
      client.set_tcp_nodelay(true);
      client.set_read_timeout(30, 0);
      const httplib::Headers headers = {{"Accept-Encoding", "gzip, deflate, br"}};
      if (!client.Get("/api/v1/leaderboard?split=val", headers)) read_failures.fetch_add(1);
      ready.fetch_add(1);
      std::vector<double> mine;
      const auto period = std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(1.0 / bench.reads_per_s));
      auto next = Clock::now();
      while (!done.load()) {
        next += period;
        std::this_thread::sleep_until(next);
        const auto start = Clock::now();
        auto res = client.Get("/api/v1/leaderboard?split=val", headers);
        mine.push_back(Ms(Clock::now() - start));
        if (!res || res->status != 200) read_failures.fetch_add(1);
      }
      std::lock_guard<std::mutex> lock(mutex);
      latencies.insert(latencies.end(), mine.begin(), mine.end());
    });
  }
  while (ready.load() < bench.connections)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));

  Row row;
  row.name = variant.name;
  row.load = LoadAverage();
  const auto start = Clock::now();
  {
    httplib::Client client("127.0.0.1", port);
    client.set_read_timeout(60, 0);
    for (std::size_t i = 0; i < files.size(); ++i) {
      httplib::MultipartFormDataItems items = {{"file", files[i], "pred.txt", "text/plain"},
                                               {"method", "Method " + std::to_string(i), "", ""},
                                               {"split", "val", "", ""},
                                               {"public", "true", "", ""}};
      auto res = client.Post("/api/v1/submissions",
                             {{"Authorization", "Bearer " + tokens[i % tokens.size()]}}, items);
      Check(res && res->status == 202,
            "upload " + std::to_string(i) + ": " + (res ? res->body : std::string("no answer")));
    }
  }
  const auto deadline = start + std::chrono::minutes(20);
  while (Count(db, "status IN ('queued', 'running')") != 0 && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  row.scoring_s = Ms(Clock::now() - start) / 1000;
  done = true;
  for (std::thread& t : readers) t.join();
  row.scored = Count(db, "status = 'finished'");
  row.failed = Count(db, "status = 'failed'");
  std::sort(latencies.begin(), latencies.end());
  auto at = [&](double q) {
    return latencies.empty() ? 0.0
                             : latencies[std::min(latencies.size() - 1,
                                                  static_cast<std::size_t>(q * latencies.size()))];
  };
  row.requests = latencies.size();
  row.p50 = at(0.5);
  row.p99 = at(0.99);
  row.max = latencies.empty() ? 0.0 : latencies.back();
  row.read_failures = read_failures.load();
  for (auto& worker : workers) worker->Kill();
  serve.Kill();
  std::printf(
      "%-22s load %s: %lld scored, %lld failed in %.1f s = %.1f per minute; board %zu requests, "
      "p50 %.1f p99 %.1f max %.1f ms, %d failed\n",
      row.name.c_str(), row.load.c_str(), static_cast<long long>(row.scored),
      static_cast<long long>(row.failed), row.scoring_s, 60.0 * row.scored / row.scoring_s,
      row.requests, row.p50, row.p99, row.max, row.read_failures);
  std::fflush(stdout);
  return row;
}

int Run(const BenchOptions& bench) {
  testing::TempDir dir("rio10-backend-bench");
  SynthOptions synth;
  synth.root = dir / "world";
  synth.scenes = 1;
  synth.rescans = 5;
  synth.frames = bench.frames;
  synth.quiet = true;
  Expected<SynthSummary> made = GenerateSynthDataset(synth);
  Check(made.ok(), "synth: " + (made.ok() ? "" : made.message()));
  Expected<Dataset> dataset = Dataset::Open(synth.root);
  Check(dataset.ok(), "dataset");
  Expected<std::vector<PoseRecord>> truth = LoadGroundTruth(*dataset, Split::kVal, std::nullopt);
  Check(truth.ok(), "val ground truth");
  const std::vector<std::string> files = Predictions(*truth, bench.uploads);
  std::printf("backend_bench: %u hardware threads; %d val uploads of %zu frames each\n",
              std::thread::hardware_concurrency(), bench.uploads, truth->size());

  std::string why;
  testing::PostgresCluster* cluster = testing::PostgresCluster::Shared(why);
  if (cluster == nullptr) std::printf("PostgreSQL variants skipped: %s\n", why.c_str());
  std::vector<Variant> variants = {
      {"SQLite, " + std::to_string(bench.sqlite_workers) + " serve threads", false,
       bench.sqlite_workers}};
  if (cluster != nullptr) {
    for (int n : bench.worker_processes) {
      const std::string name = "PostgreSQL, " + std::to_string(n) + " worker" + (n > 1 ? "s" : "");
      variants.push_back({name, true, n, false});
      variants.push_back({name + " --all-cores", true, n, true});
    }
  }
  std::vector<Row> rows;
  int index = 0;
  for (const Variant& variant : variants) {
    const fs::path run_dir = dir / ("run" + std::to_string(index++));
    const std::string db =
        variant.postgres ? cluster->NewDatabaseUri() : (run_dir / "lb.sqlite").string();
    rows.push_back(RunVariant(variant, run_dir, synth.root, made->hidden_gt_dir, db, files, bench));
  }
  std::printf(
      "\n| variant | load average (1/5/15 min) at start | scored | failed | wall time | "
      "scored per minute | board requests | p50 | p99 | max | failed reads |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& row : rows) {
    std::printf(
        "| %s | %s | %lld | %lld | %.1f s | %.1f | %zu | %.1f ms | %.1f ms | %.1f ms | %d |\n",
        row.name.c_str(), row.load.c_str(), static_cast<long long>(row.scored),
        static_cast<long long>(row.failed), row.scoring_s, 60.0 * row.scored / row.scoring_s,
        row.requests, row.p50, row.p99, row.max, row.read_failures);
  }
  return 0;
}

}  // namespace
}  // namespace rio10

int main(int argc, char** argv) {
  rio10::BenchOptions bench;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--uploads") bench.uploads = std::atoi(value.c_str());
    if (flag == "--connections") bench.connections = std::atoi(value.c_str());
    if (flag == "--reads-per-s") bench.reads_per_s = std::atof(value.c_str());
    if (flag == "--frames") bench.frames = std::atoi(value.c_str());
    if (flag == "--sqlite-workers") bench.sqlite_workers = std::atoi(value.c_str());
    if (flag == "--workers") {
      bench.worker_processes.clear();
      std::stringstream list(value);
      std::string item;
      while (std::getline(list, item, ','))
        bench.worker_processes.push_back(std::atoi(item.c_str()));
    }
  }
  return rio10::Run(bench);
}
