// `rio10 merge`: several pose files (e.g. one per sequence, like the official merge_poses.py)
// into one (docs/FORMATS.md#merging-pose-files). Each input is parsed by pose_file.h first;
// the merge itself only decides what to do with frames that appear in more than one file.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "eval/formats/pose_file.h"
#include "metrics/base/expected.h"

namespace rio10 {

// A frame predicted by two files: the file names and 1-based lines of both.
struct PoseFileDuplicate {
  FrameId frame;
  std::string first_file, second_file;
  int first_line = 0, second_line = 0;
};

struct PoseFileMergeOptions {
  // Files with a confidence column mixed with files without one are refused unless this is set;
  // then every confidence is dropped.
  bool drop_confidence = false;
  std::size_t max_examples = 5;  // exact duplicates listed (all are counted)
};

struct PoseFileMerge {
  std::vector<PoseRecord> records;   // one per frame, in frame order; the first file's line kept
  std::size_t exact_duplicates = 0;  // lines equal to an earlier one (dropped)
  std::vector<PoseFileDuplicate> exact_examples;  // the first max_examples of them
  std::size_t non_finite_dropped = 0;             // NaN/Inf lines left out (not predicted)
  bool has_confidence = false;                    // the merged file has a 9th column
};

// Every file must be usable (no parse errors; PoseFile::usable). Exact duplicates (same frame,
// the same seven numbers and the same confidence) are kept once; conflicting duplicates (same
// frame, anything else different) fail, the message listing each conflict as
// `frame: FILE_A line A vs FILE_B line B` (the first 20, then how many more). Files with a
// confidence column mixed with files without fail unless options.drop_confidence.
Expected<PoseFileMerge> MergePoseFiles(const std::vector<PoseFile>& files,
                                       const PoseFileMergeOptions& options = {});

// "frame seq01_02/frame-000003: a.txt line 4 and b.txt line 9"
std::string DescribeDuplicate(const PoseFileDuplicate& duplicate);

}  // namespace rio10
