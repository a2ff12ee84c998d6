// Sign-in attempts per key (an account name, a remote address) in a sliding window, and the
// password checks running server-wide. An attempt takes its slot atomically before the
// password is checked (failures plus attempts in flight count against the limit), so parallel
// requests cannot run more checks than the limit; a check alone inserts nothing, and the table
// keeps at most `max_keys` keys (the least recently used are dropped first).
#pragma once

#include <cstddef>
#include <cstdint>
#include <list>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace rio10 {

struct LoginLimits {
  int max_failures = 5;  // per key in the window
  int window_s = 900;
  std::size_t max_keys = 100'000;  // about 250 bytes each
  int max_checks_in_flight = 4;    // server-wide (an argon2id check holds 64 MiB)
};

class LoginLimiter {
 public:
  // One admitted attempt: its slot in every key and in the server-wide count, held until
  // Failed or Succeeded; a dropped attempt (a database error) gives its slots back uncounted.
  class Attempt {
   public:
    Attempt(Attempt&& other) noexcept;
    Attempt& operator=(Attempt&&) = delete;
    Attempt(const Attempt&) = delete;
    ~Attempt();
    // Counts a failure at `now` for every key.
    void Failed(std::int64_t now);
    // Forgets the failures of the first key (the account); the others (an address guessing
    // across accounts) stay counted.
    void Succeeded();

   private:
    friend class LoginLimiter;
    Attempt(LoginLimiter* limiter, std::vector<std::string> keys)
        : limiter_(limiter), keys_(std::move(keys)) {}
    LoginLimiter* limiter_;  // null once resolved or moved from
    std::vector<std::string> keys_;
  };

  struct Admission {
    std::optional<Attempt> attempt;  // set when admitted
    bool busy = false;               // refused: max_checks_in_flight checks are running
    std::int64_t retry_after_s = 0;  // when refused
  };

  explicit LoginLimiter(const LoginLimits& limits) : limits_(limits) {}

  // Admits an attempt for all `keys` at `now`, or says how long to wait: a key is blocked
  // while its failures in the window plus its attempts in flight reach max_failures. A
  // refusal inserts no key.
  Admission Admit(const std::vector<std::string>& keys, std::int64_t now);
  // Seconds to wait before `key` may try again (0: it may); inserts nothing.
  std::int64_t BlockedFor(const std::string& key, std::int64_t now) const;
  std::size_t tracked_keys() const;

 private:
  struct Entry {
    std::string key;
    std::vector<std::int64_t> failures;  // in the window, oldest first
    int in_flight = 0;
  };
  using Lru = std::list<Entry>;  // least recently used first

  std::int64_t WaitOf(const Entry& entry, std::int64_t now) const;
  Entry& Touch(const std::string& key);
  void DropIfIdle(Lru::iterator entry, std::int64_t now);
  void Resolve(const std::vector<std::string>& keys, std::optional<std::int64_t> failed_at,
               bool forget_first);

  const LoginLimits limits_;
  mutable std::mutex mutex_;
  Lru lru_;
  std::unordered_map<std::string_view, Lru::iterator> index_;  // views of Entry::key
  int checks_in_flight_ = 0;
};

}  // namespace rio10
