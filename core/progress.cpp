#include "core/progress.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace nerp {
namespace {

std::atomic<bool> g_quiet{false};

constexpr std::int64_t kTtyIntervalNs = 100'000'000;       // 10 redraws a second
constexpr std::int64_t kPlainIntervalNs = 30'000'000'000;  // a log line at least every 30 s
constexpr int kBarWidth = 20;

std::string printf_string(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

int terminal_width(std::FILE* out) {
  winsize w{};
  if (::ioctl(fileno(out), TIOCGWINSZ, &w) == 0 && w.ws_col > 0) return w.ws_col;
  return 100;
}

}  // namespace

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  // Round first so 59.97 s becomes "1m00s", not "60.0s".
  if (std::round(seconds * 10) < 600) return printf_string("%.1fs", std::round(seconds * 10) / 10);
  const auto s = static_cast<std::int64_t>(std::llround(seconds));
  char buf[48];
  if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%lldm%02llds", static_cast<long long>(s / 60),
                  static_cast<long long>(s % 60));
  } else {
    const std::int64_t m = (s + 30) / 60;  // nearest minute
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", static_cast<long long>(m / 60),
                  static_cast<long long>(m % 60));
  }
  return buf;
}

std::string format_rate(double r) {
  if (!std::isfinite(r) || r < 0) return "? it/s";
  if (r == 0) return "0.0 it/s";
  if (r < 1) return printf_string("%.1f s/it", 1 / r);
  if (r < 1e3) return printf_string("%.1f it/s", r);
  if (r < 1e6) return printf_string("%.1fk it/s", r / 1e3);
  return printf_string("%.1fM it/s", r / 1e6);
}

std::string format_progress(const ProgressSnapshot& s, int bar_width) {
  // Built with append() only: GCC 12 gives a false -Wrestrict on "literal" + std::string&&.
  std::string line = s.label;
  const bool known = s.total > 0;
  if (known && bar_width > 0) {
    const double frac = std::clamp(static_cast<double>(s.done) / s.total, 0.0, 1.0);
    const int full = static_cast<int>(frac * bar_width);
    line.append(" [").append(full, '#').append(bar_width - full, '.').append("]");
  }
  line.append("  ").append(std::to_string(s.done));
  if (known) {
    const int percent = static_cast<int>(std::floor(100.0 * s.done / s.total));
    line.append("/").append(std::to_string(s.total));
    line.append("  ").append(std::to_string(percent)).append("%");
  }
  // A rate over the first fraction of a second is noise ("330k it/s"); show it once it means
  // something.
  const bool timed = s.elapsed_s >= 0.1;
  const double rate = timed ? s.done / s.elapsed_s : 0;
  if (timed) line.append("  ").append(format_rate(rate));
  line.append("  elapsed ").append(format_duration(s.elapsed_s));
  if (known && s.done < s.total)
    line.append("  ETA ").append(rate > 0 ? format_duration((s.total - s.done) / rate) : "?");
  if (!s.postfix.empty()) line.append("  ").append(s.postfix);
  return line;
}

ProgressBar::ProgressBar(std::string label, std::int64_t total, std::FILE* out)
    : label_(std::move(label)),
      total_(std::max<std::int64_t>(total, 0)),
      out_(out),
      tty_(out != nullptr && ::isatty(fileno(out))),
      start_(Clock::now()) {
  // The first plain line comes at 10%, or after 30 s, whichever is first.
  next_plain_done_ = total_ > 0 ? std::max<std::int64_t>(1, (total_ + 9) / 10) : 0;
  next_draw_ns_ = tty_ ? 0 : kPlainIntervalNs;
}

ProgressBar::~ProgressBar() {
  try {
    finish();
  } catch (...) {  // a destructor must not throw; a lost last line is harmless
  }
}

void ProgressBar::set_quiet(bool q) {
  g_quiet.store(q);
}
bool ProgressBar::quiet() {
  return g_quiet.load();
}

void ProgressBar::tick(std::int64_t n) {
  const std::int64_t done = done_.fetch_add(n, std::memory_order_relaxed) + n;
  if (g_quiet.load(std::memory_order_relaxed) || out_ == nullptr) return;
  const std::int64_t now_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start_).count();
  // Plain mode prints at 10% steps, which a time check alone would miss.
  const bool step_due = !tty_ && total_ > 0 && done >= next_plain_done_;
  if (!step_due && now_ns < next_draw_ns_.load(std::memory_order_relaxed)) return;
  // Whoever holds the lock is drawing already; the others need not wait for it.
  std::unique_lock lock(mu_, std::try_to_lock);
  if (!lock.owns_lock() || finished_) return;
  if (!tty_ && !(total_ > 0 && done_.load() >= next_plain_done_) && now_ns < next_draw_ns_.load())
    return;  // another thread printed this step while we waited
  draw(false);
  next_draw_ns_.store(now_ns + (tty_ ? kTtyIntervalNs : kPlainIntervalNs));
}

void ProgressBar::set_postfix(std::string postfix) {
  std::lock_guard lock(mu_);
  postfix_ = std::move(postfix);
}

void ProgressBar::finish() {
  std::lock_guard lock(mu_);
  if (finished_) return;
  finished_ = true;
  if (g_quiet.load() || out_ == nullptr) return;
  draw(true);
}

ProgressSnapshot ProgressBar::snapshot() const {
  ProgressSnapshot s;
  s.label = label_;
  s.done = done_.load();
  s.total = total_;
  s.elapsed_s = std::chrono::duration<double>(Clock::now() - start_).count();
  s.postfix = postfix_;
  return s;
}

void ProgressBar::draw(bool final) {
  const ProgressSnapshot s = snapshot();
  if (tty_) {
    std::string line = format_progress(s, kBarWidth);
    // A line longer than the terminal wraps, and '\r' then redraws only its last part.
    const auto width = static_cast<std::size_t>(terminal_width(out_) - 1);
    if (line.size() > width) line.resize(width);
    // "\x1b[K" clears what a longer previous line left behind.
    std::fprintf(out_, "\r%s\x1b[K%s", line.c_str(), final ? "\n" : "");
  } else {
    if (final && s.done == printed_done_) return;  // the last line already said it all
    std::fprintf(out_, "%s\n", format_progress(s, 0).c_str());
    printed_done_ = s.done;
    if (total_ > 0) {
      // Next 10% boundary strictly after what was just printed.
      const std::int64_t step = std::max<std::int64_t>(1, (total_ + 9) / 10);
      next_plain_done_ = (s.done / step + 1) * step;
    }
  }
  std::fflush(out_);
}

}  // namespace nerp
