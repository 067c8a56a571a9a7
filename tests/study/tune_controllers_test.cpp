// compare --tune's per-family problems: the problem's own family keeps its parameter list, the others
// search all their parameters with the problem's axis symmetry carried over as ties.
#include <algorithm>

#include <gtest/gtest.h>

#include "report/compare_tables.hpp"
#include "study/tune_controllers.hpp"
#include "cost/objective.hpp"

namespace quadtune::app {
namespace {

using Ties = std::vector<std::pair<std::string, std::string>>;

const Ties kDclipidTies = {{"position_tanh.y.gain_1_s", "position_tanh.x.gain_1_s"},
                           {"attitude_tanh.pitch.limit_rad_s", "attitude_tanh.roll.limit_rad_s"}};

bool Has(const Ties& ties, const std::string& follower, const std::string& leader) {
  return std::find(ties.begin(), ties.end(), std::make_pair(follower, leader)) != ties.end();
}

TEST(CompareTune, SymmetryComesFromTheProblemsTies) {
  const Ties maps = SymmetryOfTies(kDclipidTies);
  ASSERT_EQ(maps.size(), 2u);
  EXPECT_TRUE(Has(maps, "y", "x"));
  EXPECT_TRUE(Has(maps, "pitch", "roll"));
  EXPECT_TRUE(SymmetryOfTies({{"a.b", "c.d"}}).empty());  // two components differ: not an axis symmetry
}

TEST(CompareTune, OtherFamiliesGetTheSameSymmetry) {
  const Ties cascade = SymmetryTies(CascadeParams{}, SymmetryOfTies(kDclipidTies));
  EXPECT_EQ(cascade.size(), 8u);  // position_p.y, velocity y (3), attitude_p.pitch, rate pitch (3)
  EXPECT_TRUE(Has(cascade, "position_p.y", "position_p.x"));
  EXPECT_TRUE(Has(cascade, "velocity_pid.y.kd", "velocity_pid.x.kd"));
  EXPECT_TRUE(Has(cascade, "rate_pid.pitch.kp", "rate_pid.roll.kp"));
  EXPECT_FALSE(Has(cascade, "position_p.z", "position_p.x"));
  const Ties pid = SymmetryTies(PidControllerParams{}, SymmetryOfTies(kDclipidTies));
  EXPECT_EQ(pid.size(), 6u);
  EXPECT_TRUE(Has(pid, "attitude_pid.pitch.ki", "attitude_pid.roll.ki"));
}

TEST(CompareTune, FamilyProblemKeepsTheCostAndSwapsTheParameters) {
  Problem problem;
  problem.name = "p";
  problem.airframe = Airframe{};
  problem.airframe.rotors = SquareXRotors(0.2);
  problem.initial = DclipidParams{};
  problem.tuned_parameters = {"hsic.k1", "position_tanh.x.gain_1_s"};
  problem.ties = {{"position_tanh.y.gain_1_s", "position_tanh.x.gain_1_s"}};
  problem.bounds = {{"hsic.k1", {1.5, 3.0}}};
  problem.scenarios = {{PaperStepScenario(), 2.0}};
  problem.limits.max_overshoot_percent = 25.0;
  std::string rule;
  const Problem same = FamilyProblem(problem, DclipidParams{}, &rule);
  EXPECT_EQ(same.tuned_parameters, problem.tuned_parameters);
  EXPECT_EQ(same.bounds.size(), 1u);
  EXPECT_NE(rule.find("tune list (2 parameters)"), std::string::npos) << rule;
  const Problem other = FamilyProblem(problem, CascadeParams{}, &rule);
  EXPECT_TRUE(other.tuned_parameters.empty());
  EXPECT_TRUE(other.bounds.empty());
  EXPECT_TRUE(Has(other.ties, "position_p.y", "position_p.x"));
  EXPECT_EQ(other.scenarios.size(), 1u);
  EXPECT_EQ(other.scenarios[0].weight, 2.0);
  EXPECT_EQ(other.limits.max_overshoot_percent, 25.0);
  EXPECT_EQ(FamilyName(other.initial), "cascade");
  EXPECT_NE(rule.find("all 24 tunable parameters"), std::string::npos) << rule;
  EXPECT_NO_THROW(Objective{other});
}

TEST(CompareTables, CellsPrintAsDocumented) {
  EXPECT_EQ(CellText(TableCell{.value = 0.1234}, 2), "0.12");
  EXPECT_EQ(CellText(TableCell{}, 2), "-");
  EXPECT_EQ(CellText(TableCell{.value = 0.05, .high = 0.21}, 2), "0.05-0.21");
  EXPECT_EQ(CellText(TableCell{.value = 38.04, .flagged = true}, 1), "38.0 !");
  EXPECT_EQ(CellText(TableCell{.value = 0.7, .text = "0.70"}, 3), "0.70");  // a paper figure as printed
  EXPECT_EQ(CellText(TableCell{.text = "diverged at t = 52.3 s"}, 2), "diverged at t = 52.3 s");
}

}  // namespace
}  // namespace quadtune::app
