#include "plan/outcome.h"

#include <gtest/gtest.h>

#include <set>
#include <sstream>

namespace nerp::plan {
namespace {

// The names are a file format (plan.json, episodes.jsonl, results.*): logs written before the
// enums must read back as the same outcomes, so each name is spelled out here once more.
TEST(Outcome, FailureModesHaveTheirFileNamesAndReadBack) {
  const std::pair<FailureMode, const char*> names[] = {
      {FailureMode::kNone, ""},
      {FailureMode::kNoGrasp, "no grasp"},
      {FailureMode::kNoIk, "no ik"},
      {FailureMode::kCollision, "collision"},
      {FailureMode::kTimeout, "timeout"},
      {FailureMode::kPlacement, "placement"},
      {FailureMode::kDrop, "drop"},
      {FailureMode::kNoAction, "no action"},
      {FailureMode::kNoObject, "no object"},
      {FailureMode::kOther, "other"},
  };
  std::set<std::string> seen;
  for (const auto& [mode, name] : names) {
    EXPECT_EQ(to_string(mode), name);
    EXPECT_EQ(failure_mode_from(name), mode) << name;
    seen.insert(name);
  }
  EXPECT_EQ(seen.size(), std::size(names));
  EXPECT_EQ(failure_mode_from("slip"), std::nullopt);
  EXPECT_EQ(failure_mode_from("No grasp"), std::nullopt);
}

TEST(Outcome, EndReasonsHaveTheirFileNamesAndReadBack) {
  const std::pair<EndReason, const char*> names[] = {
      {EndReason::kNone, ""},
      {EndReason::kNoObjectPerceived, "no object perceived"},
      {EndReason::kOutOfBudget, "out of budget"},
      {EndReason::kPolicyStop, "policy stop"},
      {EndReason::kFailedExecutions, "failed executions"},
      {EndReason::kError, "error"},
  };
  for (const auto& [reason, name] : names) {
    EXPECT_EQ(to_string(reason), name);
    EXPECT_EQ(end_reason_from(name), reason) << name;
  }
  EXPECT_EQ(end_reason_from("stopped"), std::nullopt);
}

TEST(Outcome, CountsByModeBecomeCountsByName) {
  const std::map<std::string, int> named = failure_mode_names(
      {{FailureMode::kNoAction, 2}, {FailureMode::kPlacement, 1}, {FailureMode::kOther, 4}});
  EXPECT_EQ(named, (std::map<std::string, int>{{"no action", 2}, {"other", 4}, {"placement", 1}}));
  std::ostringstream s;
  s << FailureMode::kNoIk << "/" << EndReason::kOutOfBudget;
  EXPECT_EQ(s.str(), "no ik/out of budget");
}

}  // namespace
}  // namespace nerp::plan
