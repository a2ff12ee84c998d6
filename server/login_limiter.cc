#include "server/login_limiter.h"

namespace rio10 {

std::int64_t LoginLimiter::BlockedFor(const std::string& key, std::int64_t now) {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::deque<std::int64_t>& times = failures_[key];
  while (!times.empty() && times.front() <= now - window_s_) times.pop_front();
  if (static_cast<int>(times.size()) < max_) return 0;
  return times.front() + window_s_ - now;
}

void LoginLimiter::RecordFailure(const std::string& key, std::int64_t now) {
  const std::lock_guard<std::mutex> lock(mutex_);
  failures_[key].push_back(now);
}

void LoginLimiter::Clear(const std::string& key) {
  const std::lock_guard<std::mutex> lock(mutex_);
  failures_.erase(key);
}

}  // namespace rio10
