#include "server/server_metrics.h"

#include <sstream>

#include "server/worker_pool.h"

namespace rio10 {

namespace {

// The label of a request method: one of the HTTP methods, else "other", so a client cannot
// inject label text or grow the series without bound.
std::string MethodLabel(const std::string& method) {
  for (const char* known : {"GET", "HEAD", "POST", "PUT", "PATCH", "DELETE", "OPTIONS"}) {
    if (method == known) return method;
  }
  return "other";
}

}  // namespace

void ServerCounters::CountRequest(const std::string& method, int status) {
  const int code = status >= 100 && status <= 599 ? status : 0;
  const std::lock_guard<std::mutex> lock(mutex_);
  ++requests_[{MethodLabel(method), code}];
}

void ServerCounters::CountUpload(bool accepted) { (accepted ? accepted_ : rejected_).fetch_add(1); }

std::string ServerCounters::Prometheus(
    const std::vector<std::pair<std::string, std::int64_t>>* submissions,
    const WorkerPool* workers) const {
  std::ostringstream out;
  out << "# HELP rio10_http_requests_total HTTP requests answered, by method and status.\n"
      << "# TYPE rio10_http_requests_total counter\n";
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [key, count] : requests_) {
      out << "rio10_http_requests_total{method=\"" << key.first << "\",code=\"" << key.second
          << "\"} " << count << "\n";
    }
  }
  out << "# HELP rio10_uploads_total Uploads by outcome.\n# TYPE rio10_uploads_total counter\n"
      << "rio10_uploads_total{outcome=\"accepted\"} " << accepted_.load() << "\n"
      << "rio10_uploads_total{outcome=\"rejected\"} " << rejected_.load() << "\n"
      << "# HELP rio10_upload_validate_seconds_total Time spent decoding and validating "
         "uploads.\n# TYPE rio10_upload_validate_seconds_total counter\n"
      << "rio10_upload_validate_seconds_total " << validate_us_.load() / 1e6 << "\n";
  if (submissions != nullptr) {
    out << "# HELP rio10_submissions Submissions by status (all processes).\n"
        << "# TYPE rio10_submissions gauge\n";
    for (const auto& [status, count] : *submissions) {
      out << "rio10_submissions{status=\"" << status << "\"} " << count << "\n";
    }
  }
  if (workers != nullptr) {
    out << "# HELP rio10_scoring_workers_busy In-process scoring threads at work.\n"
        << "# TYPE rio10_scoring_workers_busy gauge\n"
        << "rio10_scoring_workers_busy " << workers->busy() << "\n"
        << "# HELP rio10_jobs_total Jobs finished by the in-process workers.\n"
        << "# TYPE rio10_jobs_total counter\n"
        << "rio10_jobs_total{outcome=\"finished\"} " << workers->jobs_finished() << "\n"
        << "rio10_jobs_total{outcome=\"failed\"} " << workers->jobs_failed() << "\n";
  }
  return out.str();
}

}  // namespace rio10
