// Logging levels, line format, and the version string.
#include "core/log.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <regex>
#include <string>

namespace nerp {
namespace {

std::string contents(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  return s;
}

TEST(Log, LevelsFilterAndLinesAreFormatted) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  logging::set_output(f);
  const logging::Level saved = logging::level();

  logging::set_level(logging::Level::kWarn);
  logging::info("hidden ", 1);
  logging::warn("dataset has ", 3, " empty scenes");
  logging::error("bad ", 2.5);
  logging::set_level(logging::Level::kDebug);
  logging::debug("shown");
  EXPECT_TRUE(logging::enabled(logging::Level::kDebug));

  logging::set_level(saved);
  logging::set_output(nullptr);
  const std::string out = contents(f);
  std::fclose(f);
  EXPECT_EQ(out.find("hidden"), std::string::npos) << out;
  EXPECT_NE(out.find(" W] dataset has 3 empty scenes\n"), std::string::npos) << out;
  EXPECT_NE(out.find(" E] bad 2.5\n"), std::string::npos) << out;
  EXPECT_NE(out.find(" D] shown\n"), std::string::npos) << out;
  // "[HH:MM:SS X] ": a timestamp at the start of each line.
  ASSERT_GE(out.size(), 12u);
  EXPECT_EQ(out[0], '[');
  EXPECT_EQ(out[3], ':');
  EXPECT_EQ(out[6], ':');
}

TEST(Log, VersionStringNamesVersionAndRevision) {
  const std::string v = version_string();
  // "nerp X.Y.Z (rev)": rev is the short git hash (with -dirty for uncommitted changes), or
  // "unknown" outside a git checkout.
  EXPECT_TRUE(
      std::regex_match(v, std::regex(R"(nerp \d+\.\d+\.\d+ \(([0-9a-f]{7,}(-dirty)?|unknown)\))")))
      << v;
  EXPECT_EQ(v.rfind("nerp 0.", 0), 0u) << v;
  EXPECT_EQ(v.back(), ')');
}

}  // namespace
}  // namespace nerp
