// Data-parallel loops for every stage: oneTBB work stealing inside the job's task arena, so that a
// job never uses more than `RunContext::threads()` threads when several jobs share a machine.
//
//   PRIMESH_RETURN_IF_ERROR(ParallelFor(context, cloud.size(), 4096,
//       [&](size_t begin, size_t end, size_t chunk) {
//         RandomStream rng(options.seed, "detect", chunk);  // the same stream for any thread count
//         for (size_t i = begin; i < end; ++i) Work(i, rng);
//       },
//       {.stage = "estimate", .from = 0.0, .to = 0.5}));
#ifndef PRIMESH_CORE_PARALLEL_H_
#define PRIMESH_CORE_PARALLEL_H_

#include <cstddef>
#include <string_view>

#include "absl/functional/function_ref.h"
#include "absl/status/status.h"
#include "primesh/core/run_context.h"

namespace primesh {

// Where a loop's completion is reported: chunk completion maps linearly onto [from, to] of
// `stage`. An empty stage reports nothing.
struct ProgressSpan {
  std::string_view stage;
  double from = 0.0;
  double to = 1.0;
};

// Calls body(begin, end, chunk) for the chunks [chunk·grain, min(n, (chunk+1)·grain)) of [0, n),
// in parallel on the context's arena. Chunk boundaries depend only on n and grain, never on the
// thread count, so per-chunk random streams and per-chunk results are deterministic.
// Checks the context before each chunk; returns its status (kCancelled, kDeadlineExceeded) when
// it stopped early, in which case some chunks have not run. `grain` must be positive.
absl::Status ParallelFor(RunContext& context, size_t n, size_t grain,
                         absl::FunctionRef<void(size_t begin, size_t end, size_t chunk)> body,
                         ProgressSpan progress = {});

// Runs `first` and `second` concurrently on the context's arena (one after the other when it has
// one thread) and returns when both are done: two independent steps, such as a serial pass beside
// a ParallelFor, whose threads then share the work. They must not write what the other reads.
void ParallelInvoke(RunContext& context, absl::FunctionRef<void()> first,
                    absl::FunctionRef<void()> second);

}  // namespace primesh

#endif  // PRIMESH_CORE_PARALLEL_H_
