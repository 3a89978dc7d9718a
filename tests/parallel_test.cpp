// core/parallel.h: every index exactly once, for any thread count; the first
// exception comes back to the caller; resolve_threads.
#include "core/parallel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

using namespace trusmesh;

TEST(Parallel, EveryIndexOnceAndTheSameResultForAnyThreadCount) {
  const size_t n = 1000;
  std::vector<std::uint64_t> want(n);
  for (size_t i = 0; i < n; ++i) want[i] = i * i + 7;
  for (int threads : {-1, 0, 1, 2, 3, 8, 2000}) {
    std::vector<std::uint64_t> out(n, 0);
    std::vector<std::atomic<int>> hits(n);
    std::mutex m;
    std::set<std::thread::id> ids;
    parallel_for(n, threads, [&](size_t i) {
      out[i] = i * i + 7;
      ++hits[i];
      std::lock_guard<std::mutex> lock(m);
      ids.insert(std::this_thread::get_id());
    });
    EXPECT_EQ(out, want) << threads << " threads";
    for (size_t i = 0; i < n; ++i) ASSERT_EQ(hits[i].load(), 1) << i << ", " << threads << " threads";
    EXPECT_LE(ids.size(), static_cast<size_t>(std::max(1, threads))) << threads << " threads";
    if (threads <= 1) {
      EXPECT_EQ(ids.count(std::this_thread::get_id()), 1u);  // runs on the caller's thread
    }
  }
  int calls = 0;
  parallel_for(0, 4, [&](size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(Parallel, TheFirstExceptionIsRethrownAfterAllThreadsStopped) {
  for (int threads : {1, 2, 4}) {
    std::atomic<int> ran{0};
    EXPECT_THROW(parallel_for(100, threads,
                              [&](size_t i) {
                                ++ran;
                                if (i == 10) throw std::runtime_error("job 10");
                              }),
                 std::runtime_error);
    EXPECT_GE(ran.load(), 11);  // indices are handed out in order
    if (threads == 1) {
      EXPECT_EQ(ran.load(), 11);  // and none after the error
    }
  }
}

TEST(Parallel, ResolveThreads) {
  EXPECT_EQ(resolve_threads(3), 3);
  EXPECT_GE(resolve_threads(0), 1);
  EXPECT_EQ(resolve_threads(0), resolve_threads(-5));
}
