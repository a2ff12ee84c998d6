// Frame codec of the depth store (eval/dataset/depth_store.h): one 16-bit depth map <-> bytes.
//
// A frame is stored as two byte planes, all low bytes then all high bytes, optionally after a
// row delta (each pixel minus the pixel above it, mod 2^16), then compressed with lz4 or zstd.
// The high-byte plane of depth in millimetres is nearly constant and compresses to almost
// nothing, which neither codec finds in interleaved uint16; the planes make lz4 both smaller and
// ~3x faster to decode than zstd on raw uint16 (docs/PERFORMANCE.md, "Scoring"). The encoder
// tries both transforms with fast lz4, keeps row deltas when they save >= 1/16 of the bytes,
// then compresses with the chosen codec and level. Undoing the planes and the delta is one SSE2
// pass. The checksum is XXH3-64 of the decoded pixels.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "metrics/base/expected.h"
#include "metrics/base/image.h"

namespace rio10 {

enum class DepthCodec : std::uint32_t { kLz4 = 1, kZstd = 2 };
enum class DepthTransform : std::uint32_t { kBytePlanes = 0, kRowDeltaBytePlanes = 1 };

std::string_view DepthCodecName(DepthCodec codec);  // "lz4", "zstd"
std::optional<DepthCodec> ParseDepthCodec(std::string_view name);

struct DepthCodecOptions {
  DepthCodec codec = DepthCodec::kLz4;
  // -1 = the codec's default: LZ4HC level 4 (half the bytes of fast lz4 on rendered depth and
  // ~25% faster to decode, packs ~2x slower) or zstd level 1. lz4: 0 = fast, 3..12 = LZ4HC;
  // zstd: 1..19 (0 means 1).
  int level = -1;
};

// "level L is out of range for CODEC" or nothing.
std::optional<std::string> CheckDepthCodecLevel(const DepthCodecOptions& options);

std::uint64_t DepthPixelChecksum(const std::uint16_t* pixels, std::size_t count);

struct EncodedDepth {
  std::string bytes;  // compressed planes
  DepthTransform transform = DepthTransform::kBytePlanes;
  std::uint64_t checksum = 0;  // DepthPixelChecksum of the pixels
};

// A byte buffer that grows without zero-filling (what it holds is overwritten in full).
class GrowOnlyBuffer {
 public:
  std::uint8_t* Get(std::size_t bytes) {
    if (bytes > capacity_) {
      data_ = std::make_unique_for_overwrite<std::uint8_t[]>(bytes);
      capacity_ = bytes;
    }
    return data_.get();
  }

 private:
  std::unique_ptr<std::uint8_t[]> data_;
  std::size_t capacity_ = 0;
};

// Reusable encoder/decoder state (codec contexts, plane buffers): one per thread, so that
// encoding or decoding a frame allocates nothing once the buffers have grown.
class DepthCodecScratch {
 public:
  DepthCodecScratch();
  DepthCodecScratch(DepthCodecScratch&&) noexcept;
  DepthCodecScratch& operator=(DepthCodecScratch&&) noexcept;
  ~DepthCodecScratch();

  struct Impl;  // opaque, defined in depth_store_codec.cc
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// Encodes `depth` into `out` (its buffers reused). Errors only from the codec library.
Status EncodeDepth(DepthView depth, const DepthCodecOptions& options, DepthCodecScratch* scratch,
                   EncodedDepth* out);

// Decodes a width x height frame into `depth_mm` (its buffer reused). Does not verify the
// checksum (the caller compares DepthPixelChecksum). Errors name only what failed
// ("lz4: corrupt data", "size mismatch"); the caller adds file and frame.
Status DecodeDepth(std::string_view bytes, DepthCodec codec, DepthTransform transform, int width,
                   int height, DepthCodecScratch* scratch, DepthImage* depth_mm);

}  // namespace rio10
