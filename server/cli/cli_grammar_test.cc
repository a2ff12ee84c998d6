// One CLI grammar (docs/CLI.md): walks `rio10 --help` and every verb's --help and checks the
// shared rules: --quiet everywhere, --json where a result is printed, allowed values listed in
// --help and in the error for a wrong value, every number range-checked (exit code 2), the
// same --split default, one name for the pose-file positional, exit codes 1/2 for an unusable
// and a missing --data folder, "did you mean" for an unknown verb, a dead leaderboard named
// with how to check it and no token echoed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <netinet/in.h>
#include <sys/socket.h>

#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/testing/fixture_files.h"
#include "tests/testing/process_test_util.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using testing::CliRun;
using ::testing::HasSubstr;
using ::testing::Not;

struct OptionLine {
  std::string name;  // --jobs
  std::string type;  // what follows: "INT:INT in [0 - 1024] [0]"
};

class CliGrammarTest : public ::testing::Test {
 protected:
  CliRun Run(const std::vector<std::string>& args) { return testing::RunRio10(dir_.path(), args); }

  // The verbs of `rio10 --help` (the lines under "Verbs:").
  std::vector<std::string> Verbs() {
    const CliRun help = Run({"--help"});
    EXPECT_EQ(help.exit_code, 0);
    std::vector<std::string> verbs;
    std::istringstream lines(help.output.substr(help.output.find("Verbs:")));
    std::string line;
    const std::regex verb_line(R"(^  ([a-z][a-z-]*) )");
    while (std::getline(lines, line)) {
      std::smatch match;
      if (std::regex_search(line, match, verb_line)) verbs.push_back(match[1]);
    }
    return verbs;
  }

  // The options of `rio10 VERB --help` with what CLI11 prints after their names.
  std::vector<OptionLine> Options(const std::string& verb, std::string* help_text = nullptr) {
    static std::map<std::string, std::string> help_of;  // each verb's --help, run once
    if (!help_of.count(verb)) {
      const CliRun help = Run({verb, "--help"});
      EXPECT_EQ(help.exit_code, 0) << verb << help.errors;
      help_of[verb] = help.output;
    }
    const std::string& help = help_of[verb];
    if (help_text != nullptr) *help_text = help;
    std::vector<OptionLine> options;
    std::istringstream lines(help);
    std::string line;
    const std::regex option_line(R"(^  (?:-\w,)?(--[a-z][a-z0-9-]*)(?: (.*))?$)");
    while (std::getline(lines, line)) {
      std::smatch match;
      if (std::regex_search(line, match, option_line)) options.push_back({match[1], match[2]});
    }
    return options;
  }

  testing::TempDir dir_;
};

TEST_F(CliGrammarTest, EveryVerbHasQuietAndTheResultVerbsHaveJson) {
  const std::vector<std::string> verbs = Verbs();
  ASSERT_GE(verbs.size(), 16u);
  const std::set<std::string> with_json = {"validate",  "eval",    "compare", "filters",
                                           "retrieval", "objects", "submit",  "admin"};
  for (const std::string& verb : verbs) {
    if (verb == "version") continue;  // takes no options
    std::map<std::string, std::string> options;
    for (const OptionLine& option : Options(verb)) options[option.name] = option.type;
    EXPECT_TRUE(options.count("--quiet")) << "rio10 " << verb << " has no --quiet";
    if (with_json.count(verb)) {
      EXPECT_TRUE(options.count("--json")) << verb << " has no --json";
    }
  }
}

TEST_F(CliGrammarTest, OptionsWithFixedValuesListThemInHelpAndInTheError) {
  const std::vector<std::pair<std::string, std::string>> fixed = {
      {"eval", "--split"},         {"eval", "--convention"},      {"compare", "--split"},
      {"compare", "--convention"}, {"validate", "--split"},       {"validate", "--convention"},
      {"baseline", "--method"},    {"baseline", "--split"},       {"pack-depth", "--split"},
      {"pack-depth", "--codec"},   {"filters", "--split"},        {"submit", "--split"},
      {"retrieval", "--queries"},  {"retrieval", "--similarity"}, {"retrieval", "--parts"},
      {"render", "--color-format"}};
  std::map<std::string, std::map<std::string, std::string>> help;
  for (const std::string& verb : Verbs()) {
    if (verb == "version") continue;
    for (const OptionLine& option : Options(verb)) help[verb][option.name] = option.type;
  }
  for (const auto& [verb, option] : fixed) {
    EXPECT_THAT(help[verb][option], HasSubstr(":{")) << verb << " " << option;
  }
  // Every option with a set, in every verb: a wrong value is exit code 2 and the error lists
  // the allowed values.
  for (const auto& [verb, options] : help) {
    for (const auto& [option, type] : options) {
      if (type.find(":{") == std::string::npos) continue;
      const CliRun run = Run({verb, option + "=no-such-value"});
      EXPECT_EQ(run.exit_code, 2) << verb << " " << option;
      EXPECT_THAT(run.errors, HasSubstr("{")) << verb << " " << option << ": " << run.errors;
      EXPECT_THAT(run.errors, HasSubstr("no-such-value")) << verb << " " << option;
    }
  }
}

