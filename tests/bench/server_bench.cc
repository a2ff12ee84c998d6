// The leaderboard service under load, over loopback (issue 8, item 9; figures in
// docs/PERFORMANCE.md, "Leaderboard service"). A plain program rather than Google Benchmark
// cases, since it reports latency percentiles of concurrent clients:
//  1. GET /api/v1/leaderboard latency (p50, p90, p99, max) from 64 keep-alive connections,
//     idle and while two submissions are scoring all the time (the real Evaluate-backed
//     scorer on a synthetic world; a feeder re-uploads so two jobs are always running), with
//     100 public entries on the board.
//  2. Upload and validate a 165,744-line test file (the size of the full test split) over
//     HTTP against a data root with the official test frame list: plain and gzip, client
//     wall time to the 202, and the validation alone in-process.
//  3. The board while two submissions of its split score, val and test, on
//     SQLite and on PostgreSQL (a cluster of its own, tests/testing/postgres_cluster.h), the
//     old behaviour ("before": the board rebuilt on the request path, scoring at nice 10) and
//     the new one side by side (issue 16, item 6).
// Without --only all three run, in that order; usage: server_bench --help.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <tbb/task_arena.h>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "eval/dataset/benchmark.h"
#include "eval/dataset/dataset.h"
#include "eval/dataset/ground_truth.h"
#include "eval/formats/pose_file.h"
#include "eval/scoring/evaluate.h"
#include "eval/synth/synth_dataset.h"
#include "metrics/base/gzip.h"
#include "server/accounts.h"
#include "server/leaderboard_server.h"
#include "server/scoring.h"
#include "submissions/job_queue.h"
#include "submissions/leaderboard_db.h"
#include "submissions/upload_store.h"
#include "submissions/validation.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/temp_dir.h"

#include "server/http.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr int kTestFrames = 165744;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

