#include "metrics/base/gzip.h"

#include <gtest/gtest.h>

namespace rio10 {
namespace {

TEST(Gzip, RoundTripsAndRecognisesTheMagic) {
  const std::string text = "seq01_01/frame-000000 1 0 0 0 0 0 0\n";
  const std::string gz = Gzip(text, 9);
  ASSERT_TRUE(IsGzip(gz));
  EXPECT_FALSE(IsGzip(text));
  EXPECT_FALSE(IsGzip("\x1f"));
  const Gunzipped back = Gunzip(gz);
  EXPECT_TRUE(back.ok());
  EXPECT_EQ(back.bytes, text);
  EXPECT_EQ(Gunzip(Gzip("")).bytes, "");
}

TEST(Gunzip, ReadsConcatenatedMembers) {
  const Gunzipped both = Gunzip(Gzip("line 1\n") + Gzip("line 2\n", 1));
  ASSERT_TRUE(both.ok()) << both.zlib_message;
  EXPECT_EQ(both.bytes, "line 1\nline 2\n");
}

TEST(Gunzip, TheCapSaysTooLargeNotCorrupt) {
  const std::string bomb = Gzip(std::string(10'000'000, '0'), 9);
  ASSERT_LT(bomb.size(), 20'000u);
  const Gunzipped capped = Gunzip(bomb, 1'000'000);
  EXPECT_EQ(capped.failure, GunzipFailure::kTooLarge);
  EXPECT_TRUE(capped.bytes.empty());
  EXPECT_EQ(Gunzip(Gzip("12345"), 5).bytes, "12345");  // exactly at the cap is fine
  EXPECT_EQ(Gunzip(Gzip("123456"), 5).failure, GunzipFailure::kTooLarge);
}

TEST(Gunzip, TruncatedAndCorruptAreDistinguished) {
  const std::string gz = Gzip("seq01_02/frame-000000 1 0 0 0 0 0 0\n");
  EXPECT_EQ(Gunzip(gz.substr(0, gz.size() / 2)).failure, GunzipFailure::kTruncated);
  std::string garbage = gz;
  for (std::size_t i = 10; i < garbage.size(); ++i) garbage[i] = static_cast<char>(0xff);
  const Gunzipped corrupt = Gunzip(garbage);
  EXPECT_EQ(corrupt.failure, GunzipFailure::kCorrupt);
  EXPECT_FALSE(corrupt.zlib_message.empty());
  EXPECT_EQ(Gunzip(gz + "trailing junk").failure, GunzipFailure::kCorrupt);
}

TEST(GunzipNamed, MessagesNameTheFileAndTheLimit) {
  const std::string gz = Gzip(std::string(1000, 'x'));
  EXPECT_EQ(*GunzipNamed(gz, "pred.txt", 1000), std::string(1000, 'x'));
  EXPECT_EQ(GunzipNamed(gz, "pred.txt", 999).message(),
            "pred.txt: decompresses to more than 999 bytes; refused");
  EXPECT_EQ(GunzipNamed(gz.substr(0, 12), "pred.txt", 1000).message(),
            "pred.txt: not a valid gzip file (truncated)");
}

// Replays the nested-gzip finding: a 4 KB upload of gzip(gzip(newlines)) passed the cap on the
// outer layer and was inflated again by the parser. One layer is decoded, never two.
TEST(Gunzip, AGzipInsideAGzipIsRefusedWithoutInflatingTheInnerOne) {
  const std::string inner = Gzip(std::string(16u << 20, '\n'), 9);
  const std::string outer = Gzip(inner, 9);
  ASSERT_LT(outer.size(), 4096u);
  const Gunzipped nested = Gunzip(outer, 1u << 20);  // the inner file alone is under the cap
  EXPECT_EQ(nested.failure, GunzipFailure::kNested);
  EXPECT_TRUE(nested.bytes.empty());
  EXPECT_EQ(GunzipNamed(outer, "pred.txt.gz", 1u << 20).message(),
            "pred.txt.gz: a gzip file inside a gzip file; refused (one gzip layer is decoded): "
            "compress the plain text once, or send it uncompressed");
  // Also when the magic is split over two members, and a one-byte output is not a magic.
  EXPECT_EQ(Gunzip(Gzip("\x1f") + Gzip("\x8b rest")).failure, GunzipFailure::kNested);
  EXPECT_EQ(Gunzip(Gzip("\x1f")).bytes, "\x1f");
  EXPECT_EQ(Gunzip(Gzip("\x8b\x1f text")).bytes, "\x8b\x1f text");
}

}  // namespace
}  // namespace rio10
