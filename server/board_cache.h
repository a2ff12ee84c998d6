// Leaderboard answers cached for a second per key (split and sort). One request rebuilds an
// expired answer while the others keep getting the previous one, and requests that find no
// answer yet wait for the one being built: concurrent readers never rebuild in parallel.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>

#include "metrics/base/expected.h"

namespace rio10 {

class BoardCache {
 public:
  struct Answer {
    std::string body;       // the JSON text
    std::string gzip_body;  // the same, gzip-compressed (empty if compression failed)
  };
  using Builder = std::function<Expected<std::string>()>;

  explicit BoardCache(std::chrono::steady_clock::duration max_age = std::chrono::seconds(1))
      : max_age_(max_age) {}

  // The cached answer of `key`, or a new one from `build` (a failure is not cached).
  Expected<Answer> Get(const std::string& key, const Builder& build);
  // Drops every answer (after an edit); a build in progress is not stored.
  void Invalidate();

 private:
  struct Entry {
    std::chrono::steady_clock::time_point built;
    Answer answer;            // body empty until built
    bool refreshing = false;  // a request is building a new body
  };
  const std::chrono::steady_clock::duration max_age_;
  std::mutex mutex_;
  std::condition_variable built_;
  std::map<std::string, Entry> entries_;
  std::uint64_t generation_ = 0;  // bumped by Invalidate
};

}  // namespace rio10
