#include "core/log.h"

#include <unistd.h>

#include <atomic>
#include <ctime>
#include <mutex>

#include "nerp_git_rev.h"  // generated at build time: NERP_GIT_REV

namespace nerp {

std::string version_string() {
  return std::string("nerp ") + NERP_VERSION + " (" + NERP_GIT_REV + ")";
}

namespace logging {
namespace {

std::atomic<Level> g_level{Level::kInfo};
std::atomic<std::FILE*> g_out{nullptr};  // null = stderr (stderr is not a constant expression)
std::mutex g_mu;

}  // namespace

void set_level(Level l) {
  g_level.store(l);
}
Level level() {
  return g_level.load(std::memory_order_relaxed);
}
void set_output(std::FILE* out) {
  g_out.store(out);
}

void write(Level l, const std::string& message) {
  static constexpr char kTag[] = {'E', 'W', 'I', 'D'};
  std::FILE* out = g_out.load();
  if (out == nullptr) out = stderr;

  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char stamp[16];
  std::strftime(stamp, sizeof stamp, "%H:%M:%S", &tm);

  std::string line;
  // On a terminal a progress bar may own the current line: "\r\x1b[K" erases it, and the bar
  // redraws itself below the message on its next tick.
  if (::isatty(fileno(out))) line += "\r\x1b[K";
  line += "[";
  line += stamp;
  line += ' ';
  line += kTag[static_cast<int>(l)];
  line += "] ";
  line += message;
  line += '\n';

  std::lock_guard lock(g_mu);
  std::fwrite(line.data(), 1, line.size(), out);
  std::fflush(out);
}

}  // namespace logging
}  // namespace nerp
