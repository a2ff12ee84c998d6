// A progress line for long work (frames done, rate, time left) on stderr. Silent when stderr is
// not a terminal or when the verb ran with --quiet. Advance() is thread-safe and cheap.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace rio10 {

class Progress {
 public:
  Progress(std::string label, std::size_t total, bool quiet);
  ~Progress();  // finishes the line if Finish() was not called
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void Advance(std::size_t count = 1);
  void Finish();
  bool enabled() const { return enabled_; }

 private:
  void Draw(std::size_t done, bool final);

  std::string label_;
  std::size_t total_;
  bool enabled_;
  bool finished_ = false;
  std::atomic<std::size_t> done_{0};
  std::chrono::steady_clock::time_point start_;
  std::atomic<std::int64_t> last_draw_ns_{0};
  std::mutex draw_mutex_;
};

}  // namespace rio10
