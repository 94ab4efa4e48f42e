#pragma once
// Progress bars for long loops (datagen, training epochs, evaluation), drawn on stderr.
//
//   ProgressBar bar("train", steps);
//   for (...) { ...; bar.set_postfix("loss 0.31"); bar.tick(); }
//   bar.finish();
//
// On a terminal the bar redraws in place ('\r') at most 10 times a second:
//   train [######......]  512/1000  51%  85.3 it/s  elapsed 6.0s  ETA 5.7s  loss 0.31
// Anywhere else (CI logs, `2> log.txt`) it prints a plain line at every 10% and at least every
// 30 s, so logs stay short but show the job is alive.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>

namespace nerp {

// "12.3s" (under a minute), "3m04s" (under an hour), "1h02m"; "?" for negative/NaN/inf.
std::string format_duration(double seconds);
// "85.3 it/s", "12.4k it/s", "3.2M it/s"; below 1 item/s "4.1 s/it".
std::string format_rate(double items_per_second);

// What one line shows; a pure function of this so tests can check the text.
struct ProgressSnapshot {
  std::string label;
  std::int64_t done = 0;
  std::int64_t total = 0;  // <= 0: unknown (no percent, bar or ETA)
  double elapsed_s = 0;
  std::string postfix;
};
// One line, no '\r' or '\n'. `bar_width` > 0 draws a [###...] bar of that many cells.
std::string format_progress(const ProgressSnapshot& s, int bar_width);

class ProgressBar {
 public:
  // requires: total >= 0 (0 = unknown). `out` is where it draws (stderr unless a test says
  // otherwise); it is treated as a terminal only if isatty() says so.
  ProgressBar(std::string label, std::int64_t total, std::FILE* out = stderr);
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  // Calls finish() if it was not called.
  ~ProgressBar();

  // Counts n more items done. Thread-safe and cheap (an atomic add and a clock read); only the
  // thread that wins the redraw slot formats and writes.
  void tick(std::int64_t n = 1);
  // Text after the numbers, e.g. "loss 0.31". Thread-safe.
  void set_postfix(std::string postfix);
  // Draws the final state and ends the line. Idempotent.
  void finish();

  std::int64_t done() const { return done_.load(std::memory_order_relaxed); }

  // Silences every bar in the process (tests, --quiet). Bars still count.
  static void set_quiet(bool quiet);
  static bool quiet();

 private:
  using Clock = std::chrono::steady_clock;
  void draw(bool final);  // requires mu_ held
  ProgressSnapshot snapshot() const;

  const std::string label_;
  const std::int64_t total_;
  std::FILE* const out_;
  const bool tty_;
  const Clock::time_point start_;

  std::atomic<std::int64_t> done_{0};
  std::atomic<std::int64_t> next_draw_ns_{0};     // since start_; earlier ticks skip drawing
  std::atomic<std::int64_t> next_plain_done_{0};  // plain mode: print when done reaches this
  std::mutex mu_;                                 // guards everything below
  std::string postfix_;
  std::int64_t printed_done_ = -1;  // plain mode: count on the last line, to skip repeats
  bool finished_ = false;
};

}  // namespace nerp
