// The shared option rules: parse errors end with exit code 2, allowed values and ranges are
// checked when parsed, "did you mean" finds the closest verb.
#include "eval/cli_grammar/cli_grammar.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/testing/temp_dir.h"

namespace rio10::cli {
namespace {

std::optional<int> ParseArgs(CLI::App& app, std::vector<std::string> args) {
  args.insert(args.begin(), "rio10 test");
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  return Parse(app, static_cast<int>(argv.size()), argv.data());
}

TEST(CliGrammarTest, SharedOptionsHaveOneDefaultAndCheckTheirValues) {
  CLI::App app{"test"};
  std::string split, convention;
  int jobs = 0;
  bool quiet = true;
  AddSplit(app, split);
  AddConvention(app, convention);
  AddJobs(app, jobs);
  AddQuiet(app, quiet);
  EXPECT_EQ(ParseArgs(app, {}), std::nullopt);
  EXPECT_EQ(split, "val");
  EXPECT_EQ(convention, "camera-to-world");
  EXPECT_FALSE(quiet);
  EXPECT_EQ(ParseArgs(app, {"--split", "train"}), kExitUsage);
  EXPECT_EQ(ParseArgs(app, {"--convention", "inverse"}), kExitUsage);
  EXPECT_EQ(ParseArgs(app, {"--jobs=-3"}), kExitUsage);
  EXPECT_EQ(ParseArgs(app, {"--jobs", "5000"}), kExitUsage);
  EXPECT_EQ(ParseArgs(app, {"--jobs", "4", "--split", "test", "--convention", "kapture"}),
            std::nullopt);
  EXPECT_EQ(jobs, 4);
  EXPECT_EQ(split, "test");
  EXPECT_EQ(ParseArgs(app, {"--help"}), kExitOk);
}

TEST(CliGrammarTest, ClosestNameSuggestsATypoOrAPrefixButNotAStranger) {
  const std::vector<std::string_view> verbs = {"validate", "eval",       "stats",    "serve",
                                               "submit",   "pack-depth", "retrieval"};
  EXPECT_EQ(ClosestName("evl", verbs), "eval");
  EXPECT_EQ(ClosestName("valdiate", verbs), "validate");
  EXPECT_EQ(ClosestName("pack", verbs), "pack-depth");
  EXPECT_EQ(ClosestName("retreival", verbs), "retrieval");
  EXPECT_EQ(ClosestName("xyzzy", verbs), "");
  EXPECT_EQ(ClosestName("", verbs), "");
}

TEST(CliGrammarTest, AMissingDataFolderIsABadArgumentAnExistingOneBadInput) {
  testing::TempDir dir;
  EXPECT_EQ(DatasetOpenExitCode(dir / "missing"), kExitUsage);
  EXPECT_EQ(DatasetOpenExitCode(dir.path()), kExitFailed);
}

}  // namespace
}  // namespace rio10::cli
