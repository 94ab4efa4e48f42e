// Progress bar: duration/rate formatting, line contents, throttling of plain (non-TTY) output.
#include "core/progress.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <thread>
#include <vector>

namespace nerp {
namespace {

TEST(Progress, FormatDuration) {
  EXPECT_EQ(format_duration(0), "0.0s");
  EXPECT_EQ(format_duration(12.34), "12.3s");
  EXPECT_EQ(format_duration(59.94), "59.9s");
  EXPECT_EQ(format_duration(59.97), "1m00s");  // rounds up across the unit boundary
  EXPECT_EQ(format_duration(184), "3m04s");
  EXPECT_EQ(format_duration(3599.4), "59m59s");
  EXPECT_EQ(format_duration(3600), "1h00m");
  EXPECT_EQ(format_duration(3720), "1h02m");
  EXPECT_EQ(format_duration(3749), "1h02m");
  EXPECT_EQ(format_duration(3751), "1h03m");
  EXPECT_EQ(format_duration(100 * 3600), "100h00m");
  EXPECT_EQ(format_duration(-1), "?");
  EXPECT_EQ(format_duration(std::numeric_limits<double>::infinity()), "?");
  EXPECT_EQ(format_duration(std::numeric_limits<double>::quiet_NaN()), "?");
}

TEST(Progress, FormatRate) {
  EXPECT_EQ(format_rate(85.34), "85.3 it/s");
  EXPECT_EQ(format_rate(12400), "12.4k it/s");
  EXPECT_EQ(format_rate(3.2e6), "3.2M it/s");
  EXPECT_EQ(format_rate(0.25), "4.0 s/it");
  EXPECT_EQ(format_rate(0), "0.0 it/s");
}

TEST(Progress, LineShowsCountPercentRateElapsedEtaAndPostfix) {
  ProgressSnapshot s{"train", 50, 200, 10.0, "loss 0.31"};
  const std::string line = format_progress(s, 10);
  EXPECT_EQ(line, "train [##........]  50/200  25%  5.0 it/s  elapsed 10.0s  ETA 30.0s  loss 0.31");
  s.done = 200;
  EXPECT_EQ(format_progress(s, 0), "train  200/200  100%  20.0 it/s  elapsed 10.0s  loss 0.31");
  // Unknown total: no percent, bar or ETA.
  EXPECT_EQ(format_progress({"gen", 7, 0, 2.0, ""}, 10), "gen  7  3.5 it/s  elapsed 2.0s");
}

// Reads what a bar wrote into a temporary (non-TTY) file.
std::string contents(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  return s;
}

int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST(Progress, PlainOutputPrintsAboutEveryTenPercent) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    ProgressBar bar("data", 1000, f);
    for (int i = 0; i < 1000; ++i) bar.tick();
    bar.set_postfix("done");
    bar.finish();
    bar.finish();  // idempotent
    EXPECT_EQ(bar.done(), 1000);
  }
  const std::string out = contents(f);
  std::fclose(f);
  EXPECT_EQ(count_lines(out), 10) << out;  // 10%, 20%, ..., 100%; no repeat at finish
  EXPECT_NE(out.find("data  100/1000  10%"), std::string::npos) << out;
  EXPECT_NE(out.find("1000/1000  100%"), std::string::npos) << out;
  EXPECT_EQ(out.find('\r'), std::string::npos);  // no redraw codes in logs
}

TEST(Progress, FinishPrintsTheLastStateAndDestructorFinishes) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    ProgressBar bar("eval", 100, f);
    bar.tick(5);  // below the first 10% step: nothing yet
    EXPECT_EQ(contents(f), "");
  }
  const std::string out = contents(f);
  std::fclose(f);
  EXPECT_EQ(count_lines(out), 1);
  EXPECT_NE(out.find("eval  5/100  5%"), std::string::npos) << out;
}

TEST(Progress, ConcurrentTicksAreAllCounted) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  ProgressBar bar("mt", 40000, f);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 10000; ++i) bar.tick();
    });
  for (auto& t : threads) t.join();
  bar.finish();
  EXPECT_EQ(bar.done(), 40000);
  const std::string out = contents(f);
  std::fclose(f);
  EXPECT_LE(count_lines(out), 11) << out;
  EXPECT_NE(out.find("40000/40000  100%"), std::string::npos) << out;
}

TEST(Progress, QuietSilencesEverything) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  ProgressBar::set_quiet(true);
  {
    ProgressBar bar("q", 10, f);
    for (int i = 0; i < 10; ++i) bar.tick();
    EXPECT_EQ(bar.done(), 10);  // still counts
  }
  ProgressBar::set_quiet(false);
  EXPECT_EQ(contents(f), "");
  std::fclose(f);
}

}  // namespace
}  // namespace nerp
