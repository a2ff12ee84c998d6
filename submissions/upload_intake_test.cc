// TakeUpload on real inputs without HTTP, on both database backends: a real SQLite file and
// store folder in a temp dir, or a real PostgreSQL database holding the uploads
// (tests/testing/postgres_cluster.h); the split frames of a tiny dataset on disk, real pose
// files (plain and gzip).
#include "submissions/upload_intake.h"
#include "metrics/base/gzip.h"

#include <gtest/gtest.h>

#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "eval/dataset/dataset.h"
#include "eval/dataset/ground_truth.h"
#include "submissions/crypto.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/leaderboard_fixture.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_world.h"

namespace rio10 {
namespace {

constexpr std::int64_t kNoon = 1'700'000'000 - 1'700'000'000 % 86400 + 43200;  // 12:00 UTC

class UploadIntakeTest : public testing::BackendTest {
 protected:
  void SetUp() override {
    BackendTest::SetUp();
    if (IsSkipped()) return;
    world_ = testing::WriteTestWorld(dir_.path());
    Expected<Dataset> dataset = Dataset::Open(world_.data);
    ASSERT_TRUE(dataset.ok()) << dataset.message();
    dataset_.emplace(std::move(*dataset));
    Expected<std::vector<FrameId>> val = dataset_->ListFrames(Split::kVal);
    Expected<std::vector<FrameId>> test = dataset_->ListFrames(Split::kTest);
    ASSERT_TRUE(val.ok() && test.ok());
    val_frames_ = *val;
    test_frames_ = *test;
    if (in_database()) {
      store_.emplace(UploadStore::InDatabase());
    } else {
      Expected<UploadStore> store = UploadStore::Open(dir_ / "store");
      ASSERT_TRUE(store.ok()) << store.message();
      store_.emplace(std::move(*store));
    }
    Expected<sql::Database> db = testing::OpenLeaderboardWithUsers(database_);
    ASSERT_TRUE(db.ok()) << db.message();
    db_.emplace(std::move(*db));
    context_.benchmark = &dataset_->benchmark();
    context_.val_frames = &val_frames_;
    context_.test_frames = &test_frames_;
    context_.val_ground_truth = &val_ground_truth_;
    context_.store = &*store_;
  }

  IntakeOutcome Take(std::optional<std::string> file,
                     std::map<std::string, std::string> fields = {{"method", "Mine"}},
                     std::int64_t user_id = 1) {
    UploadRequest request;
    request.user_id = user_id;
    request.file_name = "pred.txt";
    request.file = std::move(file);
    request.fields = std::move(fields);
    return TakeUpload(*db_, std::move(request), context_, kNoon);
  }

  std::int64_t Count(const std::string& sql) {
    sql::Query q(db_->Prepare(sql));
    EXPECT_TRUE(*q.Step());
    return q.GetInt64(0);
  }

  bool in_database() const { return GetParam() == testing::DbBackend::kPostgres; }

  // Test uploads of user 1, one thread and connection each, started together.
  std::vector<IntakeOutcome> TakeInParallel(const std::vector<std::string>& texts) {
    std::mutex mutex;
    std::condition_variable all_ready;
    std::size_t ready = 0;
    std::vector<IntakeOutcome> outcomes(texts.size());
    std::vector<std::thread> threads;
    for (std::size_t i = 0; i < texts.size(); ++i) {
      threads.emplace_back([&, i] {
        Expected<sql::Database> db = OpenLeaderboardDatabase(database_);
        {
          std::unique_lock<std::mutex> lock(mutex);
          ++ready;
          all_ready.notify_all();
          all_ready.wait(lock, [&] { return ready == texts.size(); });
        }
        if (!db.ok()) {
          outcomes[i].verdict = IntakeVerdict::kDatabaseUnavailable;
          outcomes[i].message = db.message();
          return;
        }
        UploadRequest request;
        request.user_id = 1;
        request.file_name = "pred.txt";
        request.file = texts[i];
        request.fields = {{"method", "Mine"}, {"split", "test"}};
        outcomes[i] = TakeUpload(*db, std::move(request), context_, kNoon);
      });
    }
    for (std::thread& thread : threads) thread.join();
    return outcomes;
  }

