// RUN/episodes.jsonl: records round-trip, appends are whole lines, a torn last line is dropped.
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "plan/eval_record.h"

namespace nerp::plan {
namespace {
namespace fs = std::filesystem;

EpisodeRecord sample(std::int64_t problem) {
  EpisodeRecord r;
  r.problem_set = "objects-5";
  r.method = "nerp";
  r.seed = 3;
  r.problem = problem;
  r.objects = 5;
  r.thresholds = {0.005, 0.01};
  r.success = {0, 1};
  r.actions = 7;
  r.failed_executions = 1;
  r.horizon = 10;
  r.stopped = true;
  r.end_reason = "policy stop";
  r.final_error = 0.0061;
  r.max_error = 0.009;
  r.decision_seconds = {0.5, 0.25};
  r.seconds = 2.5;
  return r;
}

fs::path temp_file(const std::string& name) {
  const fs::path p = fs::temp_directory_path() /
                     ("nerp-eval-record-" + name + "-" + std::to_string(::getpid()) + ".jsonl");
  fs::remove(p);
  return p;
}

TEST(EpisodeRecord, RoundTripsThroughAJsonLine) {
  EpisodeRecord r = sample(12);
  r.error = "boom";
  const std::string line = r.to_json_line();
  EXPECT_EQ(line.find('\n'), std::string::npos);
  const EpisodeRecord back = EpisodeRecord::from_json_line(line, "x");
  EXPECT_EQ(back.key(), r.key());
  EXPECT_EQ(back.success, r.success);
  EXPECT_EQ(back.actions, 7);
  EXPECT_EQ(back.failed_executions, 1);
  EXPECT_DOUBLE_EQ(back.final_error, 0.0061);
  EXPECT_EQ(back.decision_seconds, r.decision_seconds);
  EXPECT_EQ(back.error, "boom");
  EXPECT_EQ(back.end_reason, "policy stop");
  EXPECT_THROW(EpisodeRecord::from_json_line("{\"set\": 1}", "x"), Error);
  EXPECT_THROW(EpisodeRecord::from_json_line("not json", "x"), Error);
}

TEST(EpisodeRecord, CarriesProvenanceAndTheMoveBoundAndOldLinesStillParse) {
  EpisodeRecord r = sample(4);
  r.nerp_version = "nerp 0.1.0 (abc1234)";
  r.model_hash = std::string(64, 'f');
  r.min_moves = 7;
  const EpisodeRecord back = EpisodeRecord::from_json_line(r.to_json_line(), "x");
  EXPECT_EQ(back.nerp_version, "nerp 0.1.0 (abc1234)");
  EXPECT_EQ(back.model_hash, r.model_hash);
  EXPECT_EQ(back.min_moves, 7);
  // A line written before the fields existed (sample() sets none of them).
  const std::string old = sample(5).to_json_line();
  EXPECT_EQ(old.find("nerp_version"), std::string::npos);
  EXPECT_EQ(old.find("min_moves"), std::string::npos);
  const EpisodeRecord legacy = EpisodeRecord::from_json_line(old, "old");
  EXPECT_EQ(legacy.nerp_version, "");
  EXPECT_EQ(legacy.model_hash, "");
  EXPECT_EQ(legacy.min_moves, -1);
  EXPECT_EQ(legacy.actions, 7);
}

TEST(EpisodeLog, AppendsAndReadsBack) {
  const fs::path p = temp_file("append");
  {
    EpisodeLog log(p.string());
    EXPECT_TRUE(log.records().empty());
    log.append(sample(0));
    log.append(sample(1));
  }
  EpisodeLog again(p.string());
  ASSERT_EQ(again.records().size(), 2u);
  EXPECT_EQ(again.records()[1].problem, 1);
  EXPECT_EQ(again.torn_lines(), 0);
  fs::remove(p);
}

TEST(EpisodeLog, DropsATornLastLineAndAppendsOnAFreshLine) {
  const fs::path p = temp_file("torn");
  const std::string whole = sample(0).to_json_line() + "\n";
  const std::string torn = sample(1).to_json_line().substr(0, 40);
  atomic_write(p.string(), whole + torn);
  int t = 0;
  EXPECT_EQ(EpisodeLog::read(p.string(), &t).size(), 1u);
  EXPECT_EQ(t, 1);
  {
    EpisodeLog log(p.string());
    EXPECT_EQ(log.torn_lines(), 1);
    ASSERT_EQ(log.records().size(), 1u);
    log.append(sample(2));
  }
  EXPECT_EQ(read_file(p.string()), whole + sample(2).to_json_line() + "\n");
  fs::remove(p);
}

TEST(EpisodeLog, AMalformedLineBeforeTheEndIsAnErrorNamingTheLine) {
  const fs::path p = temp_file("bad");
  atomic_write(p.string(),
               sample(0).to_json_line() + "\n{oops}\n" + sample(1).to_json_line() + "\n");
  try {
    EpisodeLog log(p.string());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(p.string() + ":2"), std::string::npos) << e.what();
  }
  fs::remove(p);
}

}  // namespace
}  // namespace nerp::plan
