// The figures of `nerp eval-nets` that need a scene: which moves the expert could have made.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "train/net_report.h"

namespace nerp {
namespace {

// Spots 0.2 m apart on a line; objects of radius 0.03.
sim::Problem line_problem(const std::vector<int>& start, const std::vector<int>& goal) {
  sim::Problem p;
  for (std::size_t k = 0; k < start.size(); ++k) {
    sim::Shape s;
    s.radius = 0.03;
    p.scene.shapes.push_back(s);
    p.scene.initial.push_back({0.2 * start[k] - 0.3, 0.0, 0.0});
    p.scene.target.push_back({0.2 * goal[k] - 0.3, 0.0, 0.0});
  }
  return p;
}

sim::ExpertStep move(const sim::Problem& p, int object, double x, double y, bool to_goal) {
  sim::ExpertStep s;
  s.object = object;
  s.from = p.scene.initial[object];
  s.to = {x, y, 0.0};
  s.to_goal = to_goal;
  return s;
}

TEST(ExpertValidPicks, ASwapOffersBothOccupantsAndNotTheObjectAtItsGoal) {
  sim::Problem p = line_problem({0, 1, 2}, {1, 0, 2});  // A and B swap, C is home
  EXPECT_EQ(train::expert_valid_picks(p, 0, 0.001), (std::vector<bool>{true, true, false}));
  // B goes to storage: A's goal is free (A valid), A stands on B's goal (A valid), B is not.
  p.steps.push_back(move(p, 1, 0.0, 0.25, false));
  EXPECT_EQ(train::expert_valid_picks(p, 1, 0.001), (std::vector<bool>{true, false, false}));
  // A reaches its goal: B's goal is free now.
  p.steps.push_back(move(p, 0, p.scene.target[0].x, 0.0, true));
  EXPECT_EQ(train::expert_valid_picks(p, 2, 0.001), (std::vector<bool>{false, true, false}));
}

TEST(ExpertValidPicks, AFreeGoalMakesItsObjectValidAndAThreeCycleOffersEveryOccupant) {
  // A -> spot 3 (free), B -> C's spot, C -> D's spot, D -> B's spot.
  const sim::Problem p = line_problem({0, 1, 2, 4}, {3, 2, 4, 1});
  EXPECT_EQ(train::expert_valid_picks(p, 0, 0.001), (std::vector<bool>{true, true, true, true}));
  const sim::Problem home = line_problem({0, 1}, {0, 1});
  EXPECT_EQ(train::expert_valid_picks(home, 0, 0.001), (std::vector<bool>{false, false}));
}

TEST(NetReport, TheBestOfBAndThePerceptionFloorCountErrorsWithinTheRadius) {
  train::NetReport r;
  r.goal_error_best = {0.002, 0.01, 0.011, 0.03};  // the radius itself counts
  r.offset_error = {0.02, 0.009, 0.05, 0.04};
  r.goal_error = r.storage_error = r.goal_error_best;  // the other figures need values too
  EXPECT_DOUBLE_EQ(r.best_within(0.01), 0.5);
  EXPECT_DOUBLE_EQ(r.offset_within(0.01), 0.25);
  EXPECT_DOUBLE_EQ(r.offset_within(0.05), 1.0);
  EXPECT_DOUBLE_EQ(train::NetReport{}.offset_within(0.01), 0.0);  // no goal samples
  train::NetReportOptions o;
  o.best_radius = 0.02;
  const std::string text = train::format_report(r, o);
  EXPECT_NE(text.find("within 20.0 mm on 50.0% (the best of 16's reference)"), std::string::npos)
      << text;
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(train::report_json(r, o))["offset_floor"]["within_radius"],
                   0.5);
}

TEST(ExpertValidPicks, AStepBeyondTheSolutionIsAnError) {
  const sim::Problem p = line_problem({0, 1}, {1, 0});
  EXPECT_THROW(train::expert_valid_picks(p, 1, 0.001), Error);
  EXPECT_THROW(train::expert_valid_picks(p, -1, 0.001), Error);
}

}  // namespace
}  // namespace nerp
