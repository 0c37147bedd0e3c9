#include "primesh/core/run_context.h"

#include <atomic>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "primesh/core/parallel.h"

namespace primesh {
namespace {

using ::testing::ElementsAre;
using ::testing::Pair;

// Records every forwarded progress report.
struct ProgressLog {
  std::vector<std::pair<std::string, double>> calls;
  ProgressCallback Callback() {
    return [this](std::string_view stage, double f) { calls.emplace_back(std::string(stage), f); };
  }
};

TEST(RunContextTest, CheckIsOkForAFreshContext) {
  RunContext context;
  EXPECT_TRUE(context.Check().ok());
  EXPECT_FALSE(context.cancelled());
}

TEST(RunContextTest, CheckIsCancelledAfterCancel) {
  RunContext context;
  context.Cancel();
  EXPECT_TRUE(context.cancelled());
  EXPECT_EQ(context.Check().code(), absl::StatusCode::kCancelled);
  context.Cancel();  // idempotent
  EXPECT_EQ(context.Check().code(), absl::StatusCode::kCancelled);
}

TEST(RunContextTest, CancelFromAnotherThreadIsSeenByAWaitingThread) {
  RunContext context;
  absl::Status seen;
  std::thread waiter([&] {
    while (context.Check().ok()) std::this_thread::yield();
    seen = context.Check();
  });
  std::thread canceller([&] { context.Cancel(); });
  canceller.join();
  waiter.join();
  EXPECT_EQ(seen.code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(context.Check().code(), absl::StatusCode::kCancelled);
}

TEST(RunContextTest, CheckIsDeadlineExceededAfterAPastDeadline) {
  RunContext context({.deadline = absl::Now() - absl::Seconds(1)});
  EXPECT_EQ(context.Check().code(), absl::StatusCode::kDeadlineExceeded);
}

TEST(RunContextTest, CheckIsOkBeforeAFutureDeadline) {
  RunContext context({.deadline = absl::Now() + absl::Hours(1)});
  EXPECT_TRUE(context.Check().ok());
}

TEST(RunContextTest, ThreadsIsTheRequestedCount) {
  for (int threads : {1, 2, 3, 7}) {
    RunContext context({.threads = threads});
    EXPECT_EQ(context.threads(), threads);
    EXPECT_EQ(context.arena().max_concurrency(), threads);
  }
}

TEST(RunContextTest, ZeroThreadsMeansAtLeastOne) {
  RunContext context({.threads = 0});
  EXPECT_GE(context.threads(), 1);
  EXPECT_EQ(context.arena().max_concurrency(), context.threads());
}

TEST(RunContextTest, ReportProgressWithoutCallbackIsHarmless) {
  RunContext context;
  context.ReportProgress("stage", 0.5);
  EXPECT_TRUE(context.Check().ok());
}

TEST(RunContextTest, ReportProgressForwardsIncreasingAndDropsDecreasingFractions) {
  ProgressLog log;
  RunContext context({.progress = log.Callback()});
  context.ReportProgress("a", 0.1);
  context.ReportProgress("a", 0.3);
  context.ReportProgress("a", 0.2);  // dropped: backwards
  context.ReportProgress("a", 0.5);
  context.ReportProgress("b", 0.1);   // a new stage starts over
  context.ReportProgress("b", 0.05);  // dropped
  context.ReportProgress("b", 0.7);
  EXPECT_THAT(log.calls, ElementsAre(Pair("a", 0.1), Pair("a", 0.3), Pair("a", 0.5), Pair("b", 0.1),
                                     Pair("b", 0.7)));
}

TEST(RunContextTest, ReportProgressClampsToTheUnitInterval) {
  ProgressLog log;
  RunContext context({.progress = log.Callback()});
  context.ReportProgress("a", -0.5);
  context.ReportProgress("b", 1.5);
  context.ReportProgress("c", 0.25);
  context.ReportProgress("c", 3.0);
  context.ReportProgress("c", 2.0);  // clamps to 1, not above the last 1
  EXPECT_THAT(log.calls,
              ElementsAre(Pair("a", 0.0), Pair("b", 1.0), Pair("c", 0.25), Pair("c", 1.0)));
}

// A read-modify-write with a yield in between loses updates when two calls overlap.
void SlowIncrement(int& counter) {
  const int read = counter;
  std::this_thread::yield();
  counter = read + 1;
}

TEST(RunContextTest, CallbackIsNeverConcurrentInsideParallelFor) {
  constexpr size_t kReports = 4000;
  int calls = 0;  // deliberately not atomic
  std::atomic<int> active{0};
  std::atomic<int> max_active{0};
  RunContext context({.threads = 2, .progress = [&](std::string_view, double) {
                        const int now = active.fetch_add(1) + 1;
                        int seen = max_active.load();
                        while (now > seen && !max_active.compare_exchange_weak(seen, now)) {
                        }
                        SlowIncrement(calls);
                        active.fetch_sub(1);
                      }});
  // A distinct stage per report: every report is forwarded, so the count is known exactly.
  std::vector<std::string> stages(kReports);
  for (size_t i = 0; i < kReports; ++i) stages[i] = "stage" + std::to_string(i);
  ASSERT_TRUE(ParallelFor(context, kReports, 1, [&](size_t begin, size_t, size_t) {
                context.ReportProgress(stages[begin], 0.5);
              }).ok());
  EXPECT_EQ(calls, static_cast<int>(kReports));
  EXPECT_EQ(max_active.load(), 1);
}

TEST(RunContextTest, ConcurrentReportsOfOneStageArriveStrictlyIncreasing) {
  constexpr int kThreads = 4;
  constexpr int kPerThread = 2000;
  std::vector<double> received;  // not synchronised: relies on the callback's exclusion
  RunContext context({.progress = [&](std::string_view, double f) { received.push_back(f); }});
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 1; i <= kPerThread; ++i) {
        context.ReportProgress("s", static_cast<double>(i * kThreads + t) /
                                        static_cast<double>(kPerThread * kThreads + kThreads));
      }
    });
  }
  for (std::thread& t : threads) t.join();
  ASSERT_FALSE(received.empty());
  for (size_t i = 1; i < received.size(); ++i) EXPECT_LT(received[i - 1], received[i]) << i;
  // The largest fraction can never be dropped.
  EXPECT_DOUBLE_EQ(received.back(), static_cast<double>(kPerThread * kThreads + kThreads - 1) /
                                        static_cast<double>(kPerThread * kThreads + kThreads));
}

}  // namespace
}  // namespace primesh
