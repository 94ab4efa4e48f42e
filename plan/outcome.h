#pragma once
// Typed outcomes of an episode: why an execution failed (ExecutionResult::mode, counted in
// EpisodeResult::failure_modes) and why an episode ended (EpisodeResult::end_reason). Each
// enum has one table of names, the strings that plan.json, RUN/episodes.jsonl and the
// evaluation tables (results.json, results.csv, results.md) carry; the names are a file
// format, so a name never changes (old logs must still be read and resumed).
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace nerp::plan {

enum class FailureMode {
  kNone,       // "": executed (ExecutionResult::ok)
  kNoGrasp,    // "no grasp": no feasible grasp of the observed cloud (Panda)
  kNoIk,       // "no ik": no reachable pre-grasp/grasp, or no reachable placement (Panda)
  kCollision,  // "collision": the arm touched the scene or the held object hit another (Panda)
  kTimeout,    // "timeout": MPPI did not reach a waypoint in max_control_steps (Panda)
  kPlacement,  // "placement": came to rest interpenetrating, on another object or off the table
  kDrop,       // "drop": the held object slipped from the fingers (Panda, physical grasp)
  kNoAction,   // "no action": the policy found no move (the episode runner)
  kNoObject,   // "no object": no scene object under the chosen node (the episode runner)
  kOther,      // "other": a failed execution whose executor gave no mode (the runner's count)
};

enum class EndReason {
  kNone,               // "": not ended (a default EpisodeResult)
  kNoObjectPerceived,  // "no object perceived": perception found no node
  kOutOfBudget,        // "out of budget": h = 0 (Algorithm 1 lines 4-5)
  kPolicyStop,         // "policy stop": the policy judged the scene at its target
  kFailedExecutions,   // "failed executions": max_failed_executions failures in a row
  kError,              // "error": the episode threw (the evaluation harness records it)
};

// The name of a mode or reason, as in the files.
std::string to_string(FailureMode m);
std::string to_string(EndReason r);
// The mode or reason a name stands for; nullopt for a name not in the table.
std::optional<FailureMode> failure_mode_from(std::string_view name);
std::optional<EndReason> end_reason_from(std::string_view name);
// Counts by mode keyed by the modes' names (the files' form; kNone and zero counts kept as
// they are).
std::map<std::string, int> failure_mode_names(const std::map<FailureMode, int>& counts);
// The names, for messages (GoogleTest prints through these too).
std::ostream& operator<<(std::ostream& os, FailureMode m);
std::ostream& operator<<(std::ostream& os, EndReason r);

}  // namespace nerp::plan
