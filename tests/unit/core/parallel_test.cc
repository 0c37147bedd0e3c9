#include "primesh/core/parallel.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <tuple>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "primesh/core/random.h"
#include "primesh/core/run_context.h"

namespace primesh {
namespace {

using ::testing::Each;
using ::testing::ElementsAreArray;
using ::testing::Eq;

using ChunkRecord = std::tuple<size_t, size_t, size_t>;  // (chunk, begin, end)

// Every (chunk, begin, end) the loop called its body with, sorted by chunk.
std::vector<ChunkRecord> RecordChunks(int threads, size_t n, size_t grain) {
  RunContext context({.threads = threads});
  std::mutex mutex;
  std::vector<ChunkRecord> records;
  EXPECT_TRUE(ParallelFor(context, n, grain, [&](size_t begin, size_t end, size_t chunk) {
                std::lock_guard<std::mutex> lock(mutex);
                records.emplace_back(chunk, begin, end);
              }).ok());
  std::sort(records.begin(), records.end());
  return records;
}

TEST(ParallelForTest, VisitsEveryIndexExactlyOnce) {
  for (int threads : {1, 2}) {
    constexpr size_t kN = 10007;
    RunContext context({.threads = threads});
    std::vector<std::atomic<int>> visits(kN);
    ASSERT_TRUE(ParallelFor(context, kN, 64, [&](size_t begin, size_t end, size_t) {
                  for (size_t i = begin; i < end; ++i) visits[i].fetch_add(1);
                }).ok());
    for (size_t i = 0; i < kN; ++i) ASSERT_EQ(visits[i].load(), 1) << i << " threads " << threads;
  }
}

TEST(ParallelForTest, ChunksDependOnlyOnSizeAndGrain) {
  constexpr size_t kN = 1000, kGrain = 37;
  std::vector<ChunkRecord> expected;
  for (size_t c = 0; c * kGrain < kN; ++c) {
    expected.emplace_back(c, c * kGrain, std::min(kN, (c + 1) * kGrain));
  }
  EXPECT_THAT(RecordChunks(1, kN, kGrain), ElementsAreArray(expected));
  EXPECT_THAT(RecordChunks(2, kN, kGrain), ElementsAreArray(expected));
}

TEST(ParallelForTest, GrainLargerThanSizeGivesOneChunk) {
  EXPECT_THAT(RecordChunks(2, 5, 100), ElementsAreArray({ChunkRecord{0, 0, 5}}));
}

// Per-chunk sums of a chunk-keyed random stream.
std::vector<uint64_t> PerChunkRandom(int threads) {
  constexpr size_t kN = 5000, kGrain = 50;
  RunContext context({.threads = threads});
  std::vector<uint64_t> result((kN + kGrain - 1) / kGrain, 0);
  EXPECT_TRUE(ParallelFor(context, kN, kGrain, [&](size_t begin, size_t end, size_t chunk) {
                RandomStream rng(99, "parallel_test", chunk);
                uint64_t sum = 0;
                for (size_t i = begin; i < end; ++i) sum += rng.UniformIndex(1000) * i;
                result[chunk] = sum;
              }).ok());
  return result;
}

TEST(ParallelForTest, PerChunkRandomResultsDoNotDependOnThreadCount) {
  const std::vector<uint64_t> one = PerChunkRandom(1);
  EXPECT_EQ(one, PerChunkRandom(2));
  EXPECT_EQ(one, PerChunkRandom(0));
}

TEST(ParallelForTest, StopsEarlyWhenCancelledMidLoop) {
  for (int threads : {1, 2}) {
    constexpr size_t kChunks = 2000;
    RunContext context({.threads = threads});
    std::vector<std::atomic<int>> ran(kChunks);
    const absl::Status status = ParallelFor(context, kChunks, 1, [&](size_t, size_t, size_t chunk) {
      ran[chunk].fetch_add(1);
      if (chunk == 3) context.Cancel();
    });
    EXPECT_EQ(status.code(), absl::StatusCode::kCancelled) << "threads " << threads;
    EXPECT_EQ(ran[3].load(), 1);
    size_t total = 0;
    for (const std::atomic<int>& r : ran) total += r.load();
    EXPECT_LT(total, kChunks) << "threads " << threads;
  }
}

TEST(ParallelForTest, RunsNothingWhenCancelledBeforehand) {
  RunContext context({.threads = 2});
  context.Cancel();
  std::atomic<int> calls{0};
  const absl::Status status =
      ParallelFor(context, 100, 1, [&](size_t, size_t, size_t) { calls.fetch_add(1); });
  EXPECT_EQ(status.code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(calls.load(), 0);
}

TEST(ParallelForTest, RunsNothingAfterTheDeadline) {
  RunContext context({.threads = 2, .deadline = absl::Now() - absl::Seconds(1)});
  std::atomic<int> calls{0};
  const absl::Status status =
      ParallelFor(context, 100, 1, [&](size_t, size_t, size_t) { calls.fetch_add(1); });
  EXPECT_EQ(status.code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_EQ(calls.load(), 0);
}

TEST(ParallelForTest, ZeroGrainIsInvalid) {
  RunContext context;
  bool called = false;
  const absl::Status status =
      ParallelFor(context, 10, 0, [&](size_t, size_t, size_t) { called = true; });
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_FALSE(called);
}

TEST(ParallelForTest, EmptyRangeIsOk) {
  RunContext context;
  bool called = false;
  EXPECT_TRUE(ParallelFor(context, 0, 16, [&](size_t, size_t, size_t) { called = true; }).ok());
  EXPECT_FALSE(called);
}

TEST(ParallelForTest, EmptyRangeCompletesItsProgressSpan) {
  std::vector<double> fractions;
  RunContext context({.progress = [&](std::string_view, double f) { fractions.push_back(f); }});
  ASSERT_TRUE(ParallelFor(context, 0, 16, [](size_t, size_t, size_t) {},
                          {.stage = "s", .from = 0.25, .to = 0.5})
                  .ok());
  EXPECT_THAT(fractions, ElementsAreArray({0.5}));
}

TEST(ParallelForTest, ProgressMapsChunksOntoTheSpan) {
  std::vector<std::string> stages;
  std::vector<double> fractions;
  RunContext context({.threads = 1, .progress = [&](std::string_view stage, double f) {
                        stages.emplace_back(stage);
                        fractions.push_back(f);
                      }});
  ASSERT_TRUE(ParallelFor(context, 100, 10, [](size_t, size_t, size_t) {},
                          {.stage = "estimate", .from = 0.2, .to = 0.9})
                  .ok());
  ASSERT_EQ(fractions.size(), 10u);
  EXPECT_THAT(stages, Each(Eq("estimate")));
  for (size_t i = 0; i < fractions.size(); ++i) {
    EXPECT_NEAR(fractions[i], 0.2 + 0.7 * static_cast<double>(i + 1) / 10.0, 1e-12) << i;
  }
}

TEST(ParallelForTest, ProgressIncreasesAndEndsExactlyAtTo) {
  // 0.2 + (0.9 − 0.2) is not 0.9 in doubles: the end must be reported as `to` itself.
  std::vector<double> fractions;
  RunContext context(
      {.threads = 2, .progress = [&](std::string_view, double f) { fractions.push_back(f); }});
  ASSERT_TRUE(ParallelFor(context, 1000, 7, [](size_t, size_t, size_t) {},
                          {.stage = "s", .from = 0.2, .to = 0.9})
                  .ok());
  ASSERT_FALSE(fractions.empty());
  for (size_t i = 0; i < fractions.size(); ++i) {
    EXPECT_GT(fractions[i], 0.2);
    EXPECT_LE(fractions[i], 0.9);
    if (i > 0) {
      EXPECT_LT(fractions[i - 1], fractions[i]);
    }
  }
  EXPECT_EQ(fractions.back(), 0.9);
}

TEST(ParallelForTest, EmptyStageReportsNothing) {
  int calls = 0;
  RunContext context({.progress = [&](std::string_view, double) { ++calls; }});
  ASSERT_TRUE(ParallelFor(context, 100, 10, [](size_t, size_t, size_t) {}).ok());
  EXPECT_EQ(calls, 0);
}

// The largest number of bodies that ran at the same time.
int MaxConcurrentBodies(int threads) {
  RunContext context({.threads = threads});
  std::atomic<int> active{0}, max_active{0};
  EXPECT_TRUE(ParallelFor(context, 64, 1, [&](size_t, size_t, size_t) {
                const int now = active.fetch_add(1) + 1;
                int seen = max_active.load();
                while (now > seen && !max_active.compare_exchange_weak(seen, now)) {
                }
                // Long enough for other workers to enter if the arena let them.
                std::this_thread::sleep_for(std::chrono::microseconds(500));
                active.fetch_sub(1);
              }).ok());
  return max_active.load();
}

TEST(ParallelForTest, ArenaBoundsConcurrency) {
  EXPECT_EQ(MaxConcurrentBodies(1), 1);
  const int two = MaxConcurrentBodies(2);
  EXPECT_GE(two, 1);
  EXPECT_LE(two, 2);
}

TEST(ParallelForTest, NestedLoopsRunInTheSameArena) {
  RunContext context({.threads = 2});
  std::atomic<int> inner{0};
  ASSERT_TRUE(ParallelFor(context, 8, 1, [&](size_t, size_t, size_t) {
                EXPECT_TRUE(ParallelFor(context, 10, 3, [&](size_t begin, size_t end, size_t) {
                              inner.fetch_add(static_cast<int>(end - begin));
                            }).ok());
              }).ok());
  EXPECT_EQ(inner.load(), 80);
}

TEST(ParallelInvokeTest, RunsBothOnceWithOneThreadOrTwo) {
  for (int threads : {1, 2}) {
    RunContext context({.threads = threads});
    int first = 0, second = 0;
    ParallelInvoke(context, [&] { ++first; }, [&] { ++second; });
    EXPECT_EQ(first, 1);
    EXPECT_EQ(second, 1);
  }
}

TEST(ParallelInvokeTest, ALoopInsideRunsInTheSameArena) {
  RunContext context({.threads = 2});
  std::atomic<int> visited{0};
  bool other = false;
  ParallelInvoke(
      context, [&] { other = true; },
      [&] {
        EXPECT_TRUE(ParallelFor(context, 100, 7, [&](size_t begin, size_t end, size_t) {
                      visited.fetch_add(static_cast<int>(end - begin));
                    }).ok());
      });
  EXPECT_TRUE(other);
  EXPECT_EQ(visited.load(), 100);
}

}  // namespace
}  // namespace primesh
