#include "submissions/upload_store.h"

#include <gtest/gtest.h>

#include <fstream>
#include <optional>

#include "metrics/base/gzip.h"
#include "submissions/crypto.h"
#include "submissions/job_queue.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/leaderboard_fixture.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

TEST(UploadStore, StoresByContentHashAndReadsBack) {
  testing::TempDir dir;
  Expected<UploadStore> store = UploadStore::Open(dir / "store");
  ASSERT_TRUE(store.ok()) << store.message();
  Expected<std::string> digest = store->Put("abc");
  ASSERT_TRUE(digest.ok()) << digest.message();
  EXPECT_EQ(*digest, Sha256Hex("abc"));
  EXPECT_EQ(store->PathOf(*digest), dir / "store/objects/ba" / *digest);
  EXPECT_TRUE(store->Contains(*digest));
  EXPECT_EQ(*store->Get(*digest), "abc");
  // Same bytes again: same object, no temp file left behind.
  EXPECT_EQ(*store->Put("abc"), *digest);
  EXPECT_TRUE(std::filesystem::is_empty(dir / "store/tmp"));
}

TEST(UploadStore, DetectsCorruptionAndRejectsBadDigests) {
  testing::TempDir dir;
  Expected<UploadStore> store = UploadStore::Open(dir / "store");
  ASSERT_TRUE(store.ok());
  const std::string digest = *store->Put("hello");
  {
    std::ofstream out(store->PathOf(digest), std::ios::binary | std::ios::trunc);
    out << "hellO";
  }
  Expected<std::string> corrupt = store->Get(digest);
  ASSERT_FALSE(corrupt.ok());
  EXPECT_NE(corrupt.message().find("corrupt"), std::string::npos);
  EXPECT_FALSE(store->Get("../../etc/passwd").ok());
  EXPECT_FALSE(store->Contains("../../etc/passwd"));
  EXPECT_FALSE(store->Get(std::string(64, 'a')).ok());  // well-formed but missing
}

// The upload is stored compressed (it was stored as decompressed text, up to the text cap).
TEST(UploadStore, StoresTheTextCompressedUnderTheDigestOfTheText) {
  testing::TempDir dir;
  Expected<UploadStore> store = UploadStore::Open(dir / "store");
  ASSERT_TRUE(store.ok()) << store.message();
  std::string text;
  for (int i = 0; i < 5000; ++i) {
    text += "seq01_02/frame-" + std::to_string(100000 + i) + " 0.5 0.5 0.5 0.5 1.25 -0.5 " +
            std::to_string(i * 0.001) + "\n";
  }
  const std::string digest = *store->Put(text);
  EXPECT_EQ(digest, Sha256Hex(text));
  const std::string on_disk = testing::ReadTextFile(store->PathOf(digest));
  EXPECT_TRUE(IsGzip(on_disk));
  EXPECT_LT(on_disk.size(), text.size() / 3);
  EXPECT_EQ(*store->Get(digest), text);
}

// Stores written before uploads were compressed hold the plain text: still read.
TEST(UploadStore, ReadsPlainObjectsOfOlderStores) {
  testing::TempDir dir;
  Expected<UploadStore> store = UploadStore::Open(dir / "store");
  ASSERT_TRUE(store.ok());
  const std::string text = "seq01_02/frame-000000 1 0 0 0 0 0 0\n";
  testing::WriteTextFile(store->PathOf(Sha256Hex(text)), text);
  EXPECT_EQ(*store->Get(Sha256Hex(text)), text);
  // An old object that is itself gzip (a nested upload accepted then) is never inflated.
  const std::string gzip_text = Gzip(text);
  testing::WriteTextFile(store->PathOf(Sha256Hex(gzip_text)), gzip_text);
  Expected<std::string> nested = store->Get(Sha256Hex(gzip_text));
  ASSERT_FALSE(nested.ok());
  EXPECT_NE(nested.message().find("gzip file inside a gzip upload"), std::string::npos)
      << nested.message();
}

// The worker inflates a stored object with the cap the upload was validated under.
TEST(UploadStore, InflatesAtMostTheTextCap) {
  testing::TempDir dir;
  Expected<UploadStore> small = UploadStore::Open(dir / "store", 1000);
  ASSERT_TRUE(small.ok());
  const std::string digest = *small->Put(std::string(1001, '#'));
  Expected<std::string> refused = small->Get(digest);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("decompresses to more than 1000 bytes"), std::string::npos)
      << refused.message();
  EXPECT_EQ(UploadStore::Open(dir / "store", 1001)->Get(digest)->size(), 1001u);
}

