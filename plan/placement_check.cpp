#include "plan/placement_check.h"

namespace nerp::plan {

std::string placement_fault(const sim::World& world, int id, double max_rest_height,
                            bool above_table_fails) {
  if (const auto hit = world.colliding_with(id); !hit.empty())
    return "interpenetrates object " + std::to_string(hit.front() - 1);
  if (!world.on_table(id)) return "off the table";
  if (world.bounds(id).first.z() <= max_rest_height) return "";
  for (const int other : world.ids())
    if (other != id && world.distance(id, other, 0.01) < 0.002)
      return "rests on object " + std::to_string(other - 1);
  return above_table_fails ? "rests above the table" : "";
}

}  // namespace nerp::plan
