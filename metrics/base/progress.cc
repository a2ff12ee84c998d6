#include "metrics/base/progress.h"

#include <unistd.h>
#include <cstdio>
#include <cstdlib>

namespace rio10 {
namespace {

constexpr std::int64_t kLiveIntervalNs = 100'000'000;  // at most 10 redraws a second
constexpr double kPlainIntervalS = 10.0;

Progress::Style StyleFor(bool quiet) {
  if (quiet) return Progress::Style::kNone;
  return ::isatty(STDERR_FILENO) == 1 ? Progress::Style::kLiveLine : Progress::Style::kPlainLines;
}

// RIO10_PROGRESS_INTERVAL_S when it is a number >= 0, else 10 s.
std::int64_t PlainIntervalNs() {
  double seconds = kPlainIntervalS;
  if (const char* text = std::getenv("RIO10_PROGRESS_INTERVAL_S")) {
    char* end = nullptr;
    const double parsed = std::strtod(text, &end);
    if (end != text && *end == '\0' && parsed >= 0 && parsed < 1e6) seconds = parsed;
  }
  return static_cast<std::int64_t>(seconds * 1e9);
}

}  // namespace

Progress::Progress(std::string label, std::size_t total, bool quiet)
    : label_(std::move(label)),
      total_(total),
      style_(StyleFor(quiet)),
      interval_ns_(style_ == Style::kLiveLine ? kLiveIntervalNs : PlainIntervalNs()),
      start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() { Finish(); }

void Progress::Advance(std::size_t count) {
  const std::size_t done = done_.fetch_add(count, std::memory_order_relaxed) + count;
  if (style_ == Style::kNone) return;
  const auto now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::steady_clock::now() - start_)
                          .count();
  std::int64_t last = last_draw_ns_.load(std::memory_order_relaxed);
  // The live line also shows its last frame at once; the plain lines leave it to Finish().
  const bool last_frame = style_ == Style::kLiveLine && done >= total_;
  if (now_ns - last < interval_ns_ && !last_frame) return;
  if (!last_draw_ns_.compare_exchange_strong(last, now_ns)) return;
  Draw(done, false);
}

void Progress::Finish() {
  if (finished_) return;
  finished_ = true;
  if (style_ != Style::kNone) Draw(done_.load(), true);
}

void Progress::Draw(std::size_t done, bool final) {
  const std::lock_guard<std::mutex> lock(draw_mutex_);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = seconds > 0 ? done / seconds : 0.0;
  const double percent = total_ > 0 ? 100.0 * done / total_ : 100.0;
  char left[48] = "";
  if (final) {
    std::snprintf(left, sizeof left, ", done in %.1f s", seconds);
  } else if (rate > 0 && total_ > done) {
    std::snprintf(left, sizeof left, ", %.0f s left", (total_ - done) / rate);
  }
  if (style_ == Style::kLiveLine) {
    std::fprintf(stderr, "\r%s: %zu/%zu frames (%.1f%%), %.1f frames/s%s\033[K%s", label_.c_str(),
                 done, total_, percent, rate, left, final ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s: %zu/%zu frames (%.1f%%), %.1f frames/s%s\n", label_.c_str(), done,
                 total_, percent, rate, left);
  }
  std::fflush(stderr);
}

}  // namespace rio10
