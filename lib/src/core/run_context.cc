#include "primesh/core/run_context.h"

#include <algorithm>
#include <thread>

namespace primesh {

RunContext::RunContext(RunContextOptions options)
    : threads_(options.threads > 0
                   ? options.threads
                   : std::max(1, static_cast<int>(std::thread::hardware_concurrency()))),
      progress_(std::move(options.progress)),
      deadline_(options.deadline),
      arena_(std::make_unique<tbb::task_arena>(threads_)) {}

RunContext::~RunContext() = default;

absl::Status RunContext::Check() const {
  if (cancelled()) return absl::CancelledError("the job was cancelled");
  if (deadline_ != absl::InfiniteFuture() && absl::Now() > deadline_) {
    return absl::DeadlineExceededError("the job ran past its deadline");
  }
  return absl::OkStatus();
}

void RunContext::ReportProgress(std::string_view stage, double fraction) {
  if (!progress_) return;
  fraction = std::clamp(fraction, 0.0, 1.0);
  std::lock_guard<std::mutex> lock(progress_mutex_);
  if (stage == last_stage_ && fraction <= last_fraction_) return;
  if (stage != last_stage_) last_stage_ = std::string(stage);
  last_fraction_ = fraction;
  progress_(stage, fraction);
}

}  // namespace primesh