std::int64_t Now() {
  return std::chrono::duration_cast<std::chrono::seconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

constexpr const char* kUsage =
    "usage: server_bench [--connections 64] [--seconds 10] [--http-threads 128]\n"
    "                    [--keep-alive-max 100] [--world DIR (reused)] [--score-threads 1]\n"
    "                    [--only upload|leaderboard|scoring]\n"
    "The leaderboard service under load over loopback: the upload and validation of a\n"
    "full-size test file, the leaderboard latency idle and while scoring, and the board\n"
    "while scoring on SQLite and PostgreSQL. Without --only every scenario runs.\n";

void Check(bool ok, const std::string& what) {
  if (!ok) {
    std::fprintf(stderr, "server_bench: %s\n", what.c_str());
    std::exit(1);
  }
}

struct Percentiles {
  std::size_t n = 0;
  double p50 = 0, p90 = 0, p99 = 0, max = 0;
  std::size_t over_1s = 0;
};
Percentiles Summarise(std::vector<double> values) {
  Percentiles p;
  if (values.empty()) return p;
  std::sort(values.begin(), values.end());
  auto at = [&](double q) {
    return values[std::min(values.size() - 1, static_cast<std::size_t>(q * values.size()))];
  };
  p.n = values.size();
  p.p50 = at(0.50);
  p.p90 = at(0.90);
  p.p99 = at(0.99);
  p.max = values.back();
  p.over_1s = static_cast<std::size_t>(values.end() -
                                       std::upper_bound(values.begin(), values.end(), 1000.0));
  return p;
}

// `connections` keep-alive clients GET `path` for `seconds`; latencies in ms. Each client
// connects and makes one unmeasured request first (connecting is not the steady state; with
// httplib's listen backlog of 5 a burst of 64 connects cost 1-3 s SYN retransmits).
std::vector<double> ReadLoad(int port, const std::string& path, int connections, double seconds,
                             std::atomic<int>* failures) {
  std::mutex mutex;
  std::vector<double> all;
  std::atomic<int> ready{0};
  std::atomic<bool> go{false};
  Clock::time_point end;
  std::vector<std::thread> threads;
  for (int i = 0; i < connections; ++i) {
    threads.emplace_back([&] {
      httplib::Client client("127.0.0.1", port);
      client.set_keep_alive(true);
      client.set_tcp_nodelay(true);  // as browsers do
      client.set_read_timeout(30, 0);
      // What browsers send (the answer is gzip; httplib's client inflates it).
      const httplib::Headers headers = {{"Accept-Encoding", "gzip, deflate, br"}};
      if (!client.Get(path, headers)) failures->fetch_add(1);
      ready.fetch_add(1);
      while (!go.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      std::vector<double> mine;
      while (Clock::now() < end) {
        const auto start = Clock::now();
        auto res = client.Get(path, headers);
        mine.push_back(Ms(Clock::now() - start));
        if (!res || res->status != 200) failures->fetch_add(1);
      }
      std::lock_guard<std::mutex> lock(mutex);
      all.insert(all.end(), mine.begin(), mine.end());
    });
  }
  while (ready.load() < connections) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  end = Clock::now() +
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  go = true;
  for (std::thread& t : threads) t.join();
  return all;
}

// One public, scored board entry "Method U.M" of `user_id`, as a worker would leave it.
void SeedScoredEntry(sql::Database& db, std::int64_t user_id, const std::string& split, int u,
                     int m, const std::string& digest, const JobResult& result) {
  NewSubmission s;
  s.user_id = user_id;
  s.split = split;
  s.method = "Method " + std::to_string(u) + "." + std::to_string(m);
  s.description = "A method description of a reasonable length for the board.";
  s.paper_url = "https://example.org/paper";
  s.is_public = true;
  s.content_sha256 = digest;
  s.file_name = "pred.txt";
  s.validation_json = "{}";
  Expected<EnqueueOutcome> queued = EnqueueSubmission(db, s, Now(), {100000, 100000});
  Check(queued.ok() && queued->id, "enqueue");
  Expected<std::optional<ClaimedJob>> claimed = ClaimNextJob(db, "seed", Now(), {});
  Check(claimed.ok() && claimed->has_value(), "claim");
  Check(RecordResult(db, (*claimed)->submission_id, "seed", result, Now()).ok(), "record");
}

std::int64_t CountStatus(const fs::path& db_path, const std::string& where) {
  thread_local std::map<fs::path, sql::Database> open;  // one connection per thread and file
  auto db = open.find(db_path);
  if (db == open.end()) {
    Expected<sql::Database> opened = OpenLeaderboardDatabase(db_path);
    Check(opened.ok(), "open " + db_path.string());
    db = open.emplace(db_path, std::move(*opened)).first;
  }
  sql::Query q(db->second.Prepare("SELECT COUNT(*) FROM submissions WHERE " + where));
  Expected<bool> row = q.Step();
  return row.ok() && *row ? q.GetInt64(0) : -1;
}

// Keeps two jobs running (and one queued) on the server at `port` all the time: uploads files
// of `split` made by `make_file`, public, as the users of `tokens` in turn, while fewer than
// three submissions of `db` are queued or running. Until Stop() or destruction.
class Feeder {
 public:
  Feeder(int port, const fs::path& db, const std::vector<std::string>& tokens,
         const std::string& split, std::function<std::string(std::mt19937&)> make_file) {
    thread_ = std::thread([this, port, db, tokens, split, make_file] {
      httplib::Client client("127.0.0.1", port);
      client.set_read_timeout(60, 0);
      std::mt19937 random(11);
      std::size_t user = 0;
      while (feeding_.load()) {
        if (CountStatus(db, "status IN ('queued', 'running')") >= 3) {
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
          continue;
        }
        httplib::MultipartFormDataItems items = {
            {"file", make_file(random), "p.txt", "text/plain"},
            {"method", "Fed " + std::to_string(uploads_.load()), "", ""},
            {"split", split, "", ""},
            {"public", "true", "", ""}};
        auto res =
            client.Post("/api/v1/submissions",
                        {{"Authorization", "Bearer " + tokens[user++ % tokens.size()]}}, items);
        if (res && res->status == 202) {
          uploads_.fetch_add(1);
        } else {
          std::fprintf(stderr, "feeder: upload refused: %s\n",
                       res ? res->body.substr(0, 200).c_str() : "no answer");
          std::this_thread::sleep_for(std::chrono::milliseconds(200));
        }
      }
    });
  }
  ~Feeder() { Stop(); }
  Feeder(const Feeder&) = delete;
  Feeder& operator=(const Feeder&) = delete;

  void Stop() {
    feeding_ = false;
    if (thread_.joinable()) thread_.join();
  }

 private:
  std::atomic<bool> feeding_{true};
  std::atomic<int> uploads_{0};
  std::thread thread_;
};

// A val prediction for the synthetic world: ground truth plus noise.
std::string NoisyValPrediction(const Dataset& dataset, const std::vector<FrameId>& frames,
                               std::mt19937& random, double sigma_m) {
  std::normal_distribution<double> noise(0, sigma_m);
  std::string text;
  for (const FrameId& frame : frames) {
    Expected<Pose> pose = ReadPoseMatrixFile(dataset.PosePath(frame));
    if (!pose.ok()) continue;
    const Eigen::Quaterniond& q = pose->rotation;
    char line[256];
    std::snprintf(line, sizeof(line), "%s %.9f %.9f %.9f %.9f %.6f %.6f %.6f\n",
                  frame.ToString().c_str(), q.w(), q.x(), q.y(), q.z(),
                  pose->translation.x() + noise(random), pose->translation.y() + noise(random),
                  pose->translation.z() + noise(random));
    text += line;
  }
  return text;
}

struct LatencyOptions {
  int connections = 64;
  double seconds = 10;
  int http_threads = ServerOptions{}.http_threads;
  int keep_alive_max_count = 100;
  fs::path world;         // reused when it holds a synthetic world already
  int score_threads = 1;  // --only scoring: threads per scoring job
};

void LeaderboardLatency(const fs::path& dir, const LatencyOptions& bench) {
  const int connections = bench.connections;
  const double seconds = bench.seconds;
  std::printf(
      "== GET /api/v1/leaderboard, %d keep-alive connections, %d HTTP threads, %d requests per "
      "connection ==\n",
      connections, bench.http_threads, bench.keep_alive_max_count);
  SynthOptions synth;
  synth.root = bench.world.empty() ? dir / "world" : bench.world;
  synth.scenes = 1;
  synth.rescans = 2;
  synth.frames = 300;
  synth.quiet = true;
  const auto synth_start = Clock::now();
  SynthSummary summary;
  if (fs::exists(synth.root / "synth.json")) {
    summary.hidden_gt_dir = SynthHiddenGtDir(synth);
  } else {
    Expected<SynthSummary> made = GenerateSynthDataset(synth);
    Check(made.ok(), "synth: " + (made.ok() ? "" : made.message()));
    summary = *made;
    std::printf("synthetic world: %zu frames in %.1f s\n", made->frames,
                Ms(Clock::now() - synth_start) / 1000);
  }
  const SynthSummary* world = &summary;
  Expected<Dataset> dataset = Dataset::Open(synth.root);
  Check(dataset.ok(), "dataset");
  Expected<std::vector<FrameId>> val_frames = dataset->ListFrames(Split::kVal);
  Check(val_frames.ok(), "val frames");
  std::mt19937 random(3);

  ScoringConfig scoring;
  scoring.data_root = synth.root;
  scoring.hidden_gt_dir = world->hidden_gt_dir;
  scoring.quiet = true;
  Expected<Scorer> scorer = MakeEvaluationScorer(scoring);
  Check(scorer.ok(), "scorer");

  // 100 public finished entries (10 users x 10 methods) with a real summary.
  const fs::path db_path = dir / "lb.sqlite";
  std::vector<std::string> tokens;
  {
    Expected<sql::Database> db = OpenLeaderboardDatabase(db_path);
    Check(db.ok(), "db");
    Expected<UploadStore> store = UploadStore::Open(dir / "store");
    Check(store.ok(), "store");
    const std::string prediction = NoisyValPrediction(*dataset, *val_frames, random, 0.03);
    ClaimedJob job;
    job.split = "val";
    job.file_name = "pred.txt";
    const auto score_start = Clock::now();
    Expected<JobResult> result = (*scorer)(job, prediction);
    Check(result.ok(), "scoring: " + (result.ok() ? "" : result.message()));
    std::printf("one val job (%zu frames) scores in %.0f ms\n", val_frames->size(),
                Ms(Clock::now() - score_start));
    const std::string digest = *store->Put(prediction);
    for (int u = 0; u < 10; ++u) {
      tokens.push_back(AddUser(*db, "user" + std::to_string(u), 0)->token);
      for (int m = 0; m < 10; ++m) {
        SeedScoredEntry(*db, u + 1, "val", u, m, digest, *result);
      }
    }
  }

  ServerOptions options;
  options.data_root = synth.root;
  options.hidden_gt_dir = world->hidden_gt_dir;
  options.db_path = db_path;
  options.store_dir = dir / "store";
  options.port = 0;
  options.http_threads = bench.http_threads;
  options.keep_alive_max_count = bench.keep_alive_max_count;
  options.scoring_workers = 2;
  options.limits = {1000, 1000};
  options.quiet = true;
  Expected<std::unique_ptr<LeaderboardServer>> server = LeaderboardServer::Start(options, *scorer);
  Check(server.ok(), "server: " + (server.ok() ? "" : server.message()));
  std::thread serving([&] { (*server)->Run(); });
  const int port = (*server)->port();
  {
    httplib::Client probe("127.0.0.1", port);  // closed before the load (it holds a thread)
    for (int i = 0; i < 100 && !probe.Get("/healthz"); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    auto board = probe.Get("/api/v1/leaderboard?split=val");
    Check(board && board->status == 200, "leaderboard");
    std::printf("leaderboard answer: %zu entries, %zu bytes\n",
                Json::parse(board->body)["entries"].size(), board->body.size());
  }

  // What one answer costs with each Accept-Encoding a client may send (browsers: br, gzip).
  for (const char* encoding : {"", "gzip, deflate", "gzip, deflate, br"}) {
    httplib::Client one("127.0.0.1", port);
    one.set_decompress(false);
    std::vector<double> times;
    std::size_t bytes = 0;
    std::string used;
    for (int i = 0; i < 30; ++i) {
      const auto t0 = Clock::now();
      auto res = one.Get("/api/v1/leaderboard?split=val", {{"Accept-Encoding", encoding}});
      times.push_back(Ms(Clock::now() - t0));
      Check(res && res->status == 200, "leaderboard");
      bytes = res->body.size();
      used = res->get_header_value("Content-Encoding");
    }
    std::printf("one client, Accept-Encoding '%s': %zu bytes (%s), p50 %.2f ms\n", encoding, bytes,
                used.empty() ? "identity" : used.c_str(), Summarise(times).p50);
  }
  auto report = [&](const char* label, const std::vector<double>& latencies, int failures,
                    double secs) {
    const Percentiles p = Summarise(latencies);
    std::printf(
        "%-28s %7zu requests (%6.0f/s), p50 %6.2f ms, p90 %6.2f ms, p99 %6.2f ms, "
        "max %7.2f ms (%zu over 1 s), %d failed\n",
        label, p.n, p.n / secs, p.p50, p.p90, p.p99, p.max, p.over_1s, failures);
  };
  const std::string path = "/api/v1/leaderboard?split=val";
  {
    std::atomic<int> failures{0};
    const std::vector<double> idle = ReadLoad(port, path, connections, seconds / 2, &failures);
    report("idle", idle, failures.load(), seconds / 2);
  }
  Feeder feeder(port, db_path, tokens, "val", [&](std::mt19937& feed_random) {
    return NoisyValPrediction(*dataset, *val_frames, feed_random, 0.05);
  });
  while (CountStatus(db_path, "status = 'running'") < 2) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const std::int64_t finished_before = CountStatus(db_path, "status = 'finished'");
  std::atomic<int> failures{0};
  std::atomic<bool> sampling{true};
  std::vector<std::int64_t> running_samples;
  std::thread sampler([&] {
    while (sampling.load()) {
      running_samples.push_back(CountStatus(db_path, "status = 'running'"));
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  const std::vector<double> busy = ReadLoad(port, path, connections, seconds, &failures);
  sampling = false;
  sampler.join();
  const std::int64_t scored = CountStatus(db_path, "status = 'finished'") - finished_before;
  feeder.Stop();
  report("two submissions scoring", busy, failures.load(), seconds);
  std::int64_t two = 0;
  for (std::int64_t n : running_samples) two += n >= 2;
  std::printf("jobs scored during the window: %lld; two jobs running in %lld of %zu samples\n",
              static_cast<long long>(scored), static_cast<long long>(two), running_samples.size());
  (*server)->Stop();
  serving.join();
}

// Issue 16, item 6: the board while two submissions of its split score, val and test, for
// each server variant side by side in one run. The world has one val scan of 282 frames and
// four test scans (1,128 test frames, a test job's size in the issue); each board holds 100
// public entries with real summaries (test ones are public releases).
struct ScoringVariant {
  std::string name;
  bool legacy = false;  // ServerOptions::legacy_board_and_scoring
};

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

// The child process of one BoardWhileScoring run: a server with two scoring workers on
// `db`, its port on stdout, serving until the parent kills it (SIGKILL: stopping would wait
// for the jobs in progress, minutes of niced CPU on a loaded machine).
int ServeOne(const fs::path& world, const fs::path& hidden, const fs::path& db,
             const fs::path& store, bool legacy, const LatencyOptions& bench) {
  ScoringConfig scoring;
  scoring.data_root = world;
  scoring.hidden_gt_dir = hidden;
  scoring.quiet = true;
  Expected<Scorer> scorer = MakeEvaluationScorer(scoring);
  Check(scorer.ok(), "scorer");
  ServerOptions options;
  options.data_root = world;
  options.hidden_gt_dir = hidden;
  options.db_path = db;
  options.store_dir = store;
  options.port = 0;
  options.http_threads = bench.http_threads;
  options.keep_alive_max_count = bench.keep_alive_max_count;
  options.scoring_workers = 2;
  options.limits = {100000, 100000};
  options.legacy_board_and_scoring = legacy;
  options.score_threads = bench.score_threads;
  options.quiet = true;
  Expected<std::unique_ptr<LeaderboardServer>> server = LeaderboardServer::Start(options, *scorer);
  Check(server.ok(), "server: " + (server.ok() ? "" : server.message()));
  std::printf("port %d\n", (*server)->port());
  std::fflush(stdout);
  (*server)->Run();
  return 0;
}

// Starts this program with --serve-one; the child's pid and port.
std::pair<pid_t, int> SpawnServer(const std::vector<std::string>& args) {
  int out[2];
  Check(pipe(out) == 0, "pipe");
  const pid_t pid = fork();
  Check(pid >= 0, "fork");
  if (pid == 0) {
    dup2(out[1], STDOUT_FILENO);
    close(out[0]);
    close(out[1]);
    std::vector<char*> argv;
    std::string self = "/proc/self/exe";
    argv.push_back(self.data());
    std::vector<std::string> copy = args;
    for (std::string& arg : copy) argv.push_back(arg.data());
    argv.push_back(nullptr);
    execv("/proc/self/exe", argv.data());
    _exit(127);
  }
  close(out[1]);
  std::string text;
  char c = 0;
  while (read(out[0], &c, 1) == 1 && c != '\n') text += c;
  close(out[0]);
  Check(text.rfind("port ", 0) == 0, "the server child did not start: '" + text + "'");
  return {pid, std::atoi(text.c_str() + 5)};
}

// A prediction of `frames` near `truth` (pose records sorted like the frames).
std::string NoisyPrediction(const std::vector<PoseRecord>& truth, std::mt19937& random,
                            double sigma_m) {
  std::normal_distribution<double> noise(0, sigma_m);
  std::string text;
  for (const PoseRecord& record : truth) {
    const Eigen::Quaterniond& q = record.world_from_cam.rotation;
    const Eigen::Vector3d& t = record.world_from_cam.translation;
    char line[256];
    std::snprintf(line, sizeof(line), "%s %.9f %.9f %.9f %.9f %.6f %.6f %.6f\n",
                  record.frame.ToString().c_str(), q.w(), q.x(), q.y(), q.z(),
                  t.x() + noise(random), t.y() + noise(random), t.z() + noise(random));
    text += line;
  }
  return text;
}

void BoardWhileScoring(const fs::path& dir, const LatencyOptions& bench,
                       const std::vector<ScoringVariant>& variants) {
  std::printf(
      "== GET /api/v1/leaderboard?split=S while two S submissions score, %d keep-alive "
      "connections, %.0f s windows ==\n",
      bench.connections, bench.seconds);
  SynthOptions synth;
  synth.root = bench.world.empty() ? dir / "world" : bench.world;
  synth.scenes = 1;
  synth.rescans = 5;
  synth.frames = 282;
  synth.quiet = true;
  SynthSummary summary;
  if (fs::exists(synth.root / "synth.json")) {
    summary.hidden_gt_dir = SynthHiddenGtDir(synth);
  } else {
    const auto synth_start = Clock::now();
    Expected<SynthSummary> made = GenerateSynthDataset(synth);
    Check(made.ok(), "synth: " + (made.ok() ? "" : made.message()));
    summary = *made;
    std::printf("synthetic world: %zu frames in %.1f s\n", made->frames,
                Ms(Clock::now() - synth_start) / 1000);
  }
  Expected<Dataset> dataset = Dataset::Open(synth.root);
  Check(dataset.ok(), "dataset");
  std::map<std::string, std::vector<PoseRecord>> truth;
  truth["val"] = *LoadGroundTruth(*dataset, Split::kVal, std::nullopt);
  Expected<std::vector<PoseRecord>> test_truth =
      LoadGroundTruth(*dataset, Split::kTest, summary.hidden_gt_dir / "test_gt.txt");
  Check(test_truth.ok(), "test ground truth");
  truth["test"] = std::move(*test_truth);
  std::printf("val jobs: %zu frames, test jobs: %zu frames\n", truth["val"].size(),
              truth["test"].size());
  ScoringConfig scoring;
  scoring.data_root = synth.root;
  scoring.hidden_gt_dir = summary.hidden_gt_dir;
  scoring.quiet = true;
  Expected<Scorer> scorer = MakeEvaluationScorer(scoring);
  Check(scorer.ok(), "scorer");

  // 100 public entries on each board (10 users x 10 methods) with the summary of a real job.
  std::map<std::string, std::string> seed_file;
  std::map<std::string, JobResult> seed_result;
  std::mt19937 random(5);
  for (const std::string split : {"val", "test"}) {
    seed_file[split] = NoisyPrediction(truth[split], random, 0.03);
    ClaimedJob job;
    job.split = split;
    job.file_name = "pred.txt";
    const auto score_start = Clock::now();
    Expected<JobResult> result = Error{""};
    tbb::task_arena(bench.score_threads).execute([&] {
      result = (*scorer)(job, seed_file[split]);
    });
    Check(result.ok(), "scoring: " + (result.ok() ? "" : result.message()));
    std::printf("one %s job scores in %.0f ms alone; summary %zu bytes\n", split.c_str(),
                Ms(Clock::now() - score_start), result->summary_json.size());
    seed_result[split] = std::move(*result);
  }
  // Both boards of a new database; the users' tokens.
  const auto seed = [&](const std::string& db_location, const fs::path& store_dir) {
    Expected<sql::Database> db = OpenLeaderboardDatabase(db_location);
    Check(db.ok(), "db " + db_location + ": " + (db.ok() ? "" : db.message()));
    Expected<UploadStore> store = IsPostgresLocation(db_location)
                                      ? Expected<UploadStore>(UploadStore::InDatabase())
                                      : UploadStore::Open(store_dir);
    Check(store.ok(), "store");
    std::vector<std::string> tokens;
    for (int u = 0; u < 10; ++u)
      tokens.push_back(AddUser(*db, "user" + std::to_string(u), 0)->token);
    for (const std::string split : {"val", "test"}) {
      const std::string digest = *store->Put(seed_file[split], &*db);
      for (int u = 0; u < 10; ++u) {
        for (int m = 0; m < 10; ++m) {
          SeedScoredEntry(*db, u + 1, split, u, m, digest, seed_result[split]);
        }
      }
    }
    return tokens;
  };
  std::string why;
  testing::PostgresCluster* cluster = testing::PostgresCluster::Shared(why);
  std::vector<std::string> backends = {"SQLite"};
  if (cluster != nullptr) {
    backends.push_back("PostgreSQL");
  } else {
    std::printf("PostgreSQL skipped: %s\n", why.c_str());
  }
  struct Row {
    std::string backend, variant, split, load;
    Percentiles p;
    double seconds = 0;
    int failures = 0;
    std::int64_t scored = 0;
  };
  std::vector<Row> rows;
  int run = 0;
  for (const std::string split : {"val", "test"}) {
    for (const std::string& backend : backends) {
      for (const ScoringVariant& variant : variants) {
        const fs::path run_dir = dir / ("run" + std::to_string(run++));
        fs::create_directories(run_dir);
        const std::string db_path =
            backend == "PostgreSQL" ? cluster->NewDatabaseUri() : (run_dir / "lb.sqlite").string();
        const fs::path store_dir = run_dir / "store";
        const std::vector<std::string> tokens = seed(db_path, store_dir);
        const auto [child, port] =
            SpawnServer({"--serve-one", synth.root.string(), summary.hidden_gt_dir.string(),
                         db_path, store_dir.string(), variant.legacy ? "1" : "0", "--http-threads",
                         std::to_string(bench.http_threads), "--keep-alive-max",
                         std::to_string(bench.keep_alive_max_count), "--score-threads",
                         std::to_string(bench.score_threads)});
        {
          httplib::Client probe("127.0.0.1", port);
          for (int i = 0; i < 200 && !probe.Get("/healthz"); ++i) {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
          }
        }
        Feeder feeder(port, db_path, tokens, split, [&, split](std::mt19937& feed_random) {
          return NoisyPrediction(truth[split], feed_random, 0.05);
        });
        while (CountStatus(db_path, "status = 'running'") < 2) {
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        Row row;
        row.backend = backend;
        row.variant = variant.name;
        row.split = split;
        row.load = LoadAverage();
        row.seconds = bench.seconds;
        const std::int64_t finished_before = CountStatus(db_path, "status = 'finished'");
        std::atomic<int> failures{0};
        const std::vector<double> latencies = ReadLoad(port, "/api/v1/leaderboard?split=" + split,
                                                       bench.connections, bench.seconds, &failures);
        row.scored = CountStatus(db_path, "status = 'finished'") - finished_before;
        row.p = Summarise(latencies);
        row.failures = failures.load();
        feeder.Stop();
        kill(child, SIGKILL);
        waitpid(child, nullptr, 0);
        std::printf(
            "%-10s %-8s %-5s load %s: %zu requests, p50 %.2f p90 %.2f p99 %.2f max %.1f ms, "
            "%lld scored, %d failed\n",
            backend.c_str(), row.variant.c_str(), split.c_str(), row.load.c_str(), row.p.n,
            row.p.p50, row.p.p90, row.p.p99, row.p.max, static_cast<long long>(row.scored),
            row.failures);
        std::fflush(stdout);
        rows.push_back(row);
      }
    }
  }
  std::printf(
      "\n| board | backend | variant | load average (1/5/15 min) | requests/s | p50 | p90 | p99 | "
      "max | jobs scored in the window | failed |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& row : rows) {
    std::printf(
        "| %s | %s | %s | %s | %.0f | %.2f ms | %.2f ms | %.2f ms | %.1f ms | %lld | %d |\n",
        row.split.c_str(), row.backend.c_str(), row.variant.c_str(), row.load.c_str(),
        row.p.n / row.seconds, row.p.p50, row.p.p90, row.p.p99, row.p.max,
        static_cast<long long>(row.scored), row.failures);
  }
}

// A data root whose test split lists the official 54 test sequences with 165,744 frames in
// all (empty frame files: only the names matter for validation) and 10 frames per val scan,
// each with an identity pose.txt (the server loads the val ground truth at start).
void WriteOfficialFrameList(const fs::path& root) {
  const Benchmark& official = Benchmark::Official();
  const std::vector<SequenceId> test = official.Sequences(Split::kTest);
  auto touch = [](const fs::path& path) { std::ofstream(path).put('\0'); };
  for (const SequenceId sequence : official.Sequences(Split::kVal)) {
    const fs::path seq_dir = root / sequence.ToString().substr(0, 5) / sequence.ToString();
    fs::create_directories(seq_dir);
    for (int i = 0; i < 10; ++i) {
      const std::string stem = FrameId{sequence, i}.FileStem();
      touch(seq_dir / (stem + ".color.jpg"));
      const Status written = WritePoseMatrixFile(seq_dir / (stem + ".pose.txt"), Pose{});
      Check(written.ok(), "val pose: " + (written.ok() ? "" : written.message()));
    }
  }
  for (std::size_t s = 0; s < test.size(); ++s) {
    const fs::path seq_dir = root / test[s].ToString().substr(0, 5) / test[s].ToString();
    fs::create_directories(seq_dir);
    const int count = static_cast<int>(kTestFrames / test.size() + (s < kTestFrames % test.size()));
    for (int i = 0; i < count; ++i) {
      touch(seq_dir / FrameId{test[s], i}.FileStem().append(".color.jpg"));
    }
  }
}

std::string TestSplitFile(const std::vector<FrameId>& frames) {
  std::mt19937 random(7);
  std::normal_distribution<double> gauss(0, 1);
  std::string out = "# frame_id qw qx qy qz tx ty tz confidence\n";
  out.reserve(frames.size() * 110);
  for (const FrameId& frame : frames) {
    double q[4], norm = 0;
    for (double& v : q) {
      v = gauss(random);
      norm += v * v;
    }
    norm = std::sqrt(norm);
    char line[200];
    std::snprintf(line, sizeof line, "%s %.9f %.9f %.9f %.9f %.6f %.6f %.6f %.4f\n",
                  frame.ToString().c_str(), q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm,
                  gauss(random), gauss(random), gauss(random), std::abs(gauss(random)));
    out += line;
  }
  return out;
}

void UploadAndValidate(const fs::path& dir) {
  std::printf("== upload and validate a %d-line test file ==\n", kTestFrames);
  const fs::path root = dir / "official";
  const auto list_start = Clock::now();
  WriteOfficialFrameList(root);
  Expected<Dataset> dataset = Dataset::Open(root);
  Check(dataset.ok(), "official dataset: " + (dataset.ok() ? "" : dataset.message()));
  Expected<std::vector<FrameId>> frames = dataset->ListFrames(Split::kTest);
  Check(frames.ok() && frames->size() == kTestFrames, "test frame list");
  std::printf("frame list of %zu files written and listed in %.1f s\n", frames->size(),
              Ms(Clock::now() - list_start) / 1000);
  const std::string text = TestSplitFile(*frames);
  const std::string gz = Gzip(text);
  testing::WriteTextFile(dir / "official.hidden" / "test_gt.txt", text);  // never read here
  std::printf("file: %.1f MB plain, %.1f MB gzip\n", text.size() / 1e6, gz.size() / 1e6);

  // In-process: parse + validate, the part of the request that is CPU.
  std::vector<double> parse_ms, validate_ms;
  for (int i = 0; i < 5; ++i) {
    const auto t0 = Clock::now();
    const PoseFile parsed = ParsePoseFile(text, "pred.txt");
    const auto t1 = Clock::now();
    ValidationOptions validation;
    validation.benchmark = &dataset->benchmark();
    const ValidationReport report =
        ValidatePoseFile(parsed, Split::kTest, *frames, nullptr, validation);
    const auto t2 = Clock::now();
    Check(report.usable, "the generated file must be usable");
    parse_ms.push_back(Ms(t1 - t0));
    validate_ms.push_back(Ms(t2 - t1));
  }
  std::printf("in-process: parse p50 %.0f ms, validate against the split p50 %.0f ms\n",
              Summarise(parse_ms).p50, Summarise(validate_ms).p50);

  const fs::path db_path = dir / "upload.sqlite";
  std::string token;
  {
    Expected<sql::Database> db = OpenLeaderboardDatabase(db_path);
    token = AddUser(*db, "uploader", 0)->token;
  }
  ServerOptions options;
  options.data_root = root;
  options.hidden_gt_dir = dir / "official.hidden";
  options.db_path = db_path;
  options.store_dir = dir / "upload-store";
  options.port = 0;
  options.scoring_workers = 0;
  options.limits = {1000, 1000};
  options.quiet = true;
  const auto start = Clock::now();
  Expected<std::unique_ptr<LeaderboardServer>> server =
      LeaderboardServer::Start(options, [](const ClaimedJob&, const std::string&) {
        return Expected<JobResult>(Error{"not scored in this benchmark"});
      });
  Check(server.ok(), "server: " + (server.ok() ? "" : server.message()));
  std::printf("server start (lists the official frames): %.0f ms\n", Ms(Clock::now() - start));
  std::thread serving([&] { (*server)->Run(); });
  httplib::Client client("127.0.0.1", (*server)->port());
  client.set_tcp_nodelay(true);  // headers and body go out at once
  client.set_read_timeout(60, 0);
  client.set_write_timeout(60, 0);
  for (int i = 0; i < 100 && !client.Get("/healthz"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (const bool gzip : {false, true}) {
    std::vector<double> wall;
    for (int i = 0; i < 5; ++i) {
      const auto t0 = Clock::now();
      auto res = client.Post("/api/v1/submissions?method=Big&split=test",
                             {{"Authorization", "Bearer " + token}}, gzip ? gz : text,
                             gzip ? "application/gzip" : "text/plain");
      wall.push_back(Ms(Clock::now() - t0));
      Check(res && res->status == 202,
            "upload: " + (res ? std::to_string(res->status) + " " + res->body.substr(0, 300)
                              : httplib::to_string(res.error())));
    }
    const Percentiles p = Summarise(wall);
    std::printf("HTTP upload %-5s -> 202: p50 %.0f ms, max %.0f ms (5 uploads)\n",
                gzip ? "gzip" : "plain", p.p50, p.max);
  }
  (*server)->Stop();
  serving.join();
}

}  // namespace
}  // namespace rio10

int main(int argc, char** argv) {
  rio10::LatencyOptions latency;
  if (argc >= 7 && std::string(argv[1]) == "--serve-one") {
    for (int i = 7; i + 1 < argc; i += 2) {
      if (std::string(argv[i]) == "--http-threads") latency.http_threads = std::atoi(argv[i + 1]);
      if (std::string(argv[i]) == "--keep-alive-max")
        latency.keep_alive_max_count = std::atoi(argv[i + 1]);
      if (std::string(argv[i]) == "--score-threads") latency.score_threads = std::atoi(argv[i + 1]);
    }
    return rio10::ServeOne(argv[2], argv[3], argv[4], argv[5], std::string(argv[6]) == "1",
                           latency);
  }
  bool upload = true, board = true, scoring = true;
  for (int i = 1; i < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      std::fputs(rio10::kUsage, stdout);
      return 0;
    }
    const bool known = flag == "--connections" || flag == "--seconds" || flag == "--http-threads" ||
                       flag == "--keep-alive-max" || flag == "--world" ||
                       flag == "--score-threads" || flag == "--only";
    if (!known || i + 1 >= argc) {
      std::fprintf(stderr, "server_bench: %s %s\n%s", flag.c_str(),
                   known ? "needs a value" : "is not an option", rio10::kUsage);
      return 2;
    }
    const std::string value = argv[i + 1];
    if (flag == "--connections") latency.connections = std::atoi(value.c_str());
    if (flag == "--seconds") latency.seconds = std::atof(value.c_str());
    if (flag == "--http-threads") latency.http_threads = std::atoi(value.c_str());
    if (flag == "--keep-alive-max") latency.keep_alive_max_count = std::atoi(value.c_str());
    if (flag == "--world") latency.world = value;
    if (flag == "--score-threads") latency.score_threads = std::atoi(value.c_str());
    if (flag == "--only") {
      if (value != "upload" && value != "leaderboard" && value != "scoring") {
        std::fprintf(stderr, "server_bench: --only %s: expected upload, leaderboard or scoring\n",
                     value.c_str());
        return 2;
      }
      upload = value == "upload";
      board = value == "leaderboard";
      scoring = value == "scoring";
    }
  }
  std::printf("server_bench: %u hardware threads\n", std::thread::hardware_concurrency());
  if (upload) {
    rio10::testing::TempDir dir("rio10-server-bench");
    rio10::UploadAndValidate(dir.path());
  }
  if (board) {
    rio10::testing::TempDir dir("rio10-server-bench");
    rio10::LeaderboardLatency(dir.path(), latency);
  }
  if (scoring) {
    rio10::testing::TempDir dir("rio10-server-bench");
    rio10::BoardWhileScoring(dir.path(), latency, {{"before", true}, {"after", false}});
  }
  return 0;
}
