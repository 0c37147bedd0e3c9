#include "server/metrics.h"

#include <map>
#include <mutex>

#include "absl/strings/str_cat.h"
#include "prometheus/counter.h"
#include "prometheus/exposer.h"
#include "prometheus/family.h"
#include "prometheus/gauge.h"
#include "prometheus/histogram.h"
#include "prometheus/registry.h"

namespace primesh::server {

struct Metrics::Impl {
  std::shared_ptr<prometheus::Registry> registry = std::make_shared<prometheus::Registry>();
  prometheus::Family<prometheus::Counter>& requests =
      prometheus::BuildCounter()
          .Name("primesh_requests_total")
          .Help("gRPC requests by method and status code")
          .Register(*registry);
  prometheus::Family<prometheus::Histogram>& latency = prometheus::BuildHistogram()
                                                           .Name("primesh_request_duration_seconds")
                                                           .Help("gRPC request latency by method")
                                                           .Register(*registry);
  prometheus::Family<prometheus::Gauge>& jobs =
      prometheus::BuildGauge().Name("primesh_jobs").Help("Jobs by state").Register(*registry);
  prometheus::Gauge& queue_depth = prometheus::BuildGauge()
                                       .Name("primesh_queue_depth")
                                       .Help("Jobs waiting for a worker")
                                       .Register(*registry)
                                       .Add({});
  prometheus::Family<prometheus::Histogram>& stages = prometheus::BuildHistogram()
                                                          .Name("primesh_stage_duration_seconds")
                                                          .Help("Pipeline stage durations")
                                                          .Register(*registry);
  prometheus::Counter& upload_bytes = prometheus::BuildCounter()
                                          .Name("primesh_upload_bytes_total")
                                          .Help("Upload bytes stored")
                                          .Register(*registry)
                                          .Add({});
  std::unique_ptr<prometheus::Exposer> exposer;
  std::mutex mutex;  // prometheus-cpp's Family::Add is thread-safe; the bucket map is ours
};

namespace {

const prometheus::Histogram::BucketBoundaries& LatencyBuckets() {
  static const auto* b = new prometheus::Histogram::BucketBoundaries{
      0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60};
  return *b;
}

const prometheus::Histogram::BucketBoundaries& StageBuckets() {
  static const auto* b = new prometheus::Histogram::BucketBoundaries{
      0.01, 0.03, 0.1, 0.3, 1, 3, 10, 30, 100, 300, 1000, 3000};
  return *b;
}

}  // namespace

Metrics::Metrics() : impl_(std::make_unique<Impl>()) {}
Metrics::~Metrics() = default;

absl::Status Metrics::Serve(const std::string& address) {
  try {
    impl_->exposer = std::make_unique<prometheus::Exposer>(address);
  } catch (const std::exception& e) {
    return absl::UnavailableError(absl::StrCat("--metrics-listen ", address, ": ", e.what()));
  }
  impl_->exposer->RegisterCollectable(impl_->registry);
  return absl::OkStatus();
}

void Metrics::RecordRequest(std::string_view method, std::string_view code, double seconds) {
  impl_->requests.Add({{"method", std::string(method)}, {"code", std::string(code)}}).Increment();
  impl_->latency.Add({{"method", std::string(method)}}, LatencyBuckets()).Observe(seconds);
}

void Metrics::JobMoved(std::string_view from, std::string_view to) {
  if (!from.empty()) impl_->jobs.Add({{"state", std::string(from)}}).Decrement();
  if (!to.empty()) impl_->jobs.Add({{"state", std::string(to)}}).Increment();
}

void Metrics::SetJobs(std::string_view state, int64_t count) {
  impl_->jobs.Add({{"state", std::string(state)}}).Set(static_cast<double>(count));
}

void Metrics::SetQueueDepth(int64_t depth) { impl_->queue_depth.Set(static_cast<double>(depth)); }

void Metrics::ObserveStage(std::string_view stage, double seconds) {
  impl_->stages.Add({{"stage", std::string(stage)}}, StageBuckets()).Observe(seconds);
}

void Metrics::AddUploadBytes(int64_t bytes) {
  impl_->upload_bytes.Increment(static_cast<double>(bytes));
}

}  // namespace primesh::server
