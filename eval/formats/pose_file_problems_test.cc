#include "eval/formats/pose_file_problems.h"

#include <gtest/gtest.h>

namespace rio10 {
namespace {

TEST(PoseFileProblems, OneLinePerProblemWithHintsAndTheCap) {
  const PoseFile file = ParsePoseFile(
      "seq01_02/frame-000000 1 0 0 0 0 0 0\n"
      "seq01_02/frame-000001 1 0 0\n"
      "seq01_02/frame-000002 1 0 0 0 x 0 0\n"
      "seq01_02/frame-000003 3 0 0 0 0 0 0\n",
      "PRED.txt");
  ASSERT_EQ(file.error_count(), 3u);
  const std::string all = FormatPoseFileProblems(file);
  EXPECT_EQ(all.find("PRED.txt:2: error: "), 0u) << all;
  EXPECT_NE(all.find("\n  hint: "), std::string::npos) << all;
  EXPECT_NE(all.find("PRED.txt:4: error: "), std::string::npos) << all;

  ProblemListing first;
  first.errors_only = true;
  first.max_shown = 1;
  first.hints = false;
  first.indent = "  ";
  const std::string capped = FormatPoseFileProblems(file, first);
  EXPECT_EQ(capped.rfind("  PRED.txt:2: error: ", 0), 0u) << capped;
  EXPECT_EQ(capped.find("hint"), std::string::npos) << capped;
  EXPECT_NE(capped.find("  PRED.txt: 2 more problems not shown\n"), std::string::npos) << capped;
}

}  // namespace
}  // namespace rio10
