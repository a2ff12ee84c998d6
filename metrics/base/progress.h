// A progress line for long work (frames done, rate, time left) on stderr. On a terminal one
// live line redrawn in place; otherwise (a log file, a pipe: nohup, a cluster job, CI) a plain
// line every 10 s and a final line, so logs show that the work moves. Nothing with --quiet.
// RIO10_PROGRESS_INTERVAL_S sets the interval of the plain lines (0: one line per Advance).
// Advance() is thread-safe and cheap.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>

namespace rio10 {

class Progress {
 public:
  enum class Style { kNone, kLiveLine, kPlainLines };

  Progress(std::string label, std::size_t total, bool quiet);
  ~Progress();  // finishes the line if Finish() was not called
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void Advance(std::size_t count = 1);
  void Finish();
  bool enabled() const { return style_ != Style::kNone; }

 private:
  void Draw(std::size_t done, bool final);

  std::string label_;
  std::size_t total_;
  Style style_;
  std::int64_t interval_ns_;
  bool finished_ = false;
  std::atomic<std::size_t> done_{0};
  std::chrono::steady_clock::time_point start_;
  std::atomic<std::int64_t> last_draw_ns_{0};
  std::mutex draw_mutex_;
};

}  // namespace rio10
