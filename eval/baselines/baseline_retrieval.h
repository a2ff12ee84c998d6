// Image-retrieval re-localization baseline (docs/SYNTHETIC.md "Baselines"): every image gets a
// global descriptor (the grey image shrunk to 24 x 32 pixels by area averaging, minus its mean,
// scaled to unit length: a tiny-image descriptor, Torralba et al. 2008); a query takes the
// pose of the most similar training frame of its scene (cosine similarity), or a weighted
// average of the top-k poses.
#pragma once

#include <cstddef>
#include <vector>

#include "eval/dataset/dataset.h"
#include "eval/formats/frame_id.h"
#include "metrics/camera.h"
#include "metrics/base/expected.h"
#include "metrics/base/image.h"

namespace rio10 {

inline constexpr int kTinyImageWidthPx = 24;
inline constexpr int kTinyImageHeightPx = 32;

// Unit-length descriptor of kTinyImageWidthPx * kTinyImageHeightPx floats (all zero for a
// constant image).
std::vector<float> TinyImageDescriptor(const ColorImage& image);

// The training frames of every scene with their poses and descriptors.
struct RetrievalIndex {
  struct Entry {
    FrameId frame;
    Pose world_from_cam;
    std::vector<float> descriptor;
  };
  std::vector<Entry> entries;  // in frame order
};

// Reads the colour images and pose.txt files of the training sequences (errors name the file).
Expected<RetrievalIndex> BuildRetrievalIndex(const Dataset& dataset, bool quiet);

struct RetrievalMatch {
  std::size_t entry = 0;  // index into RetrievalIndex::entries
  double similarity = 0;  // cosine similarity in [-1, 1]
};
// The k most similar training frames of the query's scene, most similar first (ties: lower
// entry index first).
std::vector<RetrievalMatch> NearestTrainingFrames(const RetrievalIndex& index, int scene,
                                                  const std::vector<float>& descriptor, int k);

// Weighted pose average: weighted mean of the camera centres; rotation = the principal
// eigenvector of sum w q q^T (Markley et al. 2007, sign-invariant). Weights must be >= 0 with a
// positive sum.
Pose AveragePoses(const std::vector<Pose>& poses, const std::vector<double>& weights);

}  // namespace rio10
