// Each controller family, with its default (= bundled, see tests/app) gains, flies the paper airframe:
// a 1 m step on each axis alone and on all three together settles, and the 0.1·sin(t) reference is
// tracked (right amplitude, bounded lag). Judged from the closed-loop trajectory, not the controller.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "cost/run.hpp"
#include "tests/core/paper_airframe.hpp"

namespace quadtune {
namespace {

class ClosedLoopTest : public ::testing::TestWithParam<std::string> {
 protected:
  const Airframe airframe_ = test::PaperAirframe();
  const ControllerParams params_ = DefaultParams(GetParam());
};

TEST_P(ClosedLoopTest, OneMetreStepOnEachAxisAndAllAtOnceSettles) {
  const Eigen::Vector3d steps[] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  for (const Eigen::Vector3d& amplitude : steps) {
    Scenario scenario = PaperStepScenario();
    scenario.amplitude_m = amplitude;
    scenario.start_W_m = {0.0, 0.0, 2.0};
    double max_other_axis_m = 0.0;  // cross-coupling into the axes that were not stepped
    const ScenarioFigures f = RunScenario(airframe_, params_, scenario, {}, [&](const Sample& s) {
      for (int i = 0; i < 3; ++i) {
        if (amplitude[i] == 0.0) {
          max_other_axis_m = std::max(max_other_axis_m, std::fabs(s.state.position_W_m[i] - scenario.start_W_m[i]));
        }
      }
    });
    ASSERT_FALSE(f.result.diverged()) << ToString(f.result.status) << " for step " << amplitude.transpose();
    for (int i = 0; i < 3; ++i) {
      if (amplitude[i] == 0.0) continue;
      const StepMetrics& m = (*f.step)[i];
      SCOPED_TRACE("axis " + std::to_string(i) + ", step " + std::to_string(amplitude[0]) + "," +
                   std::to_string(amplitude[1]) + "," + std::to_string(amplitude[2]));
      EXPECT_LT(m.final_error_m, 0.02);       // at rest on the target after 10 s
      EXPECT_LT(m.settling_time_s, 10.0);     // inside the ±2 % band before the end (NaN fails)
      EXPECT_LT(m.overshoot_percent, 40.0);
      EXPECT_LT(m.rise_time_s, 3.0);
    }
    EXPECT_LT(max_other_axis_m, 0.05);  // a single-axis step barely moves the others
    EXPECT_LT(f.saturated_fraction, 0.05);
  }
}

TEST_P(ClosedLoopTest, TracksTheSineWithTheRightAmplitude) {
  const Scenario scenario = PaperSineScenario();
  const double window_start_s = 2.0 * std::numbers::pi;
  Eigen::Vector3d max_excursion = Eigen::Vector3d::Zero();
  const ScenarioFigures f = RunScenario(airframe_, params_, scenario, {}, [&](const Sample& s) {
    if (s.time_s >= window_start_s) max_excursion = max_excursion.cwiseMax(s.state.position_W_m.cwiseAbs());
  });
  ASSERT_FALSE(f.result.diverged()) << ToString(f.result.status);
  for (int i = 0; i < 3; ++i) {
    const SineMetrics& m = (*f.sine)[i];
    EXPECT_NEAR(max_excursion[i], 0.1, 0.03) << "axis " << i;  // follows, neither flat nor amplified
    EXPECT_GT(m.delay_s, 0.0);
    EXPECT_LT(m.delay_s, 1.6);
    // For a lagging follower the max error is close to 2A·sin(ωτ/2) (docs/experiments.md §4.1).
    EXPECT_NEAR(m.max_error_m, 2 * 0.1 * std::sin(m.delay_s / 2), 0.02) << "axis " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Families, ClosedLoopTest, ::testing::Values("pid", "cascade", "dclipid"),
                         [](const auto& param_info) { return param_info.param; });

TEST(ClosedLoop, DclipidReachesEveryHsicStateOnAStepWithMotorLag) {
  // With first-order motors (T_m = 10 ms) the rate errors of a 1 m step pass through all seven
  // characteristic states; this checks the rule base is exercised by real flight, not only by the
  // crafted sequences of tests/core/hsic_test.cpp.
  const Airframe airframe = test::PaperAirframe(0.01, 0.0);
  DclipidParams p;
  p.error_large_rad_s = 1.5;
  const ScenarioFigures f = RunScenario(airframe, p, PaperStepScenario());
  ASSERT_TRUE(f.hsic_state_counts.has_value());
  std::array<std::uint64_t, 7> total{};
  for (const auto& axis : *f.hsic_state_counts) {
    for (int i = 0; i < 7; ++i) total[i] += axis[i];
  }
  for (int i = 0; i < 7; ++i) EXPECT_GT(total[i], 0u) << "λ" << i + 1 << " never active";
}

}  // namespace
}  // namespace quadtune
