// `rio10 serve` owns its port: a second server on a port already in use is refused with a
// message naming the port (exit code 1), and the first keeps answering alone. Real processes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "server/http.h"
#include "tests/testing/process_test_util.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_world.h"

namespace rio10 {
namespace {

using testing::ChildProcess;
using ::testing::HasSubstr;
using ::testing::Not;

std::vector<std::string> ServeArgs(const testing::TestWorld& world,
                                   const std::filesystem::path& dir, const std::string& name,
                                   const std::string& port) {
  std::filesystem::create_directories(dir / (name + "_store"));
  return {"serve",
          "--data",
          world.data.string(),
          "--hidden-gt",
          world.hidden.string(),
          "--db",
          (dir / (name + ".sqlite")).string(),
          "--store",
          (dir / (name + "_store")).string(),
          "--port",
          port,
          "--workers",
          "0",
          "--no-web"};
}

// Runs `program ARGS` through the shell to completion, output captured like RunRio10's.
testing::CliRun RunCommand(const std::filesystem::path& dir, const std::string& program,
                           const std::vector<std::string>& args) {
  std::string command = program;
  for (const std::string& arg : args) command.append(" ").append(testing::ShellQuote(arg));
  const std::filesystem::path out = dir / "run.out", err = dir / "run.err";
  command.append(" >").append(testing::ShellQuote(out.string()));
  command.append(" 2>").append(testing::ShellQuote(err.string())).append(" </dev/null");
  const int status = std::system(command.c_str());
  testing::CliRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.output = testing::ReadWholeFile(out);
  run.errors = testing::ReadWholeFile(err);
  return run;
}

TEST(ServePortTest, ASecondServerOnAPortInUseIsRefusedAndNamesThePort) {
  testing::TempDir dir;
  const testing::TestWorld world = testing::WriteTestWorld(dir.path());
  ChildProcess first(ServeArgs(world, dir.path(), "first", "0"), dir / "first");
  const std::string port = first.WaitForListeningPort(std::chrono::seconds(30));
  ASSERT_FALSE(port.empty()) << first.Stderr();

  // Through timeout(1): without the fix the second server would run (and answer) forever.
  std::vector<std::string> second_args = ServeArgs(world, dir.path(), "second", port);
  second_args.insert(second_args.begin(), {"30", testing::Rio10Binary().string()});
  const testing::CliRun second = RunCommand(dir.path(), "timeout", second_args);
  EXPECT_EQ(second.exit_code, 1) << second.output << second.errors;
  EXPECT_THAT(second.errors, HasSubstr("port " + port));
  EXPECT_THAT(second.errors, HasSubstr("in use"));
  EXPECT_THAT(second.output, Not(HasSubstr("listening")));

  // The first server still answers every request (no second process shares the port).
  httplib::Client client("127.0.0.1", std::stoi(port));
  for (int i = 0; i < 20; ++i) {
    const httplib::Result res = client.Get("/healthz");
    ASSERT_TRUE(res) << httplib::to_string(res.error());
    EXPECT_EQ(res->status, 200);
  }
  EXPECT_TRUE(first.running());
}

}  // namespace
}  // namespace rio10
