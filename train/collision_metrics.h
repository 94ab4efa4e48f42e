#pragma once
// Validation metrics of the collision net u_ξ (issue 4): BCE loss, accuracy, precision and
// recall at the planner's threshold ε, ROC AUC, and accuracy by distance from contact — the
// planner needs the net to be right far from contact and can live with doubt near it.
#include <cstdint>
#include <vector>

#include "nn/collision_net.h"
#include "train/collision_pairs.h"

namespace nerp::train {

// Distance bins (|true signed distance|): near contact, in between, far from contact.
inline constexpr double kNearContact = 0.005, kFarFromContact = 0.02;

struct CollisionMetrics {
  double loss = 0;       // mean BCE-with-logits
  double accuracy = 0;   // at the threshold
  double precision = 0;  // of "collides" (0 when nothing is predicted colliding)
  double recall = 0;     // of colliding pairs
  double auc = 0.5;      // ROC AUC of the logits
  double acc_near = 0;   // accuracy on pairs with |d| < 5 mm
  double acc_mid = 0;    // 5 mm <= |d| < 2 cm
  double acc_far = 0;    // |d| >= 2 cm
  std::int64_t pairs = 0, colliding = 0, near = 0, mid = 0, far = 0;
};

// Metrics of `logits` (one per pair, pairs 0..logits.size()-1 of `set`) at `threshold` on the
// sigmoid. requires: logits.size() <= set.size(); 0 < threshold < 1.
CollisionMetrics collision_metrics(const std::vector<double>& logits, const PairSet& set,
                                   double threshold);

// What the observed clouds alone say, with no net: a pair "collides" when the smallest distance
// between its moved cloud (translated) and its other cloud is below a cut, the cut chosen on the
// pairs themselves to maximise accuracy (so an optimistic bound for this rule). Its accuracy by
// distance from contact tells how much of u_ξ's doubt near contact is in its input: partial
// clouds do not show the surfaces that touch first when those are turned away from the camera.
struct GapReference {
  double cut = 0;            // metres: the best cut on the observed gap
  CollisionMetrics metrics;  // at that cut (loss is not meaningful: 0); auc ranks by -gap
};
// Over pairs [0, count) of `set`. requires: count <= set.size().
GapReference observed_gap_reference(const PairSet& set, std::size_t count);

// The net's logits for pairs [0, count) of `set` without recording gradients, in batches of
// `batch`; pair i's subsample comes from base.split(i) (no augmentation), so repeated
// evaluations see the same inputs.
std::vector<double> collision_logits(const nn::CollisionNet<float>& net, const PairSet& set,
                                     std::size_t count, int num_points, int batch, const Rng& base);

}  // namespace nerp::train
