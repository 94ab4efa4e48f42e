#pragma once
// The items 0 .. count-1 of one job, dealt one at a time to the worker threads of every rank as
// they ask, and each item's result (a string) carried to rank 0 (issue 20; docs/design.md §16).
// Evaluation episodes differ 20x in length, so a split fixed in advance would leave ranks idle
// at the end; a worker that asks for its next item gets the next one not yet dealt, wherever it
// runs. Without MPI, or on one rank, it is a shared counter and a result list.
//
// Threads: the worker threads call next(), finish() and stop(); the main thread of every rank
// calls serve() while they run (only the main thread calls MPI, MPI_THREAD_FUNNELED). Rank 0's
// main thread deals the items and hands every result to its `on_result`; the others' main
// threads ask rank 0 for items when one of their workers waits, and forward their results.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>

namespace nerp::dist {

class WorkQueue {
 public:
  // requires: every rank constructs it with the same count (the same work list).
  explicit WorkQueue(std::size_t count);

  // Worker threads: the next item for this worker; nullopt when every item has been dealt or
  // stop() was called here (or on rank 0). Waits while this rank's main thread asks rank 0.
  std::optional<std::size_t> next();
  // Worker threads: an item's result, given to rank 0's on_result (by serve(), on its main
  // thread, in the order the results reach it).
  void finish(std::string result);
  // Any thread: deal no more items to this rank's workers (rank 0: to any rank's), e.g. on
  // Ctrl-C or a worker's error; the items in flight still finish and their results still reach
  // rank 0.
  void stop();

  // The main thread of every rank, after starting the workers: deals (rank 0), asks and
  // forwards (the others) until `workers_done()` is true on every rank and every result has
  // reached rank 0's `on_result`. Collective: every rank calls it once.
  //   workers_done: true once this rank's workers have returned (they call no more next() or
  //                 finish()).
  void serve(const std::function<bool()>& workers_done,
             const std::function<void(const std::string&)>& on_result);

 private:
  void serve_root(const std::function<bool()>& workers_done,
                  const std::function<void(const std::string&)>& on_result);
  void serve_worker_rank(const std::function<bool()>& workers_done);
  std::deque<std::string> take_results();

  const std::size_t count_;
  std::mutex mu_;
  std::condition_variable ready_;  // an item arrived or no more will
  std::size_t dealt_ = 0;          // rank 0: items dealt to any rank
  std::deque<std::size_t> feed_;   // ranks > 0: items rank 0 dealt to this rank, not yet taken
  std::size_t waiting_ = 0;        // workers inside next() with nothing to take
  bool no_more_ = false;           // stop() here, or rank 0 said every item is dealt
  std::deque<std::string> results_;
};

}  // namespace nerp::dist