// A queued submission of user 1 (ann) referencing `sha256_hex`.
void Reference(sql::Database& db, const std::string& sha256_hex) {
  NewSubmission submission;
  submission.user_id = 1;
  submission.split = "val";
  submission.method = "M";
  submission.content_sha256 = sha256_hex;
  submission.file_name = "pred.txt";
  submission.validation_json = "{}";
  Expected<EnqueueOutcome> queued = EnqueueSubmission(db, submission, 0, {10, 10});
  ASSERT_TRUE(queued.ok() && queued->id) << (queued.ok() ? queued->message : queued.message());
}

void MakeOld(const std::filesystem::path& path) {
  std::filesystem::last_write_time(
      path, std::filesystem::file_time_type::clock::now() - std::chrono::hours(1));
}

// Issue 16: what a crash between writing the file and inserting the submission left is removed
// at start-up: objects no submission references and temporaries, once older than the minimum
// age; referenced objects and young ones (an upload being stored) stay.
TEST(UploadStore, RemoveOrphansRemovesOldUnreferencedFilesOnly) {
  testing::TempDir dir;
  Expected<UploadStore> store = UploadStore::Open(dir / "store");
  ASSERT_TRUE(store.ok()) << store.message();
  Expected<sql::Database> db = testing::OpenLeaderboardWithUsers(dir / "lb.sqlite");
  ASSERT_TRUE(db.ok()) << db.message();
  const std::string used = *store->Put("used\n");
  const std::string orphan = *store->Put("orphan\n");
  const std::string young = *store->Put("young\n");
  Reference(*db, used);
  testing::WriteTextFile(dir / "store/tmp/upload.123.tmp", "half");
  for (const std::string& digest : {used, orphan}) MakeOld(store->PathOf(digest));
  MakeOld(dir / "store/tmp/upload.123.tmp");
  Expected<int> removed = store->RemoveOrphans(*db, std::chrono::minutes(15));
  ASSERT_TRUE(removed.ok()) << removed.message();
  EXPECT_EQ(*removed, 2);
  EXPECT_TRUE(store->Contains(used));
  EXPECT_FALSE(store->Contains(orphan));
  EXPECT_TRUE(store->Contains(young));
  EXPECT_TRUE(std::filesystem::is_empty(dir / "store/tmp"));
  EXPECT_EQ(*store->Get(used), "used\n");
  EXPECT_EQ(*store->RemoveOrphans(*db, std::chrono::minutes(15)), 0);
}

// Discard removes the file only when this upload wrote it and no submission references it.
TEST(UploadStore, DiscardRemovesOnlyAnUnreferencedFileThisUploadWrote) {
  testing::TempDir dir;
  Expected<UploadStore> store = UploadStore::Open(dir / "store");
  ASSERT_TRUE(store.ok()) << store.message();
  Expected<sql::Database> db = testing::OpenLeaderboardWithUsers(dir / "lb.sqlite");
  ASSERT_TRUE(db.ok()) << db.message();
  const Expected<StagedUpload> first = store->Stage("text\n");
  ASSERT_TRUE(first.ok()) << first.message();
  EXPECT_TRUE(first->wrote_file);
  const Expected<StagedUpload> again = store->Stage("text\n");  // the file exists
  EXPECT_FALSE(again->wrote_file);
  ASSERT_TRUE(store->Discard(*again, *db).ok());
  EXPECT_TRUE(store->Contains(first->sha256_hex));
  Reference(*db, first->sha256_hex);
  ASSERT_TRUE(store->Discard(*first, *db).ok());
  EXPECT_TRUE(store->Contains(first->sha256_hex)) << "a referenced object is kept";

  const Expected<StagedUpload> refused = store->Stage("refused\n");
  ASSERT_TRUE(store->Discard(*refused, *db).ok());
  EXPECT_FALSE(store->Contains(refused->sha256_hex));
  EXPECT_EQ(*store->Attach(*refused, *db), false) << "gone: the caller stages again";
}

// Both stores: bytes attached inside a transaction that rolls back leave nothing (the uploads
// row goes with it; a folder store's file goes with Discard); a committed one stays.
class UploadStoreStepsTest : public testing::BackendTest {};

