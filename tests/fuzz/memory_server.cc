#include "tests/fuzz/memory_server.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <thread>
#include <utility>

#include "eval/dataset/ground_truth.h"
#include "server/accounts.h"
#include "server/leaderboard_query.h"
#include "server/routes.h"
#include "server/scoring.h"
#include "server/server_state.h"
#include "server/unix_time.h"
#include "server/worker_pool.h"
#include "submissions/leaderboard_db.h"
#include "tests/fuzz/fuzz_support.h"
#include "tests/testing/test_world.h"

#include "server/http.h"

namespace rio10::fuzz {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void SetUpFailed(const std::string& what) {
  std::fprintf(stderr, "server_request: set-up failed: %s\n", what.c_str());
  std::abort();
}

template <typename T>
T Must(Expected<T> value, const char* what) {
  if (!value.ok()) SetUpFailed(std::string(what) + ": " + value.message());
  return std::move(*value);
}

// httplib::Server with its one-request step (protected: the connection loop of listen() calls
// it) made callable on any Stream.
class InMemoryHttp : public httplib::Server {
 public:
  bool ServeOne(httplib::Stream& stream, bool last, bool& closed) {
    return process_request(stream, last, closed, nullptr);
  }
};

// A client connection: the server reads the input and writes into `written`.
class BufferConnection : public httplib::Stream {
 public:
  explicit BufferConnection(std::string_view input) : input_(input) {}
  bool is_readable() const override { return true; }
  bool is_writable() const override { return true; }
  ssize_t read(char* ptr, size_t size) override {
    const std::size_t n = std::min(size, input_.size() - read_bytes_);
    std::memcpy(ptr, input_.data() + read_bytes_, n);
    read_bytes_ += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(const char* ptr, size_t size) override {
    written_.append(ptr, size);
    return static_cast<ssize_t>(size);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 40000;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 8010;
  }
  socket_t socket() const override { return INVALID_SOCKET; }
  bool exhausted() const { return read_bytes_ == input_.size(); }
  std::string TakeWritten() { return std::exchange(written_, {}); }

 private:
  std::string_view input_;
  std::size_t read_bytes_ = 0;
  std::string written_;
};

// The bytes written for one request, split into interim 1xx answers and the final answer.
Answer SplitAnswer(std::string written) {
  constexpr std::string_view kPrefix = "HTTP/1.1 ";
  Answer answer;
  std::size_t at = 0;
  for (;;) {
    const std::string_view rest = std::string_view(written).substr(at);
    if (rest.substr(0, kPrefix.size()) != kPrefix || rest.size() < kPrefix.size() + 3) break;
    answer.status = std::atoi(std::string(rest.substr(kPrefix.size(), 3)).c_str());
    const std::size_t end = rest.find("\r\n\r\n");
    if (answer.status >= 200 || end == std::string_view::npos) break;
    at += end + 4;
    answer.status = 0;
  }
  answer.interim = written.substr(0, at);
  answer.bytes = written.substr(at);
  return answer;
}

struct Fixture {
  ServerState state;
  InMemoryHttp http;
  Secrets secrets;
  fs::path pristine_db;  // the database after the set-up
};

// Every connection starts from the state after the set-up (the database, the login limiter,
// the board cache), so an input's answers do not depend on the inputs run before it.
void Reset(Fixture& fixture) {
  ServerState& state = fixture.state;
  const fs::path& db = state.options.db_path;
  state.db_pool.reset();  // closes its connections
  for (const char* suffix : {"-wal", "-shm"}) fs::remove(db.string() + suffix);
  fs::copy_file(fixture.pristine_db, db, fs::copy_options::overwrite_existing);
  state.db_pool = std::make_unique<DbPool>(db);
  state.login_limiter = std::make_unique<LoginLimiter>(state.options.login);
  state.board_cache.Invalidate();
}

std::vector<Answer> Serve(InMemoryHttp& http, std::string_view connection, int max_requests) {
  BufferConnection client(connection);
  std::vector<Answer> answers;
  // As httplib's connection loop: the last allowed request gets `Connection: close`.
  for (int i = 0; i < max_requests && !client.exhausted(); ++i) {
    bool closed = false;
    const bool kept = http.ServeOne(client, i + 1 == max_requests, closed);
    Answer answer = SplitAnswer(client.TakeWritten());
    if (!answer.bytes.empty() || !answer.interim.empty()) answers.push_back(std::move(answer));
    if (!kept || closed) break;
  }
  return answers;
}

// A raw-body upload (fields in the query string) that must be accepted.
void Upload(Fixture& fixture, const std::string& token, const std::string& query,
            const std::string& poses) {
  const std::string request =
      "POST /api/v1/submissions?" + query + " HTTP/1.1\r\nAuthorization: Bearer " + token +
      "\r\nContent-Type: text/plain\r\nContent-Length: " + std::to_string(poses.size()) +
      "\r\n\r\n" + poses;
  const std::vector<Answer> answers = Serve(fixture.http, request, 1);
  if (answers.size() != 1 || answers[0].status != 202) {
    SetUpFailed("upload " + query + ": " + (answers.empty() ? "no answer" : answers[0].bytes));
  }
}

// Scores every queued submission with the real scorer, then stops the workers: the fuzzed
// requests then run on one thread, and their uploads stay queued.
void ScoreQueued(const Fixture& fixture) {
  const ServerOptions& options = fixture.state.options;
  ScoringConfig scoring;
  scoring.data_root = options.data_root;
  scoring.hidden_gt_dir = options.hidden_gt_dir;
  scoring.quiet = true;
  WorkerPoolOptions pool;
  pool.db_path = options.db_path;
  pool.store_dir = options.store_dir;
  pool.poll_interval_ms = 10;
  pool.role = "fuzz";
  pool.quiet = true;
  std::unique_ptr<WorkerPool> workers =
      Must(WorkerPool::Start(pool, Must(MakeEvaluationScorer(scoring), "scorer")), "workers");
  sql::Database db = Must(OpenLeaderboardDatabase(options.db_path), "database");
  for (int waited_ms = 0;; waited_ms += 10) {
    const auto counts = Must(CountSubmissionsByStatus(db), "submission counts");
    const bool done = std::all_of(counts.begin(), counts.end(), [](const auto& count) {
      return count.first == "finished" || count.second == 0;
    });
    if (done) break;
    if (waited_ms > 120000) SetUpFailed("the seed submissions were not scored in 120 s");
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  workers->Stop();
}

void WritePages(const fs::path& web) {
  for (const char* page : {"leaderboard", "method", "upload", "mine", "login"}) {
    testing::WriteTextFile(web / "pages" / (std::string(page) + ".html"),
                           "<!doctype html><title>" + std::string(page) + "</title>");
  }
  testing::WriteTextFile(web / "app.js", "console.log('app');\n");
  testing::WriteTextFile(web / "app.css", "body { margin: 0 }\n");
}

void SetUp(Fixture& fixture) {
  const fs::path root = ScratchDir() / "server";
  const testing::TestWorld world = testing::WriteTestWorld(root);
  WritePages(root / "web");
  ServerState& state = fixture.state;
  ServerOptions& options = state.options;
  options.data_root = world.data;
  options.hidden_gt_dir = world.hidden;
  options.db_path = root / "lb.sqlite";
  options.store_dir = root / "store";
  options.web_dir = root / "web";
  options.scoring_workers = 0;
  // The board built on the request path, with no refresher thread: Reset swaps the database
  // pool between inputs (a refresher could use it meanwhile) and an input's answers must not
  // depend on a thread's timing.
  options.legacy_board_and_scoring = true;
  options.quiet = true;
  // Smaller than `rio10 serve`'s 64 and 256 MiB, so oversized bodies stay quick to fuzz.
  options.max_upload_bytes = std::size_t{1} << 20;
  options.max_decompressed_bytes = std::size_t{4} << 20;
  {
    sql::Database db = Must(OpenLeaderboardDatabase(options.db_path), "database");
    const NewToken ann = Must(AddUser(db, "ann", 0), "user ann");
    fixture.secrets.ann_token = ann.token;
    fixture.secrets.ben_token = Must(AddUser(db, "ben", 0), "user ben").token;
    (void)Must(SetPassword(db, "ann", "correct horse"), "password");
    const Session session =
        Must(CreateSession(db, ann.user, NowSeconds(), options.session_lifetime_s), "session");
    fixture.secrets.session_cookie = session.cookie_value;
    fixture.secrets.session_csrf = session.csrf_token;
  }
  state.db_pool = std::make_unique<DbPool>(options.db_path);
  state.store.emplace(Must(UploadStore::Open(options.store_dir), "store"));
  state.dataset.emplace(Must(Dataset::Open(options.data_root), "dataset"));
  state.val_frames = Must(state.dataset->ListFrames(Split::kVal), "val frames");
  state.test_frames = Must(state.dataset->ListFrames(Split::kTest), "test frames");
  state.val_ground_truth =
      Must(LoadGroundTruth(*state.dataset, Split::kVal, std::nullopt), "val ground truth");
  state.login_limiter = std::make_unique<LoginLimiter>(options.login);
  fixture.http.set_payload_max_length(options.max_upload_bytes);
  AddRoutes(fixture.http, state);

  Upload(fixture, fixture.secrets.ann_token, "split=val&method=ann-val&public=1",
         testing::ValPrediction(world, 0.01));
  Upload(fixture, fixture.secrets.ann_token, "split=test&method=ann-test&public=0",
         testing::TestPrediction(world));
  Upload(fixture, fixture.secrets.ben_token, "split=val&method=ben-val",
         testing::ValPrediction(world, 0.2));
  ScoreQueued(fixture);
  state.db_pool.reset();  // the last connection closed: the WAL is checkpointed and removed
  fixture.pristine_db = root / "pristine.sqlite";
  fs::copy_file(options.db_path, fixture.pristine_db);
}

Fixture& TheFixture() {
  (void)ScratchDir();  // first, so it is removed after the fixture is destroyed
  static Fixture fixture;
  static const bool ready = (SetUp(fixture), true);
  (void)ready;
  return fixture;
}

}  // namespace

std::vector<Answer> ServeConnection(std::string_view connection, int max_requests) {
  Fixture& fixture = TheFixture();
  Reset(fixture);
  return Serve(fixture.http, connection, max_requests);
}

const Secrets& FixtureSecrets() { return TheFixture().secrets; }

std::string ExpandSecrets(std::string_view text, const Secrets& secrets) {
  const std::pair<std::string_view, const std::string*> placeholders[] = {
      {"@ANN_TOKEN@", &secrets.ann_token},
      {"@BEN_TOKEN@", &secrets.ben_token},
      {"@SESSION@", &secrets.session_cookie},
      {"@CSRF@", &secrets.session_csrf}};
  std::string out(text);
  for (const auto& [placeholder, secret] : placeholders) {
    for (std::size_t at = out.find(placeholder); at != std::string::npos;
         at = out.find(placeholder, at + secret->size())) {
      out.replace(at, placeholder.size(), *secret);
    }
  }
  return out;
}

}  // namespace rio10::fuzz
