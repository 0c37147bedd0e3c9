// Prometheus metrics of the server (prometheus-cpp), served on --metrics-listen when given:
//   primesh_requests_total{method,code}, primesh_request_duration_seconds{method}
//   primesh_jobs{state}, primesh_queue_depth, primesh_stage_duration_seconds{stage}
//   primesh_upload_bytes_total
// The prometheus headers stay in metrics.cc.
#ifndef PRIMESH_SERVER_METRICS_H_
#define PRIMESH_SERVER_METRICS_H_

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "absl/status/status.h"

namespace primesh::server {

class Metrics {
 public:
  Metrics();
  ~Metrics();

  // Serves /metrics on `address` ("127.0.0.1:9090"); kUnavailable when it cannot bind.
  absl::Status Serve(const std::string& address);

  void RecordRequest(std::string_view method, std::string_view code, double seconds);
  // Moves one job from state `from` to `to` (empty `from` for a new job, empty `to` for a
  // deleted one).
  void JobMoved(std::string_view from, std::string_view to);
  void SetJobs(std::string_view state, int64_t count);
  void SetQueueDepth(int64_t depth);
  void ObserveStage(std::string_view stage, double seconds);
  void AddUploadBytes(int64_t bytes);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace primesh::server

#endif  // PRIMESH_SERVER_METRICS_H_
