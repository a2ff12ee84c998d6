#include "server/board_cache.h"

#include <exception>
#include <string>

#include "metrics/base/gzip.h"

namespace rio10 {
namespace {

using Clock = std::chrono::steady_clock;

constexpr auto kRequestPathMaxAge = std::chrono::seconds(1);

// `build(key)`; an exception becomes an error (nothing may escape the refresher).
Expected<std::string> BuildSafely(const BoardCache::Builder& build, const std::string& key) {
  try {
    return build(key);
  } catch (const std::exception& e) {
    return Error{std::string("the leaderboard could not be built: ") + e.what()};
  }
}

}  // namespace

BoardCache::~BoardCache() { Stop(); }

void BoardCache::Start(Builder build, Fingerprint fingerprint,
                       const std::vector<std::string>& initial_keys, Options options) {
  build_ = std::move(build);
  fingerprint_ = std::move(fingerprint);
  options_ = std::move(options);
  if (options_.on_request_path) {
    const std::lock_guard<std::mutex> lock(mutex_);
    started_ = true;
    return;
  }
  // The fingerprint first: a change during the first build is seen by the first poll.
  std::string fingerprint_now;
  if (fingerprint_) {
    Expected<std::string> taken = fingerprint_();
    if (taken.ok()) fingerprint_now = *taken;
  }
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const std::string& key : initial_keys) entries_[key];
  }
  for (const std::string& key : initial_keys) Build(key);
  const std::lock_guard<std::mutex> lock(mutex_);
  started_ = true;
  refresher_ = std::thread([this, fingerprint_now] {
    std::string last = fingerprint_now;
    RefreshLoop(last);
  });
}

void BoardCache::Stop() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  if (refresher_.joinable()) refresher_.join();
}

Expected<std::shared_ptr<const BoardCache::Answer>> BoardCache::Get(const std::string& key) {
  if (options_.on_request_path) return GetOnRequestPath(key);
  std::unique_lock<std::mutex> lock(mutex_);
  if (!started_ || stopping_) return Error{"the leaderboard is not being served"};
  auto found = entries_.find(key);
  if (found == entries_.end()) {
    found = entries_.emplace(key, Entry{}).first;
    found->second.first_round = rounds_started_ + 1;  // the next round builds it
    requested_ = true;
    changed_.notify_all();
  }
  Entry& entry = found->second;  // std::map: stays valid while the lock is released
  if (!entry.answer && entry.error.empty()) {
    const std::uint64_t first_round = entry.first_round;
    changed_.wait_for(lock, options_.first_build_wait,
                      [&] { return stopping_ || entry.answer || rounds_done_ >= first_round; });
  }
  if (entry.answer) return entry.answer;
  return Error{entry.error.empty() ? "the leaderboard is not built yet; try again in a moment"
                                   : entry.error};
}

void BoardCache::Invalidate() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (options_.on_request_path) {
    entries_.clear();
    ++generation_;
    changed_.notify_all();
    return;
  }
  if (!started_ || stopping_) return;
  const std::uint64_t target = rounds_started_ + 1;  // a round in progress may predate the edit
  requested_ = true;
  changed_.notify_all();
  changed_.wait_for(lock, options_.invalidate_wait,
                    [&] { return stopping_ || rounds_done_ >= target; });
}

std::uint64_t BoardCache::refreshes() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return rounds_done_;
}

void BoardCache::RefreshLoop(std::string last_fingerprint) {
  std::string last_fingerprint_error;
  Clock::time_point next_full = Clock::now() + options_.full_refresh_interval;
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    changed_.wait_for(lock, options_.poll_interval, [&] { return stopping_ || requested_; });
    if (stopping_) break;
    bool due = requested_ || Clock::now() >= next_full;
    lock.unlock();
    Expected<std::string> fingerprint =
        fingerprint_ ? fingerprint_() : Expected<std::string>(last_fingerprint);
    if (!fingerprint.ok()) {
      if (fingerprint.message() != last_fingerprint_error) {
        Log("leaderboard refresh: cannot check for changes: " + fingerprint.message());
      }
      last_fingerprint_error = fingerprint.message();
    } else {
      last_fingerprint_error.clear();
      due = due || *fingerprint != last_fingerprint;
    }
    lock.lock();
    if (!due) continue;
    requested_ = false;
    ++rounds_started_;
    std::vector<std::string> keys;
    for (const auto& [key, entry] : entries_) keys.push_back(key);
    lock.unlock();
    for (const std::string& key : keys) Build(key);
    if (fingerprint.ok()) last_fingerprint = *fingerprint;
    next_full = Clock::now() + options_.full_refresh_interval;
    lock.lock();
    ++rounds_done_;
    changed_.notify_all();
  }
}

void BoardCache::Build(const std::string& key) {
  const Expected<std::string> body = BuildSafely(build_, key);
  std::shared_ptr<const Answer> answer;
  if (body.ok()) answer = std::make_shared<const Answer>(Answer{*body, Gzip(*body)});
  const std::lock_guard<std::mutex> lock(mutex_);
  Entry& entry = entries_[key];
  if (answer) {
    entry.answer = std::move(answer);
    entry.error.clear();
    entry.built = Clock::now();
    return;
  }
  entry.error = body.message();
  if (entry.answer) {
    const auto age_s =
        std::chrono::duration_cast<std::chrono::seconds>(Clock::now() - entry.built).count();
    Log("leaderboard " + key + ": the refresh failed (" + body.message() +
        "); still serving the board built " + std::to_string(age_s) + " s ago");
  } else {
    Log("leaderboard " + key + ": the build failed: " + body.message());
  }
}

void BoardCache::Log(const std::string& line) const {
  if (options_.log) options_.log(line);
}

// The cache as it was before the background refresh (kept for the benchmark's "before").
Expected<std::shared_ptr<const BoardCache::Answer>> BoardCache::GetOnRequestPath(
    const std::string& key) {
  const auto now = Clock::now();
  std::uint64_t generation = 0;
  bool owner = false;  // this request builds the cached answer
  {
    std::unique_lock<std::mutex> lock(mutex_);
    Entry* entry = &entries_[key];
    if (!entry->answer && entry->refreshing) {
      changed_.wait_for(lock, std::chrono::seconds(5), [&] {
        const auto found = entries_.find(key);
        return found == entries_.end() || !found->second.refreshing;
      });
      entry = &entries_[key];
    }
    if (entry->answer && (entry->refreshing || now - entry->built < kRequestPathMaxAge)) {
      return entry->answer;
    }
    if (!entry->refreshing) entry->refreshing = owner = true;
    generation = generation_;
  }
  const Expected<std::string> body = BuildSafely(build_, key);
  std::shared_ptr<const Answer> answer;
  if (body.ok()) answer = std::make_shared<const Answer>(Answer{*body, Gzip(*body)});
  if (owner) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (generation == generation_) {
      Entry& entry = entries_[key];
      entry.refreshing = false;
      if (answer) {
        entry.built = now;
        entry.answer = answer;
      }
    }
    changed_.notify_all();
  }
  if (!body.ok()) return body.error();
  return answer;
}

}  // namespace rio10
