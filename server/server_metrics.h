// The counters behind /metrics (docs/API.md, "/healthz and /metrics") and their Prometheus
// text (format 0.0.4).
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace rio10 {

class WorkerPool;

class ServerCounters {
 public:
  void CountRequest(const std::string& method, int status);
  void CountUpload(bool accepted);
  void AddValidateMicroseconds(std::int64_t us) { validate_us_.fetch_add(us); }

  // `submissions`: counts per status from the database; `workers`: the in-process pool.
  std::string Prometheus(const std::vector<std::pair<std::string, std::int64_t>>* submissions,
                         const WorkerPool* workers) const;

 private:
  mutable std::mutex mutex_;
  std::map<std::pair<std::string, int>, std::int64_t> requests_;  // (method, status)
  std::atomic<std::int64_t> accepted_{0};
  std::atomic<std::int64_t> rejected_{0};
  std::atomic<std::int64_t> validate_us_{0};
};

}  // namespace rio10
