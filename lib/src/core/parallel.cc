#include "primesh/core/parallel.h"

#include <algorithm>
#include <atomic>

#include "oneapi/tbb/blocked_range.h"
#include "oneapi/tbb/parallel_for.h"
#include "oneapi/tbb/parallel_invoke.h"

namespace primesh {

absl::Status ParallelFor(RunContext& context, size_t n, size_t grain,
                         absl::FunctionRef<void(size_t begin, size_t end, size_t chunk)> body,
                         ProgressSpan progress) {
  if (grain == 0) return absl::InvalidArgumentError("ParallelFor: grain must be positive");
  const size_t chunks = (n + grain - 1) / grain;
  std::atomic<size_t> done{0};
  std::atomic<bool> stopped{false};
  auto report = [&](size_t finished) {
    if (progress.stage.empty()) return;
    // The last chunk reports `to` itself: from + (to − from)·1 can miss it by an ulp.
    double fraction = progress.to;
    if (finished < chunks) {
      fraction = progress.from + (progress.to - progress.from) * static_cast<double>(finished) /
                                     static_cast<double>(chunks);
    }
    context.ReportProgress(progress.stage, fraction);
  };
  auto run_chunk = [&](size_t chunk) {
    if (stopped.load(std::memory_order_relaxed)) return;
    if (!context.Check().ok()) {
      stopped.store(true, std::memory_order_relaxed);
      return;
    }
    const size_t begin = chunk * grain;
    body(begin, std::min(n, begin + grain), chunk);
    report(done.fetch_add(1, std::memory_order_relaxed) + 1);
  };
  // An empty loop is complete at once.
  if (chunks == 0) report(0);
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

void ParallelInvoke(RunContext& context, absl::FunctionRef<void()> first,
                    absl::FunctionRef<void()> second) {
  context.arena().execute([&] { tbb::parallel_invoke([&] { first(); }, [&] { second(); }); });
}

}  // namespace primesh
