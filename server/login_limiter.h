// Failed sign-ins per key (an account name, a remote address) in a sliding window.
#pragma once

#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <unordered_map>

namespace rio10 {

class LoginLimiter {
 public:
  LoginLimiter(int max_failures, int window_s) : max_(max_failures), window_s_(window_s) {}
  // Seconds to wait when `key` has max_failures in the window ending at `now`, else 0.
  std::int64_t BlockedFor(const std::string& key, std::int64_t now);
  void RecordFailure(const std::string& key, std::int64_t now);
  void Clear(const std::string& key);

 private:
  const int max_;
  const int window_s_;
  std::mutex mutex_;
  std::unordered_map<std::string, std::deque<std::int64_t>> failures_;
};

}  // namespace rio10