  // The stored objects: files of the store folder, or rows of the uploads table.
  std::size_t StoredObjects() {
    if (in_database()) return static_cast<std::size_t>(Count("SELECT COUNT(*) FROM uploads"));
    std::size_t files = 0;
    for (const auto& entry :
         std::filesystem::recursive_directory_iterator(store_->root() / "objects")) {
      files += entry.is_regular_file() ? 1 : 0;
    }
    return files;
  }

  bool Stored(const std::string& sha256_hex) {
    if (!in_database()) return store_->Contains(sha256_hex);
    return Count("SELECT COUNT(*) FROM uploads WHERE content_sha256 = '" + sha256_hex + "'") == 1;
  }

  // The bytes as stored: the object's file, or its uploads row.
  std::string StoredBytes(const std::string& sha256_hex) {
    if (!in_database()) return testing::ReadTextFile(store_->PathOf(sha256_hex));
    sql::Query q(db_->Prepare("SELECT gzip_bytes FROM uploads WHERE content_sha256 = ?1"));
    q.Bind(1, sha256_hex);
    EXPECT_TRUE(*q.Step()) << sha256_hex;
    return q.GetString(0);
  }

  testing::TestWorld world_;
  std::optional<Dataset> dataset_;
  std::vector<FrameId> val_frames_;
  std::vector<FrameId> test_frames_;
  std::vector<PoseRecord> val_ground_truth_;
  std::optional<UploadStore> store_;
  std::optional<sql::Database> db_;
  IntakeContext context_;
};

TEST_P(UploadIntakeTest, AcceptsAUsableFileStoresItAndQueuesOneSubmission) {
  const std::string text = testing::ValPrediction(world_, 0.01);
  const IntakeOutcome outcome =
      Take(text, {{"method", "Mine"}, {"public", "true"}, {"paper_url", "https://a.org/p"}});
  ASSERT_EQ(outcome.verdict, IntakeVerdict::kAccepted) << outcome.message;
  EXPECT_GT(outcome.id, 0);
  EXPECT_TRUE(outcome.validation["usable"].get<bool>());
  EXPECT_NE(outcome.validation_text.find("pred.txt"), std::string::npos);
  EXPECT_TRUE(Stored(Sha256Hex(text)));
  sql::Query q(db_->Prepare(
      "SELECT split, method, public, status, content_sha256, paper_url FROM submissions "
      "WHERE id = ?1"));
  q.Bind(1, outcome.id);
  ASSERT_TRUE(*q.Step());
  EXPECT_EQ(q.GetString(0), "val");  // the default split
  EXPECT_EQ(q.GetString(1), "Mine");
  EXPECT_EQ(q.GetInt64(2), 1);
  EXPECT_EQ(q.GetString(3), "queued");
  EXPECT_EQ(q.GetString(4), Sha256Hex(text));
  EXPECT_EQ(q.GetString(5), "https://a.org/p");
}

TEST_P(UploadIntakeTest, GzipIsDecodedAndTheTextIsStoredCompressed) {
  const std::string text = testing::TestPrediction(world_);
  const IntakeOutcome outcome = Take(Gzip(text), {{"method", "Mine"}, {"split", "test"}});
  ASSERT_EQ(outcome.verdict, IntakeVerdict::kAccepted) << outcome.message;
  EXPECT_TRUE(Stored(Sha256Hex(text)));
  const std::string stored = StoredBytes(Sha256Hex(text));
  EXPECT_TRUE(IsGzip(stored));
  EXPECT_LT(stored.size(), text.size());
  EXPECT_EQ(*store_->Get(Sha256Hex(text), &*db_), text);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM submissions WHERE split = 'test'"), 1);
}

TEST_P(UploadIntakeTest, RefusesBrokenRequestsBeforeLookingAtTheFile) {
  EXPECT_EQ(Take(std::nullopt).verdict, IntakeVerdict::kMissingFile);
  const IntakeOutcome split = Take("x", {{"method", "Mine"}, {"split", "train"}});
  EXPECT_EQ(split.verdict, IntakeVerdict::kBadSplit);
  EXPECT_NE(split.message.find("'train'"), std::string::npos);
  EXPECT_EQ(Take("x", {}).verdict, IntakeVerdict::kBadField);  // no method
  const IntakeOutcome url = Take("x", {{"method", "Mine"}, {"code_url", "ftp://x"}});
  EXPECT_EQ(url.verdict, IntakeVerdict::kBadField);
  EXPECT_NE(url.message.find("`code_url`"), std::string::npos);
  EXPECT_EQ(Take("x", {{"method", "Mine"}, {"public", "maybe"}}).verdict, IntakeVerdict::kBadField);
  EXPECT_EQ(Take("x", {{"method", std::string(101, 'm')}}).verdict, IntakeVerdict::kBadField);
  EXPECT_EQ(StoredObjects(), 0u);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM submissions"), 0);
}

TEST_P(UploadIntakeTest, CorruptOrOversizedGzipIsRefused) {
  std::string truncated = Gzip(testing::ValPrediction(world_, 0.0));
  truncated.resize(truncated.size() / 2);
  const IntakeOutcome corrupt = Take(truncated);
  EXPECT_EQ(corrupt.verdict, IntakeVerdict::kBadGzip);
  EXPECT_EQ(corrupt.message.rfind("pred.txt: ", 0), 0u);
  context_.max_decompressed_bytes = 64;
  EXPECT_EQ(Take(Gzip(testing::ValPrediction(world_, 0.0))).verdict,
            IntakeVerdict::kDecompressedTooLarge);
  EXPECT_EQ(StoredObjects(), 0u);
}

// Replays the nested-gzip finding: a 4 KB upload of gzip(gzip(text)) passed the text cap on the
// outer layer and the parser inflated the inner layer (up to 1 GiB) and accepted it.
TEST_P(UploadIntakeTest, AGzipFileInsideTheGzipFileIsRefusedNamingTheFile) {
  context_.max_decompressed_bytes = 1u << 20;
  const std::string text = testing::ValPrediction(world_, 0.0) + std::string(8u << 20, '\n');
  const std::string nested = Gzip(Gzip(text, 9), 9);
  ASSERT_LT(nested.size(), 4096u);
  const IntakeOutcome outcome = Take(nested);
  EXPECT_EQ(outcome.verdict, IntakeVerdict::kBadGzip) << outcome.message;
  EXPECT_EQ(outcome.message.rfind("pred.txt: a gzip file inside a gzip file", 0), 0u)
      << outcome.message;
  EXPECT_EQ(StoredObjects(), 0u);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM submissions"), 0);
}

// Replays "a 255 KB gzip of newlines reserves about 28 GB" and "a gzip of 7.3 M unique lines
// takes 1.7 GB to validate": far more lines than the split has frames are refused after
// decoding, before parsing, with the count and the limit.
TEST_P(UploadIntakeTest, FarMoreLinesThanTheSplitHasFramesAreRefusedBeforeParsing) {
  const std::size_t frames = val_frames_.size() + test_frames_.size();  // both splits count
  const std::size_t limit = MaxPoseFileLines(frames);
  const IntakeOutcome newlines = Take(Gzip(std::string(64u << 20, '\n'), 9));
  ASSERT_EQ(newlines.verdict, IntakeVerdict::kTooManyLines) << newlines.message;
  EXPECT_EQ(
      newlines.message.rfind("pred.txt has 67108864 lines, more than the " + std::to_string(limit) +
                                 " allowed for " + std::to_string(frames) + " frames",
                             0),
      0u)
      << newlines.message;
  EXPECT_TRUE(newlines.validation.is_null());  // not parsed
  std::string unique;
  for (std::size_t i = 0; i <= limit; ++i) {
    unique += FrameId{SequenceId{1, 2}, static_cast<int>(i)}.ToString() + " 1 0 0 0 0 0 0\n";
  }
  EXPECT_EQ(Take(Gzip(unique)).verdict, IntakeVerdict::kTooManyLines);
  // The same file one line shorter is within the bound: validated (unknown frames ignored).
  unique.resize(unique.rfind('\n', unique.size() - 2) + 1);
  const IntakeOutcome at_limit = Take(Gzip(unique));
  EXPECT_NE(at_limit.verdict, IntakeVerdict::kTooManyLines) << at_limit.message;
  EXPECT_FALSE(at_limit.validation.is_null());
  // The test split has the same bound: a file of both splits passes for either.
  const std::string test_file =
      testing::TestPrediction(world_) + std::string(MaxPoseFileLines(frames), '\n');
  EXPECT_EQ(Take(test_file, {{"method", "Mine"}, {"split", "test"}}).verdict,
            IntakeVerdict::kTooManyLines);
  EXPECT_EQ(StoredObjects(), 1u);  // only the file within the bound
}

TEST_P(UploadIntakeTest, AnUnusableFileGetsTheReportAndNothingIsStored) {
  const IntakeOutcome outcome = Take("seq01_02/frame-000000 1 0 0\n");
  ASSERT_EQ(outcome.verdict, IntakeVerdict::kValidationFailed);
  EXPECT_FALSE(outcome.validation["usable"].get<bool>());
  EXPECT_GE(outcome.validation["errors"].get<int>(), 1);
  EXPECT_NE(outcome.message.find("cannot be scored"), std::string::npos);
  EXPECT_NE(outcome.validation_text.find("error"), std::string::npos);
  EXPECT_EQ(StoredObjects(), 0u);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM submissions"), 0);
}

TEST_P(UploadIntakeTest, QuotasRefuseWithWhenToRetry) {
  context_.limits = {1, 5};
  const std::map<std::string, std::string> test = {{"method", "Mine"}, {"split", "test"}};
  ASSERT_EQ(Take(testing::TestPrediction(world_), test).verdict, IntakeVerdict::kAccepted);
  const IntakeOutcome second = Take(testing::TestPrediction(world_), test);
  EXPECT_EQ(second.verdict, IntakeVerdict::kDailyQuotaExceeded);
  EXPECT_GT(second.retry_after_s, 0);
  EXPECT_LE(second.retry_after_s, 86400);
  EXPECT_TRUE(second.validation["usable"].get<bool>());  // validated before the quota check
  const IntakeOutcome other = Take(testing::TestPrediction(world_) + "# another file\n", test);
  EXPECT_EQ(other.verdict, IntakeVerdict::kDailyQuotaExceeded);
  EXPECT_EQ(StoredObjects(), 1u) << "a file refused by the quota is not kept";

  context_.limits = {5, 1};
  const IntakeOutcome busy = Take(testing::ValPrediction(world_, 0.0));
  EXPECT_EQ(busy.verdict, IntakeVerdict::kTooManyActiveJobs);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM submissions"), 1);
  // A refused file is not kept: refusals cannot fill the store.
  EXPECT_EQ(StoredObjects(), 1u);
}

TEST_P(UploadIntakeTest, AFailingDatabaseIsReportedAsSuch) {
  // No user 99: the foreign key makes the insert fail.
  const IntakeOutcome outcome = Take(testing::ValPrediction(world_, 0.0), {{"method", "M"}}, 99);
  EXPECT_EQ(outcome.verdict, IntakeVerdict::kDatabaseUnavailable);
  EXPECT_FALSE(outcome.message.empty());
}

// Issue 16: the insert fails after the bytes were compressed and handed to the store (the
// foreign key refuses user 99): nothing is left, in the store folder or the uploads table. An
// object that an accepted submission references survives a failing upload of the same text.
TEST_P(UploadIntakeTest, AnInsertThatFailsLeavesNoStoredBytes) {
  context_.limits = {5, 5};
  const std::string text = testing::ValPrediction(world_, 0.02);
  EXPECT_EQ(Take(text, {{"method", "M"}}, 99).verdict, IntakeVerdict::kDatabaseUnavailable);
  EXPECT_EQ(StoredObjects(), 0u);
  const IntakeOutcome accepted = Take(text);
  ASSERT_EQ(accepted.verdict, IntakeVerdict::kAccepted) << accepted.message;
  EXPECT_EQ(Take(text, {{"method", "M"}}, 99).verdict, IntakeVerdict::kDatabaseUnavailable);
  EXPECT_EQ(StoredObjects(), 1u);
  EXPECT_EQ(*store_->Get(Sha256Hex(text), &*db_), text);
}

// A copy of an accepted file refused by the quota keeps the object the accepted one uses.
TEST_P(UploadIntakeTest, ARefusedCopyOfAnAcceptedFileKeepsTheObject) {
  context_.limits = {1, 5};
  const std::map<std::string, std::string> test = {{"method", "Mine"}, {"split", "test"}};
  const std::string text = testing::TestPrediction(world_);
  ASSERT_EQ(Take(text, test).verdict, IntakeVerdict::kAccepted);
  EXPECT_EQ(Take(text, test).verdict, IntakeVerdict::kDailyQuotaExceeded);
  EXPECT_EQ(StoredObjects(), 1u);
  EXPECT_EQ(*store_->Get(Sha256Hex(text), &*db_), text);
}

// Issue 16: eight uploads of one user at once (each on its own connection, as from several
// server processes) with a daily test quota of 3. The limits checked before storing pass for
// several of them; the queue's transaction admits exactly 3, and exactly their 3 files are
// stored.
TEST_P(UploadIntakeTest, ParallelUploadsOverTheQuotaKeepOnlyTheAcceptedFiles) {
  context_.limits = {3, 100};
  std::vector<std::string> texts;
  for (int i = 0; i < 8; ++i) {
    texts.push_back(testing::TestPrediction(world_) + "# upload " + std::to_string(i) + "\n");
  }
  const std::vector<IntakeOutcome> outcomes = TakeInParallel(texts);
  int accepted = 0;
  for (std::size_t i = 0; i < texts.size(); ++i) {
    if (outcomes[i].verdict == IntakeVerdict::kAccepted) {
      ++accepted;
      EXPECT_TRUE(Stored(Sha256Hex(texts[i]))) << i;
    } else {
      EXPECT_EQ(outcomes[i].verdict, IntakeVerdict::kDailyQuotaExceeded) << outcomes[i].message;
      EXPECT_FALSE(Stored(Sha256Hex(texts[i]))) << i;
    }
  }
  EXPECT_EQ(accepted, 3);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM submissions"), 3);
  EXPECT_EQ(StoredObjects(), 3u);
}

// The same race with one text: the refused uploads must not remove the object that the
// accepted ones (possibly committed a moment later) reference.
TEST_P(UploadIntakeTest, ParallelUploadsOfOneTextKeepItsObject) {
  context_.limits = {3, 100};
  const std::string text = testing::TestPrediction(world_);
  const std::vector<IntakeOutcome> outcomes = TakeInParallel(std::vector<std::string>(8, text));
  int accepted = 0;
  for (const IntakeOutcome& outcome : outcomes) {
    accepted += outcome.verdict == IntakeVerdict::kAccepted ? 1 : 0;
    if (outcome.verdict != IntakeVerdict::kAccepted) {
      EXPECT_EQ(outcome.verdict, IntakeVerdict::kDailyQuotaExceeded) << outcome.message;
    }
  }
  EXPECT_EQ(accepted, 3);
  EXPECT_EQ(StoredObjects(), 1u);
  EXPECT_EQ(*store_->Get(Sha256Hex(text), &*db_), text);
}

TEST_P(UploadIntakeTest, OnlyValUploadsGetTheInvertedPosesHint) {
  for (const FrameId& frame : val_frames_) {
    Expected<Pose> pose = ReadPoseMatrixFile(dataset_->PosePath(frame));
    ASSERT_TRUE(pose.ok());
    PoseRecord record;
    record.frame = frame;
    record.world_from_cam = *pose;
    val_ground_truth_.push_back(record);
  }
  context_.limits = {5, 5};
  const IntakeOutcome val = Take(testing::ValPrediction(world_, 0.0));
  ASSERT_EQ(val.verdict, IntakeVerdict::kAccepted) << val.message;
  EXPECT_TRUE(!val.validation["inversion_check"].is_null());
  const IntakeOutcome test =
      Take(testing::TestPrediction(world_), {{"method", "Mine"}, {"split", "test"}});
  ASSERT_EQ(test.verdict, IntakeVerdict::kAccepted) << test.message;
  EXPECT_TRUE(test.validation["inversion_check"].is_null());
}

// Both splits get the convention hints, converted from the world's own ground truth: val with
// the numbers, test (hidden ground truth) as one bit without any; correct files raise nothing.
class ConventionHintsTest : public UploadIntakeTest {
 protected:
  void SetUp() override {
    UploadIntakeTest::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    world_ = testing::WriteTestWorld(dir_ / "six", 6);
    Expected<Dataset> dataset = Dataset::Open(world_.data);
    ASSERT_TRUE(dataset.ok()) << dataset.message();
    dataset_.emplace(std::move(*dataset));
    val_frames_ = *dataset_->ListFrames(Split::kVal);
    test_frames_ = *dataset_->ListFrames(Split::kTest);
    val_ground_truth_ = *LoadGroundTruth(*dataset_, Split::kVal, std::nullopt);
    test_ground_truth_ = *LoadGroundTruth(*dataset_, Split::kTest, world_.hidden / "test_gt.txt");
    context_.benchmark = &dataset_->benchmark();
    context_.test_ground_truth = &test_ground_truth_;
    context_.limits = {20, 20};
  }

