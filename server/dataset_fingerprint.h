// What a scoring process scores against, as one SHA-256 hex digest: the val and test frame
// lists of the dataset, the size of each frame's depth map and the bytes of the hidden ground
// truth files (test_gt.txt, val_gt.txt). Cheap (one stat per frame, the ground truth read
// once): a worker on another host with a different copy refuses to claim jobs.
#pragma once

#include <filesystem>
#include <string>

#include "eval/dataset/dataset.h"
#include "metrics/base/expected.h"

namespace rio10 {

Expected<std::string> DatasetFingerprint(const Dataset& dataset,
                                         const std::filesystem::path& hidden_gt_dir);

}  // namespace rio10
