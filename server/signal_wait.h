// Stops a long-running verb on SIGINT/SIGTERM/SIGHUP: blocks the three signals in the calling
// thread, so in every thread it starts afterwards (construct it before starting any), and runs
// `on_signal` on a dedicated thread when one arrives. An ignored SIGHUP (nohup) stays ignored.
#pragma once

#include <functional>
#include <thread>

namespace rio10 {

class SignalWaiter {
 public:
  SignalWaiter();  // blocks SIGINT, SIGTERM and SIGHUP
  void Start(std::function<void()> on_signal);
  void Start(std::function<void(int signal)> on_signal);
  ~SignalWaiter();  // wakes and joins the waiting thread
  SignalWaiter(const SignalWaiter&) = delete;
  SignalWaiter& operator=(const SignalWaiter&) = delete;

 private:
  bool hangup_;  // SIGHUP is in the set (it is not when the process ignores it)
  std::thread thread_;
};

}  // namespace rio10
