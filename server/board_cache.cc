#include "server/board_cache.h"

#include <exception>
#include <string>

#include "metrics/base/gzip.h"

namespace rio10 {

Expected<BoardCache::Answer> BoardCache::Get(const std::string& key, const Builder& build) {
  const auto now = std::chrono::steady_clock::now();
  std::uint64_t generation = 0;
  bool owner = false;  // this request builds the cached answer
  {
    std::unique_lock<std::mutex> lock(mutex_);
    Entry* entry = &entries_[key];
    if (entry->answer.body.empty() && entry->refreshing) {
      built_.wait_for(lock, std::chrono::seconds(5), [&] {
        const auto found = entries_.find(key);
        return found == entries_.end() || !found->second.refreshing;
      });
      entry = &entries_[key];
    }
    if (!entry->answer.body.empty() && (entry->refreshing || now - entry->built < max_age_)) {
      return entry->answer;
    }
    if (!entry->refreshing) entry->refreshing = owner = true;
    generation = generation_;
  }
  Expected<std::string> body = Error{"the leaderboard could not be built"};
  try {
    body = build();
  } catch (const std::exception& e) {  // the entry must not stay "refreshing" for the others
    body = Error{std::string("the leaderboard could not be built: ") + e.what()};
  }
  Answer answer;
  if (body.ok()) answer = {*body, Gzip(*body)};
  if (owner) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (generation == generation_) {
      Entry& entry = entries_[key];
      entry.refreshing = false;
      if (body.ok()) {
        entry.built = now;
        entry.answer = answer;
      }
    }
    built_.notify_all();
  }
  if (!body.ok()) return body.error();
  return answer;
}

void BoardCache::Invalidate() {
  const std::lock_guard<std::mutex> lock(mutex_);
  entries_.clear();
  ++generation_;
  built_.notify_all();
}

}  // namespace rio10
