#pragma once
// `nerp bench mppi` as a library function: the Panda executor's MPPI control steps, timed on
// sampled scenes. Every object of a scene in turn is re-perceived and moved by the executor
// (grasp, MPPI to each waypoint, place) to a random free spot: the goals of a sampled scene are
// occupied at the start, so goal moves would mostly fail before MPPI runs. tools/cli/
// bench_mppi.cpp loads the net and prints the summary.
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "plan/collision_checker.h"
#include "plan/outcome.h"
#include "plan/panda_executor.h"
#include "plan/plan_settings.h"

namespace nerp::plan {

// Forwards to u_ξ and counts what it is asked: calls, pairs per call, seconds inside.
class TimedPairModel : public PairCollisionModel {
 public:
  explicit TimedPairModel(const PairCollisionModel& inner) : inner_(inner) {}
  std::vector<float> probabilities(const std::vector<CloudPair>& pairs, Rng& rng) const override;
  int input_points() const override { return inner_.input_points(); }
  double seconds() const { return seconds_; }
  const std::vector<double>& pairs_per_call() const { return pairs_per_call_; }

 private:
  const PairCollisionModel& inner_;
  mutable std::mutex mu_;
  mutable double seconds_ = 0;
  mutable std::vector<double> pairs_per_call_;
};

struct PandaBenchMove {  // one execute, as differences of the executor's counters
  double steps = 0, mppi_seconds = 0, net_pairs = 0, net_seconds = 0, wall = 0;
  FailureMode mode = FailureMode::kNone;  // kNone = executed
  std::string failure;
};

struct PandaBenchOptions {
  int objects = 5;            // per sampled scene, 2..8
  int moves = 10;             // moves that ran MPPI (> 0 control steps) to time, >= 1
  double object_scale = 0.6;  // sim::ShapeSamplerParams::scale
  bool quiet = false;         // no progress bar
};

// Every attempted move, in order, until o.moves of them ran MPPI (at most 20 * moves attempts
// and 100 * moves scenes). Scene i draws from Rng(settings.seed).split("bench-mppi").split(i);
// its object k's execute from that stream's split("execute").split(k). timed: the model the
// executor was built with, when it is a TimedPairModel (its seconds go into net_seconds).
// throws: nerp::Error for options out of range, or when no move reached MPPI.
std::vector<PandaBenchMove> bench_panda_moves(const PandaBenchOptions& o,
                                              const PlanSettings& settings, PandaExecutor& panda,
                                              const TimedPairModel* timed);

}  // namespace nerp::plan
