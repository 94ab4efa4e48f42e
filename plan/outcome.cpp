#include "plan/outcome.h"

#include <array>
#include <ostream>
#include <utility>

namespace nerp::plan {
namespace {

// The one table of each enum's names (plan/outcome.h: a file format, never renamed).
constexpr std::array<std::pair<FailureMode, std::string_view>, 10> kFailureModes{{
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
}};

constexpr std::array<std::pair<EndReason, std::string_view>, 6> kEndReasons{{
    {EndReason::kNone, ""},
    {EndReason::kNoObjectPerceived, "no object perceived"},
    {EndReason::kOutOfBudget, "out of budget"},
    {EndReason::kPolicyStop, "policy stop"},
    {EndReason::kFailedExecutions, "failed executions"},
    {EndReason::kError, "error"},
}};

template <typename E, std::size_t N>
std::string name_of(const std::array<std::pair<E, std::string_view>, N>& table, E e) {
  for (const auto& [value, name] : table)
    if (value == e) return std::string(name);
  return "";  // unreachable: every enumerator is in its table (tests/plan/outcome_test.cpp)
}

template <typename E, std::size_t N>
std::optional<E> value_of(const std::array<std::pair<E, std::string_view>, N>& table,
                          std::string_view s) {
  for (const auto& [value, name] : table)
    if (name == s) return value;
  return std::nullopt;
}

}  // namespace

std::string to_string(FailureMode m) {
  return name_of(kFailureModes, m);
}
std::string to_string(EndReason r) {
  return name_of(kEndReasons, r);
}
std::optional<FailureMode> failure_mode_from(std::string_view name) {
  return value_of(kFailureModes, name);
}
std::optional<EndReason> end_reason_from(std::string_view name) {
  return value_of(kEndReasons, name);
}
std::map<std::string, int> failure_mode_names(const std::map<FailureMode, int>& counts) {
  std::map<std::string, int> out;
  for (const auto& [mode, n] : counts) out[to_string(mode)] += n;
  return out;
}
std::ostream& operator<<(std::ostream& os, FailureMode m) {
  return os << to_string(m);
}
std::ostream& operator<<(std::ostream& os, EndReason r) {
  return os << to_string(r);
}

}  // namespace nerp::plan
