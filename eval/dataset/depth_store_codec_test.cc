#include "eval/dataset/depth_store_codec.h"

#include <gtest/gtest.h>

#include <random>

namespace rio10 {
namespace {

DepthImage NoisyDepth(int width, int height, unsigned seed) {
  std::mt19937 rng(seed);
  DepthImage depth(width, height);
  for (auto& d : depth.pixels) d = static_cast<std::uint16_t>(rng());  // full 16-bit range
  return depth;
}

// A slanted plane with a hole: what row deltas are for.
DepthImage SmoothDepth(int width, int height) {
  DepthImage depth(width, height);
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col) {
      const bool hole = row > height / 3 && row < height / 2 && col < width / 4;
      depth.at(col, row) = hole ? 0 : static_cast<std::uint16_t>(1500 + 3 * row + col);
    }
  }
  return depth;
}

DepthImage RoundTrip(const DepthImage& depth, const DepthCodecOptions& options,
                     DepthTransform* transform = nullptr) {
  DepthCodecScratch scratch;
  EncodedDepth encoded;
  const Status encoded_ok = EncodeDepth(depth, options, &scratch, &encoded);
  EXPECT_TRUE(encoded_ok.ok()) << encoded_ok.message();
  EXPECT_EQ(encoded.checksum, DepthPixelChecksum(depth.pixels.data(), depth.pixels.size()));
  if (transform) *transform = encoded.transform;
  DepthImage decoded;
  decoded.pixels.assign(7, 1234);  // a reused buffer of another size
  const Status decoded_ok = DecodeDepth(encoded.bytes, options.codec, encoded.transform,
                                        depth.width, depth.height, &scratch, &decoded);
  EXPECT_TRUE(decoded_ok.ok()) << decoded_ok.message();
  return decoded;
}

TEST(DepthStoreCodec, RoundTripsEveryCodecAndSize) {
  // Widths around the 16-pixel SIMD step, a single row and a single pixel.
  const std::vector<std::pair<int, int>> sizes = {{1, 1},  {15, 3},  {16, 2}, {17, 5},
                                                  {33, 1}, {54, 96}, {540, 4}};
  for (const DepthCodecOptions options :
       {DepthCodecOptions{}, DepthCodecOptions{DepthCodec::kLz4, 0},
        DepthCodecOptions{DepthCodec::kLz4, 9}, DepthCodecOptions{DepthCodec::kZstd, -1},
        DepthCodecOptions{DepthCodec::kZstd, 1}, DepthCodecOptions{DepthCodec::kZstd, 19}}) {
    for (const auto& [width, height] : sizes) {
      for (const DepthImage& depth : {NoisyDepth(width, height, 7), SmoothDepth(width, height)}) {
        const DepthImage decoded = RoundTrip(depth, options);
        EXPECT_EQ(decoded.width, width);
        EXPECT_EQ(decoded.height, height);
        EXPECT_EQ(decoded.pixels, depth.pixels) << DepthCodecName(options.codec) << " level "
                                                << options.level << " " << width << "x" << height;
      }
    }
  }
}

TEST(DepthStoreCodec, PicksRowDeltasOnSmoothDepthAndPlanesOnNoise) {
  DepthTransform transform;
  RoundTrip(SmoothDepth(540, 96), {}, &transform);
  EXPECT_EQ(transform, DepthTransform::kRowDeltaBytePlanes);
  // Noise within one high byte: the planes' high bytes are constant, the deltas' borrow at
  // random (0 or 0xff), so plain planes are smaller.
  DepthImage noise = NoisyDepth(540, 96, 3);
  for (auto& d : noise.pixels) d = static_cast<std::uint16_t>(1000 + (d & 0x0f));
  RoundTrip(noise, {}, &transform);
  EXPECT_EQ(transform, DepthTransform::kBytePlanes);
}

TEST(DepthStoreCodec, DamagedBytesAreAnErrorOrFailTheChecksum) {
  const DepthImage depth = SmoothDepth(54, 96);
  for (const DepthCodec codec : {DepthCodec::kLz4, DepthCodec::kZstd}) {
    DepthCodecScratch scratch;
    EncodedDepth encoded;
    ASSERT_TRUE(EncodeDepth(depth, {codec, 0}, &scratch, &encoded).ok());
    DepthImage decoded;
    // Cut short: always an error.
    const std::string cut = encoded.bytes.substr(0, encoded.bytes.size() / 2);
    EXPECT_FALSE(DecodeDepth(cut, codec, encoded.transform, 54, 96, &scratch, &decoded).ok());
    // Wrong frame size: an error.
    EXPECT_FALSE(
        DecodeDepth(encoded.bytes, codec, encoded.transform, 54, 95, &scratch, &decoded).ok());
    // Any flipped byte: an error, or pixels that fail the checksum, or (a flipped match offset
    // that points at equal bytes of this repetitive frame) the very same pixels.
    int detected = 0;
    for (std::size_t at = 0; at < encoded.bytes.size(); at += 3) {
      std::string damaged = encoded.bytes;
      damaged[at] = static_cast<char>(damaged[at] ^ 0x21);
      const Status s = DecodeDepth(damaged, codec, encoded.transform, 54, 96, &scratch, &decoded);
      if (!s.ok()) {
        ++detected;
      } else if (decoded.pixels != depth.pixels) {
        EXPECT_NE(DepthPixelChecksum(decoded.pixels.data(), decoded.pixels.size()),
                  encoded.checksum)
            << DepthCodecName(codec) << " byte " << at;
        ++detected;
      }
    }
    EXPECT_GT(detected, 0) << DepthCodecName(codec);
  }
}

TEST(DepthStoreCodec, CodecNamesAndLevels) {
  EXPECT_EQ(ParseDepthCodec("lz4"), DepthCodec::kLz4);
  EXPECT_EQ(ParseDepthCodec("zstd"), DepthCodec::kZstd);
  EXPECT_EQ(ParseDepthCodec("png"), std::nullopt);
  EXPECT_EQ(DepthCodecName(DepthCodec::kZstd), "zstd");
  EXPECT_FALSE(CheckDepthCodecLevel({DepthCodec::kLz4, -1}));
  EXPECT_FALSE(CheckDepthCodecLevel({DepthCodec::kZstd, -1}));
  EXPECT_TRUE(CheckDepthCodecLevel({DepthCodec::kZstd, -2}));
  EXPECT_FALSE(CheckDepthCodecLevel({DepthCodec::kLz4, 0}));
  EXPECT_FALSE(CheckDepthCodecLevel({DepthCodec::kLz4, 12}));
  EXPECT_TRUE(CheckDepthCodecLevel({DepthCodec::kLz4, 1}));
  EXPECT_TRUE(CheckDepthCodecLevel({DepthCodec::kLz4, 13}));
  EXPECT_FALSE(CheckDepthCodecLevel({DepthCodec::kZstd, 19}));
  EXPECT_TRUE(CheckDepthCodecLevel({DepthCodec::kZstd, 20}));
  const auto why = CheckDepthCodecLevel({DepthCodec::kZstd, -3});
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("level -3 is out of range for zstd"), std::string::npos);
  DepthCodecScratch scratch;
  EncodedDepth encoded;
  EXPECT_FALSE(EncodeDepth(SmoothDepth(4, 4), {DepthCodec::kLz4, 2}, &scratch, &encoded).ok());
}

}  // namespace
}  // namespace rio10
