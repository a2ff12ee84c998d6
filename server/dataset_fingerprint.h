// What a scoring process scores against, as a short text recorded by `rio10 serve` in the
// database and compared by every `rio10 worker` before it claims jobs (docs/DEPLOYMENT.md,
// "Dataset fingerprint"). One line per part:
//   rio10.dataset-fingerprint/2
//   SPLIT SEQUENCE frames=N list=HEX depth=HEX missing=M [poses=HEX]  (per sequence)
//   data FILE HEX|-                     (metadata.json, intrinsics.txt of the data root)
//   hidden FILE HEX|-                   (test_gt.txt, val_gt.txt, stats.txt)
// `list` digests the frame keys, `depth` the pixel checksum of every frame's depth map
// (DepthPixelChecksum of the decoded pixels: the value a depth store keeps per frame), so a
// split scored from PNGs and one scored from a depth store packed from them match, and one
// changed depth value anywhere does not; `poses` digests the val pose.txt files when no
// val_gt.txt replaces them as the val ground truth. Reading every depth map is the cost of the
// first start (the test split: ~165k PNGs); the checksums are cached per sequence, keyed by path,
// size and mtime, so later starts decode only the files that changed.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "eval/dataset/dataset.h"
#include "metrics/base/expected.h"

namespace rio10 {

struct FingerprintOptions {
  // Cached depth checksums (one file per sequence); empty: DefaultFingerprintCacheDir(), and
  // no cache at all when that is empty too.
  std::filesystem::path cache_dir;
  // The depth store a split is scored from (`rio10 pack-depth`): its checksums stand for the
  // split's depth maps (read from the store's index, no PNG is decoded).
  std::optional<std::filesystem::path> val_depth_store;
  std::optional<std::filesystem::path> test_depth_store;
  int threads = 0;    // decoding threads; 0 = all cores
  bool quiet = true;  // no progress line while checksums are computed
};

// $XDG_CACHE_HOME/rio10, else $HOME/.cache/rio10, else empty.
std::filesystem::path DefaultFingerprintCacheDir();

Expected<std::string> DatasetFingerprint(const Dataset& dataset,
                                         const std::filesystem::path& hidden_gt_dir,
                                         const FingerprintOptions& options = {});

// "" when both fingerprints are equal; otherwise what differs, the parts joined by "; " ("val
// seq01_02: depth maps differ; test seq01_03: 4 frames here, 5 there", ...).
std::string FingerprintDifferences(std::string_view here, std::string_view there);

}  // namespace rio10
