#include "server/http/metrics.hpp"

#include <cstdio>
#include <string_view>

namespace traverse::server {

namespace {

// Label values come from a fixed set: a method or status a client invents is counted, not kept
// (every distinct label set is a series held for good, and /metrics lists them all).
std::string_view method_label(std::string_view method) {
  for (std::string_view known : {"GET", "HEAD", "POST", "PUT", "DELETE", "OPTIONS", "PATCH"})
    if (method == known) return known;
  return "other";
}

std::string status_label(int status) {
  return status >= 100 && status <= 599 ? std::to_string(status) : "other";
}

}  // namespace

void Metrics::request(const std::string& method, const std::string& route, int status, double ms) {
  std::lock_guard lock(mu_);
  ++requests_["method=\"" + std::string(method_label(method)) + "\",route=\"" + route +
              "\",status=\"" + status_label(status) + "\""];
  std::size_t b = 0;
  while (b < kBucketsMs.size() && ms > kBucketsMs[b]) ++b;
  ++latency_[b];
  latency_sum_ms_ += ms;
  ++latency_count_;
}

void Metrics::job(bool ok, double seconds) {
  std::lock_guard lock(mu_);
  (ok ? jobs_ok_ : jobs_failed_) += 1;
  job_seconds_ += seconds;
}

std::string Metrics::render(const db::JobCounts& jobs, int live_sessions) const {
  std::lock_guard lock(mu_);
  std::string out;
  char line[1024];
  out += "# HELP traverse_http_requests_total HTTP requests answered.\n";
  out += "# TYPE traverse_http_requests_total counter\n";
  for (const auto& [labels, n] : requests_)
    out += "traverse_http_requests_total{" + labels + "} " + std::to_string(n) + "\n";
  out +=
      "# HELP traverse_http_request_duration_seconds Time from the request's headers to its "
      "response being ready.\n";
  out += "# TYPE traverse_http_request_duration_seconds histogram\n";
  long cumulative = 0;
  for (std::size_t b = 0; b < kBucketsMs.size(); ++b) {
    cumulative += latency_[b];
    std::snprintf(line, sizeof line,
                  "traverse_http_request_duration_seconds_bucket{le=\"%g\"} %ld\n",
                  kBucketsMs[b] / 1000, cumulative);
    out += line;
  }
  cumulative += latency_[kBucketsMs.size()];
  std::snprintf(line, sizeof line,
                "traverse_http_request_duration_seconds_bucket{le=\"+Inf\"} %ld\n"
                "traverse_http_request_duration_seconds_sum %.6f\n"
                "traverse_http_request_duration_seconds_count %ld\n",
                cumulative, latency_sum_ms_ / 1000, latency_count_);
  out += line;
  std::snprintf(line, sizeof line,
                "# HELP traverse_jobs_total Reconstruction jobs finished since start.\n"
                "# TYPE traverse_jobs_total counter\n"
                "traverse_jobs_total{result=\"done\"} %ld\n"
                "traverse_jobs_total{result=\"failed\"} %ld\n"
                "# HELP traverse_job_seconds_total Time spent in reconstruction jobs.\n"
                "# TYPE traverse_job_seconds_total counter\n"
                "traverse_job_seconds_total %.6f\n",
                jobs_ok_, jobs_failed_, job_seconds_);
  out += line;
  std::snprintf(line, sizeof line,
                "# HELP traverse_jobs Jobs in the store by status.\n"
                "# TYPE traverse_jobs gauge\n"
                "traverse_jobs{status=\"queued\"} %d\n"
                "traverse_jobs{status=\"processing\"} %d\n"
                "traverse_jobs{status=\"done\"} %d\n"
                "traverse_jobs{status=\"failed\"} %d\n"
                "# HELP traverse_queue_depth Jobs waiting for a worker.\n"
                "# TYPE traverse_queue_depth gauge\n"
                "traverse_queue_depth %d\n"
                "# HELP traverse_live_sessions Sensor Logger push sessions still open.\n"
                "# TYPE traverse_live_sessions gauge\n"
                "traverse_live_sessions %d\n",
                jobs.queued, jobs.processing, jobs.done, jobs.failed, jobs.queued, live_sessions);
  out += line;
  return out;
}

}  // namespace traverse::server
