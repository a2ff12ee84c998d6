// The resource bounds of POST /api/v1/submissions over a real socket on 127.0.0.1: one gzip
// layer, lines bounded by the split, one upload per user at a time, and the upload stored
// compressed (and read back by the worker, also from stores written uncompressed). On an SQLite
// file (uploads in the store folder) and a fresh PostgreSQL database (uploads in its table).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "eval/formats/pose_file.h"
#include "metrics/base/gzip.h"
#include "server/accounts.h"
#include "server/leaderboard_server.h"
#include "submissions/crypto.h"
#include "submissions/leaderboard_db.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_world.h"

#include "server/http.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// Scores a file by its first line `# score X` (e_a = X): proves which text the worker read.
Expected<JobResult> ScoreLine(const ClaimedJob& job, const std::string& contents) {
  double score = 0;
  if (std::sscanf(contents.c_str(), "# score %lf", &score) != 1) {
    return Error{"no '# score' line in " + job.file_name};
  }
  JobResult result;
  result.summary_json = Json{{"metrics", {{"e_a_0.05m_5deg", score}}}}.dump();
  result.summary_text = "table\n";
  return result;
}

// Holds the first upload of one user inside its slot until released (the "validating" upload).
class UploadGate {
 public:
  void HoldFirstUploadOf(std::int64_t user_id) {
    std::lock_guard<std::mutex> lock(mutex_);
    held_user_ = user_id;
  }
  void OnUpload(std::int64_t user_id) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (user_id != held_user_ || entered_) return;
    entered_ = true;
    changed_.notify_all();
    changed_.wait(lock, [&] { return released_; });
  }
  bool WaitEntered() {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, std::chrono::seconds(60), [&] { return entered_; });
  }
  void Release() {
    std::lock_guard<std::mutex> lock(mutex_);
    released_ = true;
    changed_.notify_all();
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::int64_t held_user_ = -1;
  bool entered_ = false;
  bool released_ = false;
};

