// Serving a started LeaderboardServer on a thread of its own for a test, with a client on its
// port, and stopping it again: the set-up every server test that runs a real server shares.
#pragma once

#include <chrono>
#include <memory>
#include <thread>

#include "server/http.h"
#include "server/leaderboard_server.h"

namespace rio10::testing {

// Runs `server` on `thread`, makes `client` for its port and waits (at most 2 s) for /healthz.
inline void RunServerAndWait(LeaderboardServer& server, std::thread& thread,
                             std::unique_ptr<httplib::Client>& client, int read_timeout_s) {
  thread = std::thread([&server] { server.Run(); });
  client = std::make_unique<httplib::Client>("127.0.0.1", server.port());
  client->set_read_timeout(read_timeout_s, 0);
  for (int i = 0; i < 100 && !client->Get("/healthz"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

inline void StopServer(std::unique_ptr<LeaderboardServer>& server, std::thread& thread) {
  if (server) server->Stop();
  if (thread.joinable()) thread.join();
  server.reset();
}

}  // namespace rio10::testing