  // The codes of the stored validation report's problems.
  std::vector<std::string> StoredCodes(std::int64_t id) {
    sql::Query q(db_->Prepare("SELECT validation_json FROM submissions WHERE id = ?"));
    q.Bind(1, id);
    EXPECT_TRUE(*q.Step());
    std::vector<std::string> codes;
    const nlohmann::json stored = nlohmann::json::parse(q.GetString(0));
    for (const auto& p : stored["problems"]) {
      codes.push_back(p["code"].get<std::string>());
    }
    return codes;
  }

  std::vector<PoseRecord> test_ground_truth_;
};

TEST_P(ConventionHintsTest, ValUploadsGetTheHintsWithNumbers) {
  using testing::PoseMistake;
  const IntakeOutcome xyzw =
      Take(testing::ValGroundTruthWith(world_, PoseMistake::kXyzwQuaternion));
  ASSERT_EQ(xyzw.verdict, IntakeVerdict::kAccepted) << xyzw.message;
  EXPECT_EQ(StoredCodes(xyzw.id), std::vector<std::string>{"quaternion-order"});
  EXPECT_TRUE(xyzw.validation["quaternion_order_check"]["looks_xyzw"].get<bool>());
  EXPECT_NE(xyzw.validation_text.find("180.0 deg read as qw qx qy qz"), std::string::npos)
      << xyzw.validation_text;
  const IntakeOutcome inverted =
      Take(testing::ValGroundTruthWith(world_, PoseMistake::kWorldToCamera));
  ASSERT_EQ(inverted.verdict, IntakeVerdict::kAccepted) << inverted.message;
  EXPECT_EQ(StoredCodes(inverted.id), std::vector<std::string>{"inverted-poses"});
  const IntakeOutcome right = Take(testing::ValPrediction(world_, 0.0));
  ASSERT_EQ(right.verdict, IntakeVerdict::kAccepted) << right.message;
  EXPECT_TRUE(StoredCodes(right.id).empty());
}

TEST_P(ConventionHintsTest, TestUploadsGetTheHintsWithoutNumbers) {
  using testing::PoseMistake;
  const std::map<std::string, std::string> test = {{"method", "Mine"}, {"split", "test"}};
  for (const auto& [mistake, code] : {std::pair{PoseMistake::kXyzwQuaternion, "quaternion-order"},
                                      std::pair{PoseMistake::kWorldToCamera, "inverted-poses"}}) {
    const IntakeOutcome outcome = Take(testing::TestGroundTruthWith(world_, mistake), test);
    ASSERT_EQ(outcome.verdict, IntakeVerdict::kAccepted) << outcome.message;
    EXPECT_EQ(StoredCodes(outcome.id), std::vector<std::string>{code});
    EXPECT_TRUE(outcome.validation["inversion_check"].is_null());
    EXPECT_TRUE(outcome.validation["quaternion_order_check"].is_null());
    for (const auto& p : outcome.validation["problems"]) {
      const std::string message = p["message"].get<std::string>();
      EXPECT_EQ(message.find_first_of("0123456789"), std::string::npos) << message;
    }
  }
  // Control: the hidden poses themselves raise nothing.
  const IntakeOutcome right = Take(testing::ReadTextFile(world_.hidden / "test_gt.txt"), test);
  ASSERT_EQ(right.verdict, IntakeVerdict::kAccepted) << right.message;
  EXPECT_TRUE(StoredCodes(right.id).empty());
}

// The `convention` field (issue 12, item 2): the file is validated and stored as read with it.
TEST_P(UploadIntakeTest, TheConventionFieldReadsTheFileAndIsStored) {
  const std::string world_to_camera =
      FormatPoseFile(ParsePoseFile(testing::ValPrediction(world_, 0.01), "pred.txt").records,
                     PoseConvention::kWorldToCamera);
  context_.limits = {5, 5};
  const IntakeOutcome accepted =
      Take(world_to_camera, {{"method", "Mine"}, {"convention", "world-to-camera"}});
  ASSERT_EQ(accepted.verdict, IntakeVerdict::kAccepted) << accepted.message;
  const IntakeOutcome plain = Take(testing::ValPrediction(world_, 0.01));
  ASSERT_EQ(plain.verdict, IntakeVerdict::kAccepted) << plain.message;
  EXPECT_EQ(Count("SELECT COUNT(*) FROM submissions WHERE id = " + std::to_string(accepted.id) +
                  " AND convention = 'world-to-camera'"),
            1);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM submissions WHERE id = " + std::to_string(plain.id) +
                  " AND convention = 'camera-to-world'"),
            1);
  // A kapture upload is parsed as kapture: the 8-column file has no kapture line.
  const IntakeOutcome kapture =
      Take(testing::ValPrediction(world_, 0.01), {{"method", "Mine"}, {"convention", "kapture"}});
  EXPECT_EQ(kapture.verdict, IntakeVerdict::kValidationFailed) << kapture.message;
}