TEST_P(UploadStoreStepsTest, AttachedBytesCommitOrRollBackWithTheTransaction) {
  Expected<sql::Database> db = testing::OpenLeaderboardWithUsers(database_);
  ASSERT_TRUE(db.ok()) << db.message();
  const bool in_database = GetParam() == testing::DbBackend::kPostgres;
  const UploadStore store =
      in_database ? UploadStore::InDatabase() : *UploadStore::Open(dir_ / "store");
  auto stored = [&](const std::string& digest) {
    return in_database ? store.Get(digest, &*db).ok() : store.Contains(digest);
  };
  const Expected<StagedUpload> rolled_back = store.Stage("rolled back\n");
  const Expected<StagedUpload> committed = store.Stage("committed\n");
  ASSERT_TRUE(rolled_back.ok() && committed.ok());
  {
    Expected<sql::Transaction> transaction =
        sql::Transaction::Begin(*db, sql::Transaction::Mode::kImmediate);
    ASSERT_TRUE(transaction.ok()) << transaction.message();
    EXPECT_EQ(*store.Attach(*rolled_back, *db), true);
  }  // rolled back
  ASSERT_TRUE(store.Discard(*rolled_back, *db).ok());
  EXPECT_FALSE(stored(rolled_back->sha256_hex));
  {
    Expected<sql::Transaction> transaction =
        sql::Transaction::Begin(*db, sql::Transaction::Mode::kImmediate);
    ASSERT_TRUE(transaction.ok()) << transaction.message();
    EXPECT_EQ(*store.Attach(*committed, *db), true);
    ASSERT_TRUE(transaction->Commit().ok());
  }
  EXPECT_TRUE(stored(committed->sha256_hex));
  EXPECT_EQ(*store.Get(committed->sha256_hex, &*db), "committed\n");
}

RIO10_INSTANTIATE_BACKENDS(UploadStoreStepsTest);

TEST(DecodeUpload, PassesPlainTextAndInflatesGzipIncludingMultipleMembers) {
  const DecodedUpload plain = DecodeUpload("a b c\n", 100);
  EXPECT_EQ(plain.failure, DecodeFailure::kNone);
  EXPECT_FALSE(plain.was_gzip);
  EXPECT_EQ(plain.text, "a b c\n");
  const DecodedUpload gz = DecodeUpload(Gzip("line 1\n", 9) + Gzip("line 2\n", 9), 100);
  EXPECT_EQ(gz.failure, DecodeFailure::kNone) << gz.message;
  EXPECT_TRUE(gz.was_gzip);
  EXPECT_EQ(gz.text, "line 1\nline 2\n");
}

TEST(DecodeUpload, StopsAtTheDecompressedCap) {
  const std::string bomb = Gzip(std::string(10'000'000, '0'), 9);
  ASSERT_LT(bomb.size(), 20'000u);
  const DecodedUpload decoded = DecodeUpload(bomb, 1'000'000);
  EXPECT_EQ(decoded.failure, DecodeFailure::kTooLarge);
  EXPECT_TRUE(decoded.text.empty());
  EXPECT_NE(decoded.message.find("1000000"), std::string::npos) << decoded.message;
  EXPECT_EQ(DecodeUpload(std::string(101, 'x'), 100).failure, DecodeFailure::kTooLarge);
}

TEST(DecodeUpload, TruncatedOrCorruptGzipIsReported) {
  const std::string gz = Gzip("seq01_02/frame-000000 1 0 0 0 0 0 0\n", 9);
  const DecodedUpload truncated = DecodeUpload(gz.substr(0, gz.size() / 2), 1000);
  EXPECT_EQ(truncated.failure, DecodeFailure::kCorrupt);
  EXPECT_NE(truncated.message.find("truncated"), std::string::npos) << truncated.message;
  std::string garbage = gz;
  for (std::size_t i = 10; i < garbage.size(); ++i) garbage[i] = static_cast<char>(0xff);
  EXPECT_EQ(DecodeUpload(garbage, 1000).failure, DecodeFailure::kCorrupt);
  // A wrong length in the last byte is corrupt data, not a truncated file (was "truncated").
  std::string bad_length = gz;
  bad_length.back() = static_cast<char>(bad_length.back() ^ 1);
  const DecodedUpload corrupt = DecodeUpload(bad_length, 1000);
  EXPECT_EQ(corrupt.failure, DecodeFailure::kCorrupt);
  EXPECT_EQ(corrupt.message, "the gzip data is corrupt: incorrect length check");
}

TEST(DecodeUpload, AGzipFileInsideTheGzipFileIsRefused) {
  const std::string nested = Gzip(Gzip("seq01_02/frame-000000 1 0 0 0 0 0 0\n", 9), 9);
  const DecodedUpload decoded = DecodeUpload(nested, 1000);
  EXPECT_EQ(decoded.failure, DecodeFailure::kNested);
  EXPECT_TRUE(decoded.text.empty());
  EXPECT_NE(decoded.message.find("a gzip file inside a gzip file"), std::string::npos)
      << decoded.message;
}

}  // namespace
}  // namespace rio10
