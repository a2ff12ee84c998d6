// Writes a complete synthetic RIO10 world (docs/SYNTHETIC.md) in the layout of
// docs/FORMATS.md#dataset-layout:
//   ROOT/seqXX/seqXX_YY/frame-NNNNNN.{color.jpg, rendered.depth.png, pose.txt (train/val)}
//   ROOT/semantics/seqXX_YY/{frame-NNNNNN.instances.png (train/val), instances.txt}
//   ROOT/models/seqXX_YY/{mesh.obj, mesh.refined.mtl, mesh.refined_0.png, labels.ply}
//   ROOT/metadata.json, ROOT/intrinsics.txt, ROOT/3RScan.json, ROOT/objects.json,
//   ROOT/relationships.json, ROOT/synth.json (the generation options)
// and the ground truth a server owner holds, outside ROOT:
//   HIDDEN/test_gt.txt (test poses, a pose file), HIDDEN/val_gt.txt (also public in ROOT).
// Scan 01 of a scene trains, 02 validates, 03.. test. Deterministic for the options (the
// output bytes depend only on them, not on the thread count).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>

#include "metrics/base/expected.h"
#include "metrics/camera.h"

namespace rio10 {

struct SynthOptions {
  std::filesystem::path root;
  std::filesystem::path hidden_gt_dir;  // empty: "<ROOT>.hidden" next to ROOT
  int scenes = 2;
  int rescans = 3;   // re-scans per scene: the validation scan and rescans - 1 test scans (>= 2)
  int frames = 100;  // frames per sequence
  std::uint64_t seed = 1;
  int width_px = kRio10ImageWidthPx;  // colour and depth images; intrinsics.txt stays 540 wide
  int height_px = kRio10ImageHeightPx;
  int jpeg_quality = 92;
  bool overwrite = false;  // replace an earlier synthetic world in ROOT (one with synth.json)
  bool quiet = false;      // no progress line
  Status Check() const;    // ranges of the numbers
};

// The intrinsics written to intrinsics.txt, for the 540 x 960 image (near the real ones).
Intrinsics SynthIntrinsics();
// The hidden ground-truth folder for the options (hidden_gt_dir or "<ROOT>.hidden").
std::filesystem::path SynthHiddenGtDir(const SynthOptions& options);

struct SynthSummary {
  int sequences = 0;
  std::size_t frames = 0;
  std::filesystem::path hidden_gt_dir;
};

// Fails (nothing removed) when ROOT holds files that are not an earlier synthetic world, or
// holds one and overwrite is off; on I/O errors names the file.
Expected<SynthSummary> GenerateSynthDataset(const SynthOptions& options);

}  // namespace rio10
