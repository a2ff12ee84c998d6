// Stops a long-running verb on SIGINT/SIGTERM: blocks both signals in every thread (call before
// starting any) and runs `on_signal` on a dedicated thread when one arrives.
#pragma once

#include <functional>
#include <thread>

namespace rio10 {

class SignalWaiter {
 public:
  SignalWaiter();  // blocks SIGINT and SIGTERM
  void Start(std::function<void()> on_signal);
  ~SignalWaiter();  // wakes and joins the waiting thread
  SignalWaiter(const SignalWaiter&) = delete;
  SignalWaiter& operator=(const SignalWaiter&) = delete;

 private:
  std::thread thread_;
};

}  // namespace rio10
