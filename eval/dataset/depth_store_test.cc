#include "eval/dataset/depth_store.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

FrameId Frame(int scene, int scan, int index) { return FrameId{{scene, scan}, index}; }

DepthImage RandomDepth(int width, int height, unsigned seed) {
  std::mt19937 rng(seed);
  DepthImage depth(width, height);
  for (auto& d : depth.pixels) d = static_cast<std::uint16_t>(rng() % 8000);
  return depth;
}

struct StoreFixture {
  testing::TempDir dir;
  fs::path path = dir / "val.depth";
  std::vector<FrameId> frames = {Frame(1, 2, 0), Frame(1, 2, 1), Frame(2, 2, 5)};
  std::vector<DepthImage> maps = {RandomDepth(54, 96, 1), RandomDepth(54, 96, 2),
                                  RandomDepth(27, 48, 3)};
  explicit StoreFixture(DepthCodecOptions codec = {}) {
    const Status s = WriteDepthStore(path, Split::kVal, frames, maps, codec);
    if (!s) throw std::runtime_error(s.message());
  }
};

void FlipByte(const fs::path& path, std::uint64_t offset) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(static_cast<std::streamoff>(offset));
  char c;
  f.get(c);
  f.seekp(static_cast<std::streamoff>(offset));
  f.put(static_cast<char>(c ^ 0x5a));
}

class DepthStoreCodecs : public ::testing::TestWithParam<DepthCodecOptions> {};

TEST_P(DepthStoreCodecs, RoundTrip) {
  StoreFixture fx(GetParam());
  const auto store = DepthStore::Open(fx.path);
  ASSERT_TRUE(store.ok()) << store.message();
  EXPECT_EQ(store->codec(), GetParam().codec);
  EXPECT_EQ(store->split(), Split::kVal);
  EXPECT_EQ(store->size(), 3u);
  EXPECT_EQ(store->Frames(), fx.frames);
  for (std::size_t i = 0; i < fx.frames.size(); ++i) {
    const auto depth = store->Read(fx.frames[i]);
    ASSERT_TRUE(depth.ok()) << depth.message();
    EXPECT_EQ(depth->width, fx.maps[i].width);
    EXPECT_EQ(depth->height, fx.maps[i].height);
    EXPECT_EQ(depth->pixels, fx.maps[i].pixels);
  }
  const auto missing = store->Read(Frame(3, 2, 0));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("seq03_02/frame-000000 is not in the depth store"),
            std::string::npos);
}

TEST_P(DepthStoreCodecs, CorruptPixelDataFailsTheChecksum) {
  StoreFixture fx(GetParam());
  // Into the middle of the first frame's stored bytes (right after the header).
  FlipByte(fx.path, 64 + 200);
  const auto store = DepthStore::Open(fx.path);
  ASSERT_TRUE(store.ok());  // the index is intact
  const auto depth = store->Read(fx.frames[0]);
  ASSERT_FALSE(depth.ok());
  EXPECT_NE(depth.message().find(fx.path.string() + ": frame seq01_02/frame-000000: "),
            std::string::npos)
      << depth.message();
  EXPECT_NE(depth.message().find("damaged depth store"), std::string::npos) << depth.message();
  EXPECT_TRUE(store->Read(fx.frames[1]).ok());
}

INSTANTIATE_TEST_SUITE_P(Codecs, DepthStoreCodecs,
                         ::testing::Values(DepthCodecOptions{},
                                           DepthCodecOptions{DepthCodec::kLz4, 0},
                                           DepthCodecOptions{DepthCodec::kLz4, 9},
                                           DepthCodecOptions{DepthCodec::kZstd, 1}),
                         [](const auto& info) {
                           return std::string(DepthCodecName(info.param.codec)) +
                                  (info.param.level < 0 ? std::string("default")
                                                        : std::to_string(info.param.level));
                         });

TEST(DepthStore, PixelsThatDecodeButDifferFailTheChecksum) {
  // All-equal pixels: lz4 stores a few literals and one long match; flipping the first
  // literal still decodes, to other pixels.
  testing::TempDir dir;
  const fs::path path = dir / "val.depth";
  ASSERT_TRUE(WriteDepthStore(path, Split::kVal, {Frame(1, 2, 0)},
                              {DepthImage(64, 64, std::uint16_t{1234})}));
  FlipByte(path, 64 + 1);
  const auto store = DepthStore::Open(path);
  ASSERT_TRUE(store.ok()) << store.message();
  const auto depth = store->Read(Frame(1, 2, 0));
  ASSERT_FALSE(depth.ok());
  EXPECT_NE(depth.message().find("seq01_02/frame-000000: checksum mismatch (damaged depth store)"),
            std::string::npos)
      << depth.message();
}

TEST(DepthStore, OlderFormatVersionAsksToRepack) {
  StoreFixture fx;
  std::fstream f(fx.path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(8);  // the version, right after the magic
  const char version_1[4] = {1, 0, 0, 0};
  f.write(version_1, 4);
  f.close();
  const auto store = DepthStore::Open(fx.path);
  ASSERT_FALSE(store.ok());
  EXPECT_NE(store.message().find(fx.path.string() + ": depth store format version 1, this "
                                                    "toolkit reads version 2: re-pack it with "
                                                    "`rio10 pack-depth`"),
            std::string::npos)
      << store.message();
}

TEST(DepthStore, UnknownCodecIsAnError) {
  StoreFixture fx;
  std::fstream f(fx.path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(56);  // the codec
  const char codec_9[4] = {9, 0, 0, 0};
  f.write(codec_9, 4);
  f.close();
  const auto store = DepthStore::Open(fx.path);
  ASSERT_FALSE(store.ok());
  EXPECT_NE(store.message().find("unknown codec 9"), std::string::npos) << store.message();
}

TEST(DepthStore, TruncatedStoreIsAnError) {
  StoreFixture fx;
  fs::resize_file(fx.path, fs::file_size(fx.path) - 7);
  const auto store = DepthStore::Open(fx.path);
  ASSERT_FALSE(store.ok());
  EXPECT_NE(store.message().find("truncated"), std::string::npos);
  EXPECT_NE(store.message().find(fx.path.string()), std::string::npos);
  fs::resize_file(fx.path, 10);
  EXPECT_FALSE(DepthStore::Open(fx.path).ok());
}

TEST(DepthStore, ForeignFileIsAnError) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "x.depth", std::string(200, 'x'));
  const auto store = DepthStore::Open(dir / "x.depth");
  ASSERT_FALSE(store.ok());
  EXPECT_NE(store.message().find("not a depth store"), std::string::npos);
  EXPECT_FALSE(DepthStore::Open(dir / "absent.depth").ok());
}

TEST(DepthStore, CorruptIndexIsAnError) {
  StoreFixture fx;
  FlipByte(fx.path, fs::file_size(fx.path) - 3);  // inside the last index entry
  const auto store = DepthStore::Open(fx.path);
  ASSERT_FALSE(store.ok());
  EXPECT_NE(store.message().find("index checksum mismatch"), std::string::npos);
}

TEST(DepthStore, RecordsItsSplit) {
  testing::TempDir dir;
  ASSERT_TRUE(
      WriteDepthStore(dir / "test.depth", Split::kTest, {Frame(1, 3, 0)}, {RandomDepth(4, 4, 9)}));
  EXPECT_EQ(DepthStore::Open(dir / "test.depth")->split(), Split::kTest);
}

}  // namespace
}  // namespace rio10