TEST_P(UploadIntakeTest, AnUnknownConventionIsABadFieldListingTheNames) {
  const IntakeOutcome bad =
      Take(testing::ValPrediction(world_, 0.01), {{"method", "Mine"}, {"convention", "cam2world"}});
  EXPECT_EQ(bad.verdict, IntakeVerdict::kBadField);
  EXPECT_EQ(bad.message,
            "`convention` must be camera-to-world, world-to-camera or kapture, not 'cam2world'");
  EXPECT_EQ(StoredObjects(), 0u);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM submissions"), 0);
}

RIO10_INSTANTIATE_BACKENDS(UploadIntakeTest);
RIO10_INSTANTIATE_BACKENDS(ConventionHintsTest);

TEST(MetadataRules, NameTheFieldAndTheRule) {
  EXPECT_TRUE(CheckMethodName("My method").ok());
  EXPECT_FALSE(CheckMethodName("").ok());
  EXPECT_FALSE(CheckMethodName("a\tb").ok());
  EXPECT_TRUE(CheckDescription("two\nlines").ok());
  EXPECT_FALSE(CheckDescription(std::string(2001, 'd')).ok());
  EXPECT_TRUE(CheckUrl("paper_url", "").ok());
  EXPECT_TRUE(CheckUrl("paper_url", "http://x.org").ok());
  EXPECT_EQ(CheckUrl("paper_url", "x.org").message(),
            "`paper_url` must start with https:// or http://");
  EXPECT_EQ(ParseBoolField(""), false);
  EXPECT_EQ(ParseBoolField("on"), true);
  EXPECT_EQ(ParseBoolField("nope"), std::nullopt);
}

}  // namespace
}  // namespace rio10
