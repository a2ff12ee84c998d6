#include "server/signal_wait.h"

#include <pthread.h>
#include <signal.h>

namespace rio10 {
namespace {

// Linux queues a blocked signal even when its disposition is SIG_IGN, so an ignored SIGHUP
// (nohup) must stay out of the set or sigwait would take it.
bool HangupIgnored() {
  struct sigaction current {};
  return sigaction(SIGHUP, nullptr, &current) == 0 && current.sa_handler == SIG_IGN;
}

sigset_t StopSignals(bool hangup) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  if (hangup) sigaddset(&set, SIGHUP);
  sigaddset(&set, SIGUSR1);  // internal: wakes the thread at destruction
  return set;
}

}  // namespace

SignalWaiter::SignalWaiter() : hangup_(!HangupIgnored()) {
  const sigset_t set = StopSignals(hangup_);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

void SignalWaiter::Start(std::function<void()> on_signal) {
  Start(std::function<void(int)>([on_signal = std::move(on_signal)](int) { on_signal(); }));
}

void SignalWaiter::Start(std::function<void(int)> on_signal) {
  thread_ = std::thread([on_signal = std::move(on_signal), hangup = hangup_] {
    const sigset_t set = StopSignals(hangup);
    int received = 0;
    if (sigwait(&set, &received) == 0 && received != SIGUSR1) on_signal(received);
  });
}

SignalWaiter::~SignalWaiter() {
  if (thread_.joinable()) {
    pthread_kill(thread_.native_handle(), SIGUSR1);
    thread_.join();
  }
}

}  // namespace rio10
