#pragma once
// Counters for GET /metrics (Prometheus text exposition format 0.0.4).
#include <array>
#include <atomic>
#include <map>
#include <mutex>
#include <string>

#include "db/job_queue.hpp"

namespace traverse::server {

class Metrics {
 public:
  // route: a fixed label ("sessions", "trajectory", …), never the raw path (bounded cardinality).
  void request(const std::string& method, const std::string& route, int status, double ms);
  void job(bool ok, double seconds);
  std::string render(const db::JobCounts& jobs, int live_sessions) const;

 private:
  static constexpr std::array<double, 10> kBucketsMs = {1, 2, 5, 10, 20, 50, 100, 250, 1000, 5000};
  mutable std::mutex mu_;
  std::map<std::string, long> requests_;  // label set → count
  std::array<long, kBucketsMs.size() + 1> latency_{};
  double latency_sum_ms_ = 0;
  long latency_count_ = 0;
  long jobs_ok_ = 0, jobs_failed_ = 0;
  double job_seconds_ = 0;
};

}  // namespace traverse::server
