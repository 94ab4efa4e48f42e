#pragma once
// The simulated "robot" of the paper's simulation experiments: the object is teleported by δ
// (x, y; its yaw kept), dropped onto the table and left to settle. A placement that ends inside
// another object, on top of one, or off the table fails and is undone (the runner then gives
// the horizon back, paper IV-C).
#include "plan/policy.h"

namespace nerp::plan {

struct TeleportParams {
  // Released 2 mm above its resting height (not World's default 3 cm): a drop from 3 cm makes
  // tall cylinders wobble and walk by millimetres (docs/design.md §13), which the 5 mm success
  // radius cannot absorb on top of the perception's error.
  sim::SettleParams settle{0.002, 2.0, 1.0 / 240};
  // After settling, the object's lowest point must be at most this high above the table top
  // (metres); higher means it came to rest on another object.
  double max_rest_height = 0.005;

  // Keys: drop_height, max_time, max_rest_height. Throws nerp::Error naming file and key.
  static TeleportParams from_config(const Config& section);
};

class TeleportExecutor : public Executor {
 public:
  explicit TeleportExecutor(const TeleportParams& params = {}) : params_(params) {}
  std::string name() const override { return "teleport"; }
  // Failures: "interpenetrates object k" (scene object index k = World id - 1, at the placed
  // pose or after settling), "rests on object k" / "rests above the table", "off the table".
  ExecutionResult execute(sim::World& world, const ExecutionRequest& request) override;

 private:
  TeleportParams params_;
};

}  // namespace nerp::plan