class UploadRouteTest : public testing::BackendTest {
 protected:
  void SetUp() override {
    BackendTest::SetUp();
    if (IsSkipped()) return;
    world_ = testing::WriteTestWorld(dir_.path());
    options_.data_root = world_.data;
    options_.hidden_gt_dir = world_.hidden;
    options_.db_path = database_;
    options_.store_dir = dir_ / "store";
    options_.port = 0;
    options_.http_threads = 8;
    options_.scoring_workers = 0;
    options_.limits = {3, 10};
    options_.max_upload_bytes = 1u << 20;
    options_.max_decompressed_bytes = 4u << 20;
    options_.quiet = true;
    options_.debug_upload_hook = [this](std::int64_t user_id) { gate_.OnUpload(user_id); };
    Expected<sql::Database> db = OpenLeaderboardDatabase(options_.db_path);
    ASSERT_TRUE(db.ok()) << db.message();
    Expected<NewToken> ann = AddUser(*db, "ann", 0);
    Expected<NewToken> ben = AddUser(*db, "ben", 0);
    ASSERT_TRUE(ann.ok() && ben.ok());
    ann_ = *ann;
    ben_ = *ben;
  }
  void StartServer() {
    Expected<std::unique_ptr<LeaderboardServer>> server =
        LeaderboardServer::Start(options_, ScoreLine);
    ASSERT_TRUE(server.ok()) << server.message();
    server_ = std::move(*server);
    thread_ = std::thread([this] { server_->Run(); });
    client_ = Client();
    for (int i = 0; i < 100 && !client_->Get("/healthz"); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  void TearDown() override {
    gate_.Release();
    if (server_) server_->Stop();
    if (thread_.joinable()) thread_.join();
  }
  std::unique_ptr<httplib::Client> Client() const {
    auto client = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
    client->set_read_timeout(60, 0);
    return client;
  }
  static httplib::Result Upload(httplib::Client& client, const NewToken& user,
                                const std::string& file, const std::string& split = "val") {
    const httplib::MultipartFormDataItems items = {{"file", file, "pred.txt", "text/plain"},
                                                   {"method", "M", "", ""},
                                                   {"split", split, "", ""}};
    return client.Post("/api/v1/submissions", {{"Authorization", "Bearer " + user.token}}, items);
  }
  std::string ValFile(double score) const {
    return "# score " + std::to_string(score) + "\n" + testing::ValPrediction(world_, 0.0);
  }
  static Json ErrorOf(const httplib::Result& res, int status, const std::string& code) {
    EXPECT_TRUE(res) << "no answer";
    if (!res) return {};
    EXPECT_EQ(res->status, status) << res->body;
    EXPECT_EQ(res->get_header_value("Content-Type"), "application/json");
    Json body = Json::parse(res->body, nullptr, false);
    EXPECT_EQ(body["error"]["code"], code) << res->body;
    return body;
  }
  Json WaitFinished(std::int64_t id, const NewToken& user) const {
    Json body;
    for (int i = 0; i < 400; ++i) {
      auto res = client_->Get("/api/v1/submissions/" + std::to_string(id),
                              {{"Authorization", "Bearer " + user.token}});
      if (res && res->status == 200) {
        body = Json::parse(res->body);
        if (body["status"] == "finished" || body["status"] == "failed") return body;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return body;
  }
  bool OnPostgres() const { return GetParam() == testing::DbBackend::kPostgres; }
  // The stored uploads: files of the store folder, or rows of PostgreSQL's uploads table.
  std::size_t StoredObjects() const {
    if (OnPostgres()) {
      Expected<sql::Database> db = OpenLeaderboardDatabase(options_.db_path);
      EXPECT_TRUE(db.ok()) << db.message();
      if (!db.ok()) return 0;
      Expected<std::int64_t> rows = sql::QueryInt64(*db, "SELECT COUNT(*) FROM uploads");
      EXPECT_TRUE(rows.ok()) << rows.message();
      return rows.ok() ? static_cast<std::size_t>(*rows) : 0;
    }
    std::size_t files = 0;
    for (const auto& entry : fs::recursive_directory_iterator(dir_ / "store" / "objects")) {
      files += entry.is_regular_file() ? 1 : 0;
    }
    return files;
  }
  // The bytes stored for the text of that digest (a file, or the row's gzip_bytes).
  std::string StoredBytes(const std::string& sha256_hex) const {
    if (!OnPostgres()) {
      return testing::ReadTextFile(dir_ / "store" / "objects" / sha256_hex.substr(0, 2) /
                                   sha256_hex);
    }
    Expected<sql::Database> db = OpenLeaderboardDatabase(options_.db_path);
    EXPECT_TRUE(db.ok()) << db.message();
    if (!db.ok()) return {};
    sql::Query select(db->Prepare("SELECT gzip_bytes FROM uploads WHERE content_sha256 = ?1"));
    select.Bind(1, sha256_hex);
    Expected<bool> row = select.Step();
    EXPECT_TRUE(row.ok() && *row) << sha256_hex;
    return row.ok() && *row ? select.GetString(0) : std::string();
  }

  testing::TestWorld world_;
  ServerOptions options_;
  UploadGate gate_;
  NewToken ann_, ben_;
  std::unique_ptr<LeaderboardServer> server_;
  std::thread thread_;
  std::unique_ptr<httplib::Client> client_;
};

// Replays the findings: a 4 KB gzip of a gzip (600 MiB of text behind the cap) was accepted,
// and a gzip of newlines reserved 28 GB (500 bad_alloc). Both are 4xx JSON answers now.
TEST_P(UploadRouteTest, NestedGzipIs422AndFarMoreLinesThanTheSplitIs413) {
  StartServer();
  const std::string inner = ValFile(0.5) + std::string(32u << 20, '\n');
  const std::string nested = Gzip(Gzip(inner, 9), 9);
  ASSERT_LT(nested.size(), 4096u);
  Json body = ErrorOf(Upload(*client_, ann_, nested), 422, "bad_gzip");
  EXPECT_THAT(body["error"]["message"].get<std::string>(),
              StartsWith("pred.txt: a gzip file inside a gzip file"));

  const std::size_t frames = world_.val_frames.size() + world_.test_frames.size();
  const std::string newlines = Gzip(std::string(4u << 20, '\n'), 9);
  auto res = Upload(*client_, ann_, newlines);
  body = ErrorOf(res, 413, "too_many_lines");
  EXPECT_THAT(body["error"]["message"].get<std::string>(),
              StartsWith("pred.txt has 4194304 lines, more than the " +
                         std::to_string(MaxPoseFileLines(frames)) + " allowed for " +
                         std::to_string(frames) + " frames"));

  std::string unique = ValFile(0.5);
  for (std::size_t i = 0; i < MaxPoseFileLines(frames); ++i) {
    unique += FrameId{SequenceId{2, 2}, static_cast<int>(i)}.ToString() + " 1 0 0 0 0 0 0\n";
  }
  ErrorOf(Upload(*client_, ann_, Gzip(unique)), 413, "too_many_lines");
  EXPECT_EQ(StoredObjects(), 0u);
}

// The stored object is the text compressed (it was the decompressed text), and the worker
// scores it; an object of an older store (plain text) still scores.
TEST_P(UploadRouteTest, TheUploadIsStoredCompressedAndScored) {
  const std::string old_text = ValFile(0.25);
  {
    Expected<sql::Database> db = OpenLeaderboardDatabase(options_.db_path);
    ASSERT_TRUE(db.ok());
    if (OnPostgres()) {  // the plain text in the uploads row: the same decoding path
      sql::Query insert(db->Prepare(
          "INSERT INTO uploads (content_sha256, gzip_bytes, created_at) VALUES (?1, ?2, 0)"));
      insert.Bind(1, Sha256Hex(old_text)).BindBlob(2, old_text);
      ASSERT_TRUE(insert.Run().ok());
    } else {
      testing::WriteTextFile(
          dir_ / "store" / "objects" / Sha256Hex(old_text).substr(0, 2) / Sha256Hex(old_text),
          old_text);
    }
    NewSubmission old;
    old.user_id = ben_.user.id;
    old.split = "val";
    old.method = "Old";
    old.content_sha256 = Sha256Hex(old_text);
    old.file_name = "old.txt";
    old.validation_json = "{}";
    ASSERT_TRUE(EnqueueSubmission(*db, old, 0, options_.limits).ok());
  }
  options_.scoring_workers = 1;
  StartServer();
  std::string text = ValFile(0.75);
  for (int i = 0; i < 200; ++i) text += "# a comment line that compresses well\n";
  auto res = Upload(*client_, ann_, text);
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 202) << res->body;
  const std::string on_disk = StoredBytes(Sha256Hex(text));
  EXPECT_TRUE(IsGzip(on_disk));
  EXPECT_LT(on_disk.size(), text.size() / 2);
  const Json done = WaitFinished(Json::parse(res->body)["id"], ann_);
  ASSERT_EQ(done["status"], "finished") << done.dump();
  EXPECT_DOUBLE_EQ(done["metrics"]["e_a_0.05m_5deg"].get<double>(), 0.75);
  const Json old = WaitFinished(1, ben_);
  ASSERT_EQ(old["status"], "finished") << old.dump();
  EXPECT_DOUBLE_EQ(old["metrics"]["e_a_0.05m_5deg"].get<double>(), 0.25);
}

// Replays "four 18 MB uploads at once take 5.9 GB": while one upload of ann is validating
// (held in the test hook), her second one is refused at once with 429 and Retry-After; ben's
// upload is validated and accepted meanwhile; once the first is answered ann may upload again.
TEST_P(UploadRouteTest, OneUploadPerUserAtATimeOtherUsersInParallel) {
  StartServer();
  gate_.HoldFirstUploadOf(ann_.user.id);
  int first_status = 0;
  std::string first_body;
  std::thread holder([&] {
    const httplib::Result first = Upload(*Client(), ann_, ValFile(0.1));
    if (first) {
      first_status = first->status;
      first_body = first->body;
    }
  });
  ASSERT_TRUE(gate_.WaitEntered());

  auto res = Upload(*client_, ann_, ValFile(0.2));
  const Json body = ErrorOf(res, 429, "upload_in_progress");
  EXPECT_EQ(res->get_header_value("Retry-After"), "5");
  EXPECT_EQ(body["retry_after_s"], 5);
  EXPECT_THAT(body["error"]["message"].get<std::string>(), HasSubstr("one upload at a time"));

  auto other = Upload(*Client(), ben_, ValFile(0.3));
  ASSERT_TRUE(other);
  EXPECT_EQ(other->status, 202) << other->body;

  gate_.Release();
  holder.join();
  EXPECT_EQ(first_status, 202) << first_body;
  auto again = Upload(*Client(), ann_, ValFile(0.4));
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 202) << again->body;
}

}  // namespace
}  // namespace rio10

