#include "core/work_queue.h"

#include <chrono>
#include <thread>

#include "core/distributed.h"

namespace nerp::dist {
namespace {

// The queue's messages (core/distributed.h point to point; nothing else sends any).
enum Tag : int {
  kAskItem = 1,  // rank r -> 0: one of my workers waits for an item
  kItem = 2,     // 0 -> r: the item's index in decimal, "" when no item is left
  kResult = 3,   // r -> 0: a finished item's result
  kDone = 4,     // r -> 0: my workers have returned and every result of mine was sent
};

// The main thread's pause when a round found nothing to do: short against an item (an
// episode takes seconds), long enough not to busy a core.
void idle() {
  std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

}  // namespace

WorkQueue::WorkQueue(std::size_t count) : count_(count) {}

std::optional<std::size_t> WorkQueue::next() {
  std::unique_lock<std::mutex> lock(mu_);
  if (is_root()) {
    if (no_more_ || dealt_ >= count_) return std::nullopt;
    return dealt_++;
  }
  ++waiting_;
  ready_.wait(lock, [this] { return !feed_.empty() || no_more_; });
  --waiting_;
  if (feed_.empty()) return std::nullopt;
  const std::size_t item = feed_.front();
  feed_.pop_front();
  return item;
}

void WorkQueue::finish(std::string result) {
  const std::lock_guard<std::mutex> lock(mu_);
  results_.push_back(std::move(result));
}

void WorkQueue::stop() {
  {
    const std::lock_guard<std::mutex> lock(mu_);
    no_more_ = true;
    feed_.clear();  // dealt but not started: not run (an interrupted job is resumed)
  }
  ready_.notify_all();
}

std::deque<std::string> WorkQueue::take_results() {
  const std::lock_guard<std::mutex> lock(mu_);
  std::deque<std::string> out;
  out.swap(results_);
  return out;
}

void WorkQueue::serve(const std::function<bool()>& workers_done,
                      const std::function<void(const std::string&)>& on_result) {
  if (is_root())
    serve_root(workers_done, on_result);
  else
    serve_worker_rank(workers_done);
}

void WorkQueue::serve_root(const std::function<bool()>& workers_done,
                           const std::function<void(const std::string&)>& on_result) {
  int ranks_done = 0;
  for (;;) {
    bool busy = false;
    for (const std::string& r : take_results()) on_result(r), busy = true;
    while (const std::optional<Message> m = try_receive()) {
      busy = true;
      if (m->tag == kAskItem) {
        std::string item;
        {
          const std::lock_guard<std::mutex> lock(mu_);
          if (!no_more_ && dealt_ < count_) item = std::to_string(dealt_++);
        }
        send(m->source, kItem, item);
      } else if (m->tag == kResult) {
        on_result(m->payload);
      } else if (m->tag == kDone) {
        ++ranks_done;
      }
    }
    // A rank's results arrive before its kDone (MPI keeps one sender's order).
    if (ranks_done == size() - 1 && workers_done()) {
      for (const std::string& r : take_results()) on_result(r);
      return;
    }
    if (!busy) idle();
  }
}

void WorkQueue::serve_worker_rank(const std::function<bool()>& workers_done) {
  int asked = 0;  // kAskItem sent, kItem not yet received
  for (;;) {
    bool busy = false;
    for (const std::string& r : take_results()) send(0, kResult, r), busy = true;
    bool ask = false;
    {
      const std::lock_guard<std::mutex> lock(mu_);
      ask = !no_more_ && waiting_ > feed_.size() + static_cast<std::size_t>(asked);
    }
    if (ask) send(0, kAskItem, ""), ++asked, busy = true;
    while (const std::optional<Message> m = try_receive()) {
      busy = true;
      if (m->tag != kItem) continue;
      --asked;
      {
        const std::lock_guard<std::mutex> lock(mu_);
        if (m->payload.empty())
          no_more_ = true;
        else if (!no_more_)
          feed_.push_back(std::stoull(m->payload));
      }
      ready_.notify_all();
    }
    if (asked == 0 && workers_done()) {
      for (const std::string& r : take_results()) send(0, kResult, r);
      send(0, kDone, "");
      return;
    }
    if (!busy) idle();
  }
}

}  // namespace nerp::dist
