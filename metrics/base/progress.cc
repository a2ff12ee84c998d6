#include "metrics/base/progress.h"

#include <cstdio>
#include <unistd.h>

namespace rio10 {

Progress::Progress(std::string label, std::size_t total, bool quiet)
    : label_(std::move(label)),
      total_(total),
      enabled_(!quiet && ::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() { Finish(); }

void Progress::Advance(std::size_t count) {
  const std::size_t done = done_.fetch_add(count, std::memory_order_relaxed) + count;
  if (!enabled_) return;
  const auto now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::steady_clock::now() - start_)
                          .count();
  std::int64_t last = last_draw_ns_.load(std::memory_order_relaxed);
  if (now_ns - last < 100'000'000 && done < total_) return;  // at most 10 redraws a second
  if (!last_draw_ns_.compare_exchange_strong(last, now_ns)) return;
  Draw(done, false);
}

void Progress::Finish() {
  if (finished_) return;
  finished_ = true;
  if (enabled_) Draw(done_.load(), true);
}

void Progress::Draw(std::size_t done, bool final) {
  const std::lock_guard<std::mutex> lock(draw_mutex_);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = seconds > 0 ? done / seconds : 0.0;
  const double percent = total_ > 0 ? 100.0 * done / total_ : 100.0;
  char left[32] = "";
  if (!final && rate > 0 && total_ > done) {
    std::snprintf(left, sizeof left, ", %.0f s left", (total_ - done) / rate);
  }
  std::fprintf(stderr, "\r%s: %zu/%zu frames (%.1f%%), %.1f frames/s%s\033[K%s", label_.c_str(),
               done, total_, percent, rate, left, final ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace rio10
