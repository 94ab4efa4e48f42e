// WorkQueue on one process (the MPI path is tests/cli/mpi.sh): every item dealt exactly once
// among the threads, every result handed to on_result on the main thread, stop() ends the
// dealing with the items in flight still recorded.
#include "core/work_queue.h"

#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace nerp::dist {
namespace {

// Runs `threads` workers that take items until next() says none (or until `stop_after` items
// were taken in all, then stop()), each finishing an item with its number as the result.
std::vector<std::string> run_queue(std::size_t items, int threads, std::size_t stop_after,
                                   std::thread::id* on_result_thread = nullptr) {
  WorkQueue q(items);
  std::atomic<std::size_t> taken{0};
  std::atomic<int> returned{0};
  std::vector<std::thread> pool;
  for (int k = 0; k < threads; ++k)
    pool.emplace_back([&] {
      while (const std::optional<std::size_t> item = q.next()) {
        if (++taken >= stop_after) q.stop();
        std::this_thread::sleep_for(std::chrono::microseconds(50 * (*item % 3)));
        q.finish(std::to_string(*item));
      }
      ++returned;
    });
  std::vector<std::string> results;
  q.serve([&] { return returned == threads; },
          [&](const std::string& r) {
            if (on_result_thread) *on_result_thread = std::this_thread::get_id();
            results.push_back(r);
          });
  for (auto& t : pool) t.join();
  return results;
}

TEST(WorkQueue, DealsEveryItemOnceAndHandsEveryResultToTheMainThread) {
  std::thread::id where;
  const std::vector<std::string> results = run_queue(200, 4, 1000, &where);
  EXPECT_EQ(where, std::this_thread::get_id());
  ASSERT_EQ(results.size(), 200u);
  const std::set<std::string> distinct(results.begin(), results.end());
  EXPECT_EQ(distinct.size(), 200u);
  for (int i = 0; i < 200; ++i) EXPECT_TRUE(distinct.count(std::to_string(i))) << i;
}

TEST(WorkQueue, StopEndsTheDealingAndKeepsTheItemsInFlight) {
  const std::vector<std::string> results = run_queue(200, 3, 10);
  // 10 items taken when stop() is called; the other threads may each have taken one more.
  EXPECT_GE(results.size(), 10u);
  EXPECT_LE(results.size(), 12u);
}

TEST(WorkQueue, AnEmptyQueueEndsAtOnce) {
  EXPECT_TRUE(run_queue(0, 2, 1000).empty());
}

}  // namespace
}  // namespace nerp::dist
