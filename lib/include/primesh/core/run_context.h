// The context one job runs in: its thread budget, its progress sink, its cancellation flag and
// its deadline. Every stage takes a `RunContext&` and checks it once per chunk of work.
//
//   primesh::RunContext context({.threads = 2,
//                                .progress = [](std::string_view stage, double f) {
//                                  std::cerr << stage << " " << f << "\n";
//                                }});
//   std::thread watchdog([&] { Sleep(); context.Cancel(); });
//   absl::StatusOr<Estimates> e = Estimate(cloud, options, context);  // kCancelled if cancelled
#ifndef PRIMESH_CORE_RUN_CONTEXT_H_
#define PRIMESH_CORE_RUN_CONTEXT_H_

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "oneapi/tbb/task_arena.h"

namespace primesh {

// Receives the name of the running stage and the fraction of it that is done, in [0, 1].
// Called from worker threads, but never concurrently with itself.
using ProgressCallback = std::function<void(std::string_view stage, double fraction)>;

struct RunContextOptions {
  // Worker threads this job may use; 0 = every hardware thread.
  int threads = 0;
  // Where progress goes; empty = nowhere.
  ProgressCallback progress = nullptr;
  // After this instant the job ends with kDeadlineExceeded.
  absl::Time deadline = absl::InfiniteFuture();
};

class RunContext {
 public:
  explicit RunContext(RunContextOptions options = {});
  ~RunContext();
  RunContext(const RunContext&) = delete;
  RunContext& operator=(const RunContext&) = delete;

  // Asks the job to stop; thread-safe and idempotent. The running stage returns kCancelled at its
  // next check.
  void Cancel() { cancelled_.store(true, std::memory_order_relaxed); }
  bool cancelled() const { return cancelled_.load(std::memory_order_relaxed); }

  // OK, kCancelled after Cancel(), or kDeadlineExceeded after the deadline.
  absl::Status Check() const;

  // Reports `fraction` of `stage` done. Fractions of one stage only ever increase: a smaller value
  // than the last reported for the same stage is dropped, so that parallel chunks finishing out of
  // order never move a progress bar backwards.
  void ReportProgress(std::string_view stage, double fraction);

  // The number of threads this job runs on (at least 1).
  int threads() const { return threads_; }

  // The oneTBB arena of `threads()` slots in which the job's parallel loops run.
  tbb::task_arena& arena() { return *arena_; }

 private:
  int threads_;
  ProgressCallback progress_;
  absl::Time deadline_;
  std::atomic<bool> cancelled_{false};
  std::unique_ptr<tbb::task_arena> arena_;
  std::mutex progress_mutex_;
  std::string last_stage_;
  double last_fraction_ = -1.0;
};

}  // namespace primesh

#endif  // PRIMESH_CORE_RUN_CONTEXT_H_
