// `rio10 demo` stops the leaderboard it started when it gets SIGTERM or SIGHUP, not only
// Ctrl-C: once the demo process has ended, nothing answers on its port any more. Real processes
// on a one-scene world (the second run reuses the first one's files).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <netinet/in.h>
#include <sys/socket.h>

#include <string>
#include <vector>

#include "server/http.h"
#include "tests/testing/process_test_util.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// A port nothing listens on right now (bound to 0 and released).
int FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof address;
  ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  ::close(fd);
  return ntohs(address.sin_port);
}

bool Answers(int port) {
  httplib::Client client("127.0.0.1", port);
  client.set_connection_timeout(1, 0);
  return static_cast<bool>(client.Get("/healthz"));
}

class DemoSignalTest : public ::testing::Test {
 protected:
  // Runs the demo until its leaderboard serves, sends `signal`, and checks the server is gone.
  void StopWith(int signal) {
    const int port = FreePort();
    testing::ChildProcess demo({"demo", "--dir", (dir_ / "demo").string(), "--scenes", "1",
                                "--frames", "8", "--port", std::to_string(port), "--quiet"},
                               dir_ / ("demo" + std::to_string(signal)));
    const std::string ready =
        demo.WaitForOutput("The leaderboard runs until", std::chrono::minutes(8));
    ASSERT_FALSE(ready.empty()) << demo.Stdout() << demo.Stderr();
    ASSERT_TRUE(Answers(port));
    const std::string out = demo.Stdout();
    EXPECT_THAT(out, HasSubstr("val leaderboard:"));
    EXPECT_THAT(out, HasSubstr("baseline-pnp"));
    // The report list is printed once, below the leaderboard address.
    EXPECT_EQ(out.find("Offline reports:"), out.rfind("Offline reports:")) << out;
    ::kill(demo.pid(), signal);
    const int status = demo.Terminate();  // waits: the demo has ended (SIGTERM again is moot)
    EXPECT_TRUE(WIFEXITED(status)) << "ended by the signal, not by itself: " << status;
    EXPECT_FALSE(Answers(port)) << "the leaderboard outlived the demo: " << demo.Stderr();
    const std::string token = testing::ReadWholeFile(dir_ / "demo" / "baselines-token.txt");
    ASSERT_GT(token.size(), 10u);
    EXPECT_THAT(demo.Stderr(), Not(HasSubstr(token.substr(0, token.size() - 1))))
        << "the API token in the log";
  }

  testing::TempDir dir_;
};

TEST_F(DemoSignalTest, SigtermAndSighupStopTheLeaderboardToo) {
  StopWith(SIGTERM);
  StopWith(SIGHUP);
}

}  // namespace
}  // namespace rio10