namespace rio10 {
namespace {

// `convention` (issue 12, item 2) as a multipart field and as a query parameter of a raw body:
// stored and returned by GET; an unknown name is 400 bad_field naming the accepted ones.
TEST_P(UploadRouteTest, TheConventionFieldIsStoredAndAnUnknownOneIs400) {
  StartServer();
  auto Get = [&](std::int64_t id, const NewToken& user) {
    auto res = client_->Get("/api/v1/submissions/" + std::to_string(id),
                            {{"Authorization", "Bearer " + user.token}});
    EXPECT_TRUE(res && res->status == 200);
    return res ? Json::parse(res->body, nullptr, false) : Json();
  };
  const httplib::Headers auth = {{"Authorization", "Bearer " + ann_.token}};
  const httplib::MultipartFormDataItems items = {{"file", ValFile(0.5), "pred.txt", "text/plain"},
                                                 {"method", "M", "", ""},
                                                 {"convention", "world-to-camera", "", ""}};
  auto multipart = client_->Post("/api/v1/submissions", auth, items);
  ASSERT_TRUE(multipart);
  ASSERT_EQ(multipart->status, 202) << multipart->body;
  const Json stored = Get(Json::parse(multipart->body)["id"].get<std::int64_t>(), ann_);
  EXPECT_EQ(stored["convention"], "world-to-camera") << stored.dump();

  auto raw = client_->Post("/api/v1/submissions?method=M&convention=kapture", auth,
                           "# score 0.5\n0, seq01_02, 1, 0, 0, 0, 0, 0, 0\n", "text/plain");
  ASSERT_TRUE(raw);
  ASSERT_EQ(raw->status, 202) << raw->body;
  const Json kapture = Get(Json::parse(raw->body)["id"].get<std::int64_t>(), ann_);
  EXPECT_EQ(kapture["convention"], "kapture") << kapture.dump();

  auto plain = Upload(*client_, ann_, ValFile(0.5));
  ASSERT_TRUE(plain);
  ASSERT_EQ(plain->status, 202) << plain->body;
  const Json fallback = Get(Json::parse(plain->body)["id"].get<std::int64_t>(), ann_);
  EXPECT_EQ(fallback["convention"], "camera-to-world") << fallback.dump();

  const std::size_t objects = StoredObjects();
  const Json bad = ErrorOf(client_->Post("/api/v1/submissions?method=M&convention=cam2world", auth,
                                         ValFile(0.5), "text/plain"),
                           400, "bad_field");
  EXPECT_EQ(bad["error"]["message"],
            "`convention` must be camera-to-world, world-to-camera or kapture, not 'cam2world'");
  EXPECT_EQ(StoredObjects(), objects);
}

// Issue 16: the database refuses the submission's insert after the upload was validated and
// its bytes compressed (a trigger injects the failure): 503, and no stored bytes are left.
TEST_P(UploadRouteTest, AnUploadWhoseInsertFailsLeavesNoStoredBytes) {
  {
    Expected<sql::Database> db = OpenLeaderboardDatabase(options_.db_path);
    ASSERT_TRUE(db.ok()) << db.message();
    const Status trigger = db->Exec(
        OnPostgres() ? "CREATE FUNCTION refuse_insert() RETURNS trigger LANGUAGE plpgsql AS "
                       "$$ BEGIN RAISE EXCEPTION 'injected failure'; END $$; "
                       "CREATE TRIGGER refuse BEFORE INSERT ON submissions FOR EACH ROW "
                       "EXECUTE FUNCTION refuse_insert()"
                     : "CREATE TRIGGER refuse BEFORE INSERT ON submissions "
                       "BEGIN SELECT RAISE(ABORT, 'injected failure'); END");
    ASSERT_TRUE(trigger.ok()) << trigger.message();
  }
  StartServer();
  const Json body = ErrorOf(Upload(*client_, ann_, ValFile(0.5)), 503, "database_unavailable");
  EXPECT_THAT(body["error"]["message"].get<std::string>(), HasSubstr("injected failure"));
  EXPECT_EQ(StoredObjects(), 0u);
}

// Issue 16: stored uploads that no submission references (a file written before an upload was
// interrupted; with PostgreSQL a row stored by an older version before a refused insert) are
// removed when the server starts, once 15 minutes old; young and referenced ones stay.
TEST_P(UploadRouteTest, TheStartRemovesOldUploadsNoSubmissionReferences) {
  const std::string old_text = ValFile(0.1);
  const std::string young_text = ValFile(0.2);
  const std::string used_text = ValFile(0.3);
  {
    Expected<sql::Database> db = OpenLeaderboardDatabase(options_.db_path);
    ASSERT_TRUE(db.ok()) << db.message();
    const std::int64_t now_s = std::time(nullptr);
    for (const auto& [text, age_s] :
         {std::pair{old_text, 16 * 60}, std::pair{young_text, 0}, std::pair{used_text, 3600}}) {
      const std::string digest = Sha256Hex(text);
      if (OnPostgres()) {
        sql::Query insert(db->Prepare(
            "INSERT INTO uploads (content_sha256, gzip_bytes, created_at) VALUES (?1, ?2, ?3)"));
        insert.Bind(1, digest).BindBlob(2, Gzip(text)).Bind(3, now_s - age_s);
        ASSERT_TRUE(insert.Run().ok());
      } else {
        const fs::path file = dir_ / "store" / "objects" / digest.substr(0, 2) / digest;
        testing::WriteTextFile(file, Gzip(text));
        fs::last_write_time(file, fs::file_time_type::clock::now() - std::chrono::seconds(age_s));
      }
    }
    NewSubmission used;
    used.user_id = ben_.user.id;
    used.split = "val";
    used.method = "Used";
    used.content_sha256 = Sha256Hex(used_text);
    used.file_name = "used.txt";
    used.validation_json = "{}";
    ASSERT_TRUE(EnqueueSubmission(*db, used, 0, options_.limits).ok());
  }
  ASSERT_EQ(StoredObjects(), 3u);
  StartServer();
  EXPECT_EQ(StoredObjects(), 2u);
  EXPECT_TRUE(IsGzip(StoredBytes(Sha256Hex(young_text))));
  EXPECT_TRUE(IsGzip(StoredBytes(Sha256Hex(used_text))));
}

RIO10_INSTANTIATE_BACKENDS(UploadRouteTest);

}  // namespace
}  // namespace rio10
