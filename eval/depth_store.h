// Depth store: the rendered depth maps of one split packed once for repeated scoring
// (`rio10 pack-depth`, read by `rio10 eval --depth-store`).
//
// File layout (little-endian):
//   header, 64 bytes: magic "RIO10DPT", format version u32, split u32, frame count u64,
//     index offset u64, index bytes u64, file bytes u64, index FNV-1a-64 u64, 8 bytes zero
//   frame data: one zstd frame per depth map (raw uint16 row-major, content checksum on:
//     XXH64 of the pixels, verified by zstd on every read)
//   index: per frame, in frame order, 40 bytes: frame key u64 (FrameId::Key), offset u64,
//     compressed bytes u64, width u32, height u32, pixel checksum u64 (XXH64 low 32 bits as
//     zstd stores it, for messages)
// A truncated file, a foreign file, a store of another split or version, a frame missing from
// the store and a checksum mismatch are errors that name the file (and frame).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <unordered_map>
#include <vector>

#include "eval/benchmark.h"
#include "eval/dataset.h"
#include "eval/frame_id.h"
#include "metrics/expected.h"
#include "metrics/image.h"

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
  std::size_t size() const;  // frames
  bool Contains(const FrameId& frame) const;
  std::vector<FrameId> Frames() const;  // in stored order

  // Decompresses one frame into `depth_mm` (reusing its buffer). Thread-safe: any number of
  // threads may read at once (pread, a decompression context per thread).
  Status Read(const FrameId& frame, DepthImage* depth_mm) const;
  Expected<DepthImage> Read(const FrameId& frame) const;

 private:
  struct Impl;
  explicit DepthStore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

struct PackDepthOptions {
  Split split = Split::kVal;
  int zstd_level = 1;  // 1 packs ~3x faster than 3 for a few percent more bytes
  int threads = 0;     // 0 = all cores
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
                       const std::vector<DepthImage>& depth_maps, int zstd_level = 1);

}  // namespace rio10
