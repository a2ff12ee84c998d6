#include "server/signal_wait.h"

#include <pthread.h>
#include <signal.h>

namespace rio10 {
namespace {

sigset_t StopSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGUSR1);  // internal: wakes the thread at destruction
  return set;
}

}  // namespace

SignalWaiter::SignalWaiter() {
  const sigset_t set = StopSignals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

void SignalWaiter::Start(std::function<void()> on_signal) {
  thread_ = std::thread([on_signal = std::move(on_signal)] {
    const sigset_t set = StopSignals();
    int received = 0;
    if (sigwait(&set, &received) == 0 && received != SIGUSR1) on_signal();
  });
}

SignalWaiter::~SignalWaiter() {
  if (thread_.joinable()) {
    pthread_kill(thread_.native_handle(), SIGUSR1);
    thread_.join();
  }
}

}  // namespace rio10
