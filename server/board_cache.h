// Leaderboard answers built off the request path (stale-while-revalidate). A reader gets the
// last built answer of its key at once and never builds one: one background thread builds
// every known key at start, after Invalidate() (an edit through this server), when the
// board's fingerprint changes (polled: a result recorded by any process) and every
// full_refresh_interval regardless. A failed build keeps the last good answer and is logged.
// With `on_request_path` it behaves as it did before (the benchmark's "before"): a reader
// rebuilds an answer older than a second while the others get the previous one.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "metrics/base/expected.h"

namespace rio10 {

class BoardCache {
 public:
  struct Answer {
    std::string body;       // the JSON text
    std::string gzip_body;  // the same, gzip-compressed (empty if compression failed)
  };
  using Builder = std::function<Expected<std::string>(const std::string& key)>;
  // Text that changes whenever a board may have changed (cheap: polled).
  using Fingerprint = std::function<Expected<std::string>()>;
  struct Options {
    std::chrono::milliseconds poll_interval{250};
    std::chrono::milliseconds full_refresh_interval{5000};  // edits made outside this server
    // How long a reader of a key no build has finished yet waits for the refresher.
    std::chrono::milliseconds first_build_wait{10000};
    // How long Invalidate() waits for the refresh that shows the edit.
    std::chrono::milliseconds invalidate_wait{10000};
    std::function<void(const std::string& line)> log;  // failed builds; none: silent
    bool on_request_path = false;                      // the old behaviour (see above)
  };

  BoardCache() = default;
  ~BoardCache();  // Stop()
  BoardCache(const BoardCache&) = delete;
  BoardCache& operator=(const BoardCache&) = delete;

  // Builds `initial_keys` on the caller's thread (the first build at start-up; a failure is
  // logged, not returned) and starts the refresher.
  void Start(Builder build, Fingerprint fingerprint, const std::vector<std::string>& initial_keys,
             Options options);
  void Stop();

  // The last answer of `key`. A key never asked for joins the refreshed keys and its first
  // build by the refresher is awaited (up to first_build_wait); an error when no build of it
  // has succeeded yet.
  Expected<std::shared_ptr<const Answer>> Get(const std::string& key);
  // The board changed: refreshes every key soon and waits (up to invalidate_wait) until a
  // refresh that started after the call has finished, so the editor's next read shows it.
  void Invalidate();
  std::uint64_t refreshes() const;  // rounds finished (tests)

 private:
  struct Entry {
    std::shared_ptr<const Answer> answer;  // null until a build succeeded
    std::string error;                     // the last failed build's message
    std::chrono::steady_clock::time_point built;
    std::uint64_t first_round = 0;  // the refresh round that builds it first
    bool refreshing = false;        // on_request_path: a reader is building
  };
  void RefreshLoop(std::string last_fingerprint);
  void Build(const std::string& key);
  Expected<std::shared_ptr<const Answer>> GetOnRequestPath(const std::string& key);
  void Log(const std::string& line) const;

  Builder build_;
  Fingerprint fingerprint_;
  Options options_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::map<std::string, Entry> entries_;
  bool started_ = false;
  bool stopping_ = false;
  bool requested_ = false;  // a round is due
  std::uint64_t rounds_started_ = 0;
  std::uint64_t rounds_done_ = 0;
  std::uint64_t generation_ = 0;  // on_request_path: bumped by Invalidate
  std::thread refresher_;
};

}  // namespace rio10