TEST_F(CliGrammarTest, EveryNumericOptionRejectsANegativeValueWithExitCode2) {
  const std::regex numeric(R"(^(INT|UINT|FLOAT|NUMBER|DOUBLE))");
  int checked = 0;
  for (const std::string& verb : Verbs()) {
    if (verb == "version") continue;
    for (const OptionLine& option : Options(verb)) {
      if (!std::regex_search(option.type, numeric)) continue;
      const CliRun run = Run({verb, option.name + "=-3"});
      EXPECT_EQ(run.exit_code, 2) << "rio10 " << verb << " " << option.name << "=-3 accepted";
      EXPECT_THAT(run.errors, HasSubstr(option.name)) << verb << ": " << run.errors;
      EXPECT_THAT(run.errors, Not(HasSubstr("required")))
          << "not checked when parsed: " << verb << " " << option.name;
      ++checked;
    }
  }
  EXPECT_GE(checked, 30) << "the help format changed?";
}

TEST_F(CliGrammarTest, OneSplitDefaultAndOnePoseFileName) {
  for (const std::string verb : {"eval", "validate", "baseline", "pack-depth", "submit"}) {
    std::string text;
    std::map<std::string, std::string> options;
    for (const OptionLine& option : Options(verb, &text)) options[option.name] = option.type;
    EXPECT_THAT(options["--split"], HasSubstr("=val")) << verb;
  }
  for (const std::string verb : {"eval", "validate", "submit"}) {
    std::string text;
    Options(verb, &text);
    EXPECT_TRUE(std::regex_search(text, std::regex(R"(\n  PRED )"))) << verb << ":\n" << text;
  }
}

TEST_F(CliGrammarTest, AnUnknownVerbSuggestsTheClosest) {
  const CliRun run = Run({"evl"});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.errors, HasSubstr("did you mean 'eval'"));
  const CliRun far = Run({"xyzzy"});
  EXPECT_EQ(far.exit_code, 2);
  EXPECT_THAT(far.errors, Not(HasSubstr("did you mean")));
}

TEST_F(CliGrammarTest, AMissingDataFolderIsExitCode2AndAnUnusableOne1InEveryVerb) {
  testing::WriteTextFile(dir_ / "pred.txt", "seq01_02/frame-000000 1 0 0 0 0 0 0\n");
  std::filesystem::create_directories(dir_ / "not_a_dataset");
  const std::string pred = (dir_ / "pred.txt").string(), out = (dir_ / "out").string();
  const auto with_data = [&](const std::string& verb, const std::string& data) {
    if (verb == "validate") return std::vector<std::string>{verb, "--data", data, pred};
    if (verb == "eval") return std::vector<std::string>{verb, "--data", data, "--out", out, pred};
    return std::vector<std::string>{verb, "--data", data, "--out", out};
  };
  for (const std::string verb : {"validate", "eval", "pack-depth", "baseline"}) {
    const CliRun missing = Run(with_data(verb, (dir_ / "missing").string()));
    EXPECT_EQ(missing.exit_code, 2) << verb << ": " << missing.errors;
    const CliRun unusable = Run(with_data(verb, (dir_ / "not_a_dataset").string()));
    EXPECT_EQ(unusable.exit_code, 1) << verb << ": " << unusable.errors;
  }
}

TEST_F(CliGrammarTest, SubmitToADeadServerSaysWhatFailedAndHowToCheckWithoutTheToken) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof address;
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  const std::string url = "http://127.0.0.1:" + std::to_string(ntohs(address.sin_port));
  ::close(fd);  // nothing listens there now
  testing::WriteTextFile(dir_ / "pred.txt", "seq01_02/frame-000000 1 0 0 0 0 0 0\n");
  const std::string token = "rio10_secret0123456789";
  const CliRun run = Run(
      {"submit", "--server", url, "--token", token, "--method", "m", (dir_ / "pred.txt").string()});
  EXPECT_EQ(run.exit_code, 1) << run.errors;
  EXPECT_THAT(run.errors, HasSubstr("cannot reach the leaderboard at " + url));
  EXPECT_THAT(run.errors, HasSubstr(url + "/healthz"));
  EXPECT_THAT(run.output + run.errors, Not(HasSubstr(token)));
}

}  // namespace
}  // namespace rio10
