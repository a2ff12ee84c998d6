// Depth store: the rendered depth maps of one split packed once for repeated scoring
// (`rio10 pack-depth`, read by `rio10 eval --depth-store`). docs/FORMATS.md, "Depth store".
//
// File layout, format version 2 (little-endian):
//   header, 64 bytes: magic "RIO10DPT", format version u32, split u32, frame count u64,
//     index offset u64, index bytes u64, file bytes u64, index checksum u64 (XXH3-64),
//     codec u32 (1 lz4, 2 zstd), 4 bytes zero
//   frame data: per depth map, its byte planes compressed with the codec
//     (eval/dataset/depth_store_codec.h)
//   index: per frame, in frame order, 48 bytes: frame key u64 (FrameId::Key), offset u64,
//     stored bytes u64, width u32, height u32, pixel checksum u64 (XXH3-64 of the decoded
//     uint16 pixels, verified on every read), transform u32 (0 byte planes, 1 row delta + byte
//     planes), 4 bytes zero
// A truncated file, a foreign file, a store of another split or format version (version 1 was
// zstd over raw uint16), a frame missing from the store and a checksum mismatch are errors that
// name the file (and frame).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

#include "eval/dataset/benchmark.h"
#include "eval/dataset/dataset.h"
#include "eval/dataset/depth_store_codec.h"
#include "eval/formats/frame_id.h"
#include "metrics/base/expected.h"
#include "metrics/base/image.h"

namespace rio10 {

class DepthStore {
 public:
  // Opens and checks header and index (size, checksum); reads no frame data yet.
  static Expected<DepthStore> Open(const std::filesystem::path& path);
  DepthStore(DepthStore&&) noexcept;
  DepthStore& operator=(DepthStore&&) noexcept;
  ~DepthStore();

  const std::filesystem::path& path() const;
  Split split() const;
  DepthCodec codec() const;
  std::size_t size() const;  // frames
  bool Contains(const FrameId& frame) const;
  std::vector<FrameId> Frames() const;  // in stored order
  // The frame's pixel checksum from the index (DepthPixelChecksum of its decoded pixels, what
  // every Read verifies); nullopt for a frame outside the store. Reads no frame data.
  std::optional<std::uint64_t> PixelChecksum(const FrameId& frame) const;

  // Decodes one frame into `depth_mm` (reusing its buffer) and verifies its checksum.
  // Thread-safe: any number of threads may read at once (pread, per-thread read buffer and
  // codec state: no allocation per frame once warm).
  Status Read(const FrameId& frame, DepthImage* depth_mm) const;
  Expected<DepthImage> Read(const FrameId& frame) const;

 private:
  struct Impl;
  explicit DepthStore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

struct PackDepthOptions {
  Split split = Split::kVal;
  DepthCodecOptions codec;  // LZ4HC level 4 by default: the fastest to decode
  int threads = 0;          // 0 = all cores
  bool quiet = true;
};

struct PackDepthStats {
  std::size_t frames = 0;
  std::uint64_t raw_bytes = 0;
  std::uint64_t stored_bytes = 0;  // whole file
};

// Packs ROOT/seqXX/seqXX_YY/frame-NNNNNN.rendered.depth.png of every frame of the split
// (Dataset::ListFrames) into `out` (written to a temporary sibling and renamed: nothing
// half-written). A frame without its depth PNG is an error naming the file.
Expected<PackDepthStats> PackDepthStore(const Dataset& dataset, const PackDepthOptions& options,
                                        const std::filesystem::path& out);

// Packs given depth maps (for tests and tools): frames[i] has depth maps[i].
Status WriteDepthStore(const std::filesystem::path& out, Split split,
                       const std::vector<FrameId>& frames,
                       const std::vector<DepthImage>& depth_maps,
                       const DepthCodecOptions& codec = {});

}  // namespace rio10
