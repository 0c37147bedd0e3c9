#include "primesh/core/parallel.h"

#include <atomic>

#include "oneapi/tbb/blocked_range.h"
#include "oneapi/tbb/parallel_for.h"

namespace primesh {

absl::Status ParallelFor(RunContext& context, size_t n, size_t grain,
                         absl::FunctionRef<void(size_t begin, size_t end, size_t chunk)> body,
                         ProgressSpan progress) {
  if (grain == 0) return absl::InvalidArgumentError("ParallelFor: grain must be positive");
  const size_t chunks = (n + grain - 1) / grain;
  std::atomic<size_t> done{0};
  std::atomic<bool> stopped{false};
  auto run_chunk = [&](size_t chunk) {
    if (stopped.load(std::memory_order_relaxed)) return;
    if (!context.Check().ok()) {
      stopped.store(true, std::memory_order_relaxed);
      return;
    }
    const size_t begin = chunk * grain;
    body(begin, std::min(n, begin + grain), chunk);
    const size_t finished = done.fetch_add(1, std::memory_order_relaxed) + 1;
    if (!progress.stage.empty()) {
      const double f = static_cast<double>(finished) / static_cast<double>(chunks);
      context.ReportProgress(progress.stage, progress.from + (progress.to - progress.from) * f);
    }
  };
  context.arena().execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, chunks, 1),
        [&](const tbb::blocked_range<size_t>& r) {
          for (size_t c = r.begin(); c != r.end(); ++c) run_chunk(c);
        },
        tbb::simple_partitioner());
  });
  return context.Check();
}

}  // namespace primesh
