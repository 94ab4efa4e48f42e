#pragma once
// Minimal leveled logging to stderr, and the version string recorded in every output.
//
//   logging::info("step ", step, " loss ", loss);    // "[12:03:04 I] step 100 loss 0.31"
//   logging::warn("dataset has ", n, " empty scenes");
//
// Arguments are streamed with operator<< only when the level is enabled. Each message is written
// with one call, so lines from different threads do not interleave.
#include <cstdio>
#include <sstream>
#include <string>

namespace nerp {

// "nerp 0.1.0 (abc1234)": the project version and git revision this binary was built from
// (NERP_VERSION / NERP_GIT_REV, defined for log.cpp only by core/CMakeLists.txt). Recorded in every run folder,
// checkpoint and result file so numbers can be traced to code.
std::string version_string();

namespace logging {

enum class Level { kError = 0, kWarn = 1, kInfo = 2, kDebug = 3 };

// Messages above the level are dropped. Default kInfo; -q/-v flags move it.
void set_level(Level level);
Level level();
inline bool enabled(Level l) {
  return static_cast<int>(l) <= static_cast<int>(level());
}

// Where messages go (default stderr); tests point it at a temporary file.
//   requires: `out` stays open while it is set.
void set_output(std::FILE* out);

// Writes "[HH:MM:SS X] message\n" (X = E, W, I, D), clearing a progress bar drawn on the line.
void write(Level level, const std::string& message);

template <typename... Args>
void message(Level l, const Args&... args) {
  if (!enabled(l)) return;
  std::ostringstream s;
  (s << ... << args);
  write(l, s.str());
}
template <typename... Args>
void error(const Args&... args) {
  message(Level::kError, args...);
}
template <typename... Args>
void warn(const Args&... args) {
  message(Level::kWarn, args...);
}
template <typename... Args>
void info(const Args&... args) {
  message(Level::kInfo, args...);
}
template <typename... Args>
void debug(const Args&... args) {
  message(Level::kDebug, args...);
}

}  // namespace logging
}  // namespace nerp
