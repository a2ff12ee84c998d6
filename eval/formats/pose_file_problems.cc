#include "eval/formats/pose_file_problems.h"

namespace rio10 {

std::string FormatPoseFileProblems(const PoseFile& file, const ProblemListing& listing) {
  std::string text;
  std::size_t shown = 0;
  std::size_t not_shown = listing.errors_only ? file.errors_dropped : file.problems_dropped;
  for (const PoseFileProblem& p : file.problems) {
    if (listing.errors_only && !p.is_error()) continue;
    if (shown == listing.max_shown) {
      ++not_shown;
      continue;
    }
    ++shown;
    text += listing.indent + file.name + ":" + std::to_string(p.line) + ": " +
            (p.is_error() ? "error: " : "warning: ") + p.message + "\n";
    if (listing.hints && !p.hint.empty()) text += listing.indent + "  hint: " + p.hint + "\n";
  }
  if (not_shown > 0) {
    text += listing.indent + file.name + ": " + std::to_string(not_shown) +
            " more problems not shown\n";
  }
  return text;
}

}  // namespace rio10
