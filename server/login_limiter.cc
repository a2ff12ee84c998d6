#include "server/login_limiter.h"

#include <algorithm>
#include <utility>

namespace rio10 {

LoginLimiter::Attempt::Attempt(Attempt&& other) noexcept
    : limiter_(std::exchange(other.limiter_, nullptr)), keys_(std::move(other.keys_)) {}

LoginLimiter::Attempt::~Attempt() {
  if (limiter_ != nullptr) limiter_->Resolve(keys_, std::nullopt, false);
}

void LoginLimiter::Attempt::Failed(std::int64_t now) {
  if (limiter_ != nullptr) std::exchange(limiter_, nullptr)->Resolve(keys_, now, false);
}

void LoginLimiter::Attempt::Succeeded() {
  if (limiter_ != nullptr) std::exchange(limiter_, nullptr)->Resolve(keys_, std::nullopt, true);
}

namespace {

// The failures of `failures` (oldest first) still in the window ending at `now`.
std::size_t FirstLive(const std::vector<std::int64_t>& failures, std::int64_t now, int window_s) {
  return static_cast<std::size_t>(
      std::upper_bound(failures.begin(), failures.end(), now - window_s) - failures.begin());
}

void DropExpired(std::vector<std::int64_t>& failures, std::int64_t now, int window_s) {
  failures.erase(failures.begin(), failures.begin() + static_cast<std::ptrdiff_t>(
                                                          FirstLive(failures, now, window_s)));
}

}  // namespace

std::int64_t LoginLimiter::WaitOf(const Entry& entry, std::int64_t now) const {
  const std::size_t first = FirstLive(entry.failures, now, limits_.window_s);
  const auto live = static_cast<int>(entry.failures.size() - first);
  if (live + entry.in_flight < limits_.max_failures) return 0;
  // Blocked by attempts in flight only: they resolve within a second or two.
  if (live < limits_.max_failures) return 1;
  const std::int64_t lifts_at =
      entry.failures[entry.failures.size() - static_cast<std::size_t>(limits_.max_failures)] +
      limits_.window_s;
  return std::max<std::int64_t>(1, lifts_at - now);
}

LoginLimiter::Entry& LoginLimiter::Touch(const std::string& key) {
  if (const auto found = index_.find(key); found != index_.end()) {
    lru_.splice(lru_.end(), lru_, found->second);
    return *found->second;
  }
  for (auto it = lru_.begin(); index_.size() >= limits_.max_keys && it != lru_.end();) {
    if (it->in_flight > 0) {
      ++it;
      continue;
    }
    index_.erase(it->key);
    it = lru_.erase(it);
  }
  lru_.push_back(Entry{key, {}, 0});
  index_.emplace(lru_.back().key, std::prev(lru_.end()));
  return lru_.back();
}

void LoginLimiter::DropIfIdle(Lru::iterator entry, std::int64_t now) {
  DropExpired(entry->failures, now, limits_.window_s);
  if (!entry->failures.empty() || entry->in_flight > 0) return;
  index_.erase(entry->key);
  lru_.erase(entry);
}

LoginLimiter::Admission LoginLimiter::Admit(const std::vector<std::string>& keys,
                                            std::int64_t now) {
  const std::lock_guard<std::mutex> lock(mutex_);
  // The least recently used keys are the first to expire: drop a couple per call.
  for (int i = 0; i < 2 && !lru_.empty(); ++i) {
    const std::size_t before = lru_.size();
    DropIfIdle(lru_.begin(), now);
    if (lru_.size() == before) break;
  }
  Admission admission;
  for (const std::string& key : keys) {
    if (const auto found = index_.find(key); found != index_.end()) {
      admission.retry_after_s = std::max(admission.retry_after_s, WaitOf(*found->second, now));
    }
  }
  if (admission.retry_after_s > 0) return admission;
  if (checks_in_flight_ >= limits_.max_checks_in_flight) {
    admission.busy = true;
    admission.retry_after_s = 1;
    return admission;
  }
  for (const std::string& key : keys) {
    Entry& entry = Touch(key);
    DropExpired(entry.failures, now, limits_.window_s);
    ++entry.in_flight;
  }
  ++checks_in_flight_;
  admission.attempt.emplace(Attempt(this, keys));
  return admission;
}

void LoginLimiter::Resolve(const std::vector<std::string>& keys,
                           std::optional<std::int64_t> failed_at, bool forget_first) {
  const std::lock_guard<std::mutex> lock(mutex_);
  --checks_in_flight_;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const auto found = index_.find(keys[i]);
    if (found == index_.end()) continue;  // not evicted while in flight; defensive only
    const Lru::iterator entry = found->second;
    --entry->in_flight;
    if (forget_first && i == 0) entry->failures.clear();
    if (failed_at) {
      std::vector<std::int64_t>& failures =
          entry->failures;  // sorted, even if the clock steps back
      failures.insert(std::upper_bound(failures.begin(), failures.end(), *failed_at), *failed_at);
      lru_.splice(lru_.end(), lru_, entry);
    } else if (entry->failures.empty() && entry->in_flight == 0) {
      index_.erase(entry->key);
      lru_.erase(entry);
    }
  }
}

std::int64_t LoginLimiter::BlockedFor(const std::string& key, std::int64_t now) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto found = index_.find(key);
  return found == index_.end() ? 0 : WaitOf(*found->second, now);
}

std::size_t LoginLimiter::tracked_keys() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return index_.size();
}

}  // namespace rio10
