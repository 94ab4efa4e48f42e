#pragma once
// The judgement shared by the executors of where a placed object came to rest (teleport after
// settling, the Panda after a release or a drop). One function, so that "placed" means the same
// for every executor and in every failure message.
#include <string>

#include "sim/world.h"

namespace nerp::plan {

// Why World object `id` at its current pose is not a valid placement, or "" when it is:
//   "interpenetrates object k"  it overlaps scene object k (World id k + 1);
//   "off the table"             World::on_table is false;
//   "rests on object k"         its lowest point is above max_rest_height (metres above the
//                               table top; a tipped object's origin is lifted too, its lowest
//                               point is what counts) and it touches object k (within 2 mm);
//   "rests above the table"     above max_rest_height touching nothing, when
//                               above_table_fails (an object the Panda dropped may still be
//                               settling there).
// The world is not changed: undoing the placement is the caller's.
// requires: world.contains(id).
std::string placement_fault(const sim::World& world, int id, double max_rest_height,
                            bool above_table_fails);

}  // namespace nerp::plan
