#include "submissions/upload_store.h"

#include <gtest/gtest.h>

#include <fstream>

#include "metrics/base/gzip.h"
#include "submissions/crypto.h"
#include "tests/testing/fixture_files.h"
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
