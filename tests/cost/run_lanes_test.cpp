// cost/run_lanes: runs flown as SIMD lanes give each run's figures exactly as RunScenario does, for every
// scenario kind, spread airframes with motor lag and fractional delays, wind through drag, sensor noise
// and latency, a lane that diverges, and fewer runs than lanes; and the objective costs the same to the
// bit with lanes on or off.
#include "cost/run_lanes.hpp"

#include <cmath>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "core/plant_lanes.hpp"
#include "cost/objective.hpp"
#include "cost/problem.hpp"
#include "tests/core/lane_isa_util.hpp"
#include "tests/core/paper_airframe.hpp"

namespace quadtune {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every figure of `lanes` equals `scalar`'s to the bit (NaN where NaN).
void ExpectSameFigures(const ScenarioFigures& lanes, const ScenarioFigures& scalar, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(lanes.result.status, scalar.result.status);
  EXPECT_EQ(lanes.result.steps, scalar.result.steps);
  EXPECT_TRUE(SameBits(lanes.result.end_time_s, scalar.result.end_time_s));
  EXPECT_TRUE(SameBits(lanes.saturated_fraction, scalar.saturated_fraction));
  EXPECT_TRUE(SameBits(lanes.control_effort_rad_s, scalar.control_effort_rad_s))
      << lanes.control_effort_rad_s << " vs " << scalar.control_effort_rad_s;
  ASSERT_EQ(lanes.step.has_value(), scalar.step.has_value());
  if (scalar.step) {
    for (int i = 0; i < 3; ++i) {
      const StepMetrics &a = (*lanes.step)[i], &b = (*scalar.step)[i];
      EXPECT_TRUE(SameBits(a.itae_m_s2, b.itae_m_s2) && SameBits(a.ise_m2_s, b.ise_m2_s) &&
                  SameBits(a.overshoot_percent, b.overshoot_percent) && SameBits(a.settling_time_s, b.settling_time_s) &&
                  SameBits(a.final_error_m, b.final_error_m) && a.oscillation_count == b.oscillation_count)
          << "step axis " << i << ": ITAE " << a.itae_m_s2 << " vs " << b.itae_m_s2;
    }
  }
  ASSERT_EQ(lanes.sine.has_value(), scalar.sine.has_value());
  if (scalar.sine) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(SameBits((*lanes.sine)[i].max_error_m, (*scalar.sine)[i].max_error_m) &&
                  SameBits((*lanes.sine)[i].delay_s, (*scalar.sine)[i].delay_s))
          << "sine axis " << i;
    }
  }
  ASSERT_EQ(lanes.hover.has_value(), scalar.hover.has_value());
  if (scalar.hover) {
    ASSERT_EQ(lanes.hover->size(), scalar.hover->size());
    for (std::size_t l = 0; l < scalar.hover->size(); ++l) {
      for (int i = 0; i < 3; ++i) {
        EXPECT_TRUE(SameBits((*lanes.hover)[l].max_error_m[i], (*scalar.hover)[l].max_error_m[i]) &&
                    SameBits((*lanes.hover)[l].rms_error_m[i], (*scalar.hover)[l].rms_error_m[i]))
            << "hover level " << l << " axis " << i;
      }
    }
  }
  ASSERT_EQ(lanes.arrival.has_value(), scalar.arrival.has_value());
  if (scalar.arrival) {
    EXPECT_TRUE(SameBits(lanes.arrival->arrival_time_s, scalar.arrival->arrival_time_s));
  }
  ASSERT_EQ(lanes.hsic_state_counts.has_value(), scalar.hsic_state_counts.has_value());
  if (scalar.hsic_state_counts) {
    EXPECT_EQ(*lanes.hsic_state_counts, *scalar.hsic_state_counts);
  }
}

void ExpectLanesAsRunScenario(const std::vector<Airframe>& plants, const Airframe& model,
                              const std::vector<Scenario>& scenarios, const ControllerParams& params) {
  std::vector<LaneRun> runs;
  for (std::size_t i = 0; i < plants.size(); ++i) runs.push_back({&plants[i], &model, &scenarios[i]});
  const SimulationOptions options;
  std::vector<ScenarioFigures> scalar;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    scalar.push_back(RunScenario(plants[i], model, params, scenarios[i], options, [](const Sample&) {}));
  }
  test::OnEveryLaneIsa([&] {
    const std::vector<ScenarioFigures> lanes = RunScenariosInLanes(runs, params, options);
    ASSERT_EQ(lanes.size(), runs.size());
    for (std::size_t i = 0; i < runs.size(); ++i) {
      ExpectSameFigures(lanes[i], scalar[i], "run " + std::to_string(i) + " (" + scenarios[i].name + ")");
    }
  });
}

Scenario Shortened(Scenario s, double duration_s) {
  s.duration_s = duration_s;
  return s;
}

TEST(RunScenariosInLanes, FourKindsOfScenarioOnSpreadLaggedAirframesAsRunScenario) {
  const Airframe nominal = test::GoldenAirframe();  // T_m 20 ms, τ 4 ms
  Spread spread;
  spread.samples = 3;
  spread.mass_fraction = 0.15;
  spread.inertia_fraction = 0.15;
  spread.motor_time_constant_fraction = 0.4;
  spread.motor_delay_fraction = 0.4;  // delays of fractional steps
  const std::vector<Airframe> plants = SpreadAirframes(nominal, spread);
  ASSERT_EQ(plants.size(), 4u);
  Scenario noisy_step = PaperStepScenario();
  noisy_step.environment.sensors = {.position_noise_m = 0.01, .velocity_noise_m_s = 0.02, .gyro_noise_rad_s = 0.01,
                                    .latency_s = 0.002, .gyro_cutoff_hz = 80.0};
  noisy_step.environment.seed = 11;
  // Different kinds and lengths: the lanes that end first are parked while the others fly on.
  const std::vector<Scenario> scenarios{noisy_step, Shortened(PaperSineScenario(), 12.0),
                                        Shortened(PaperWindHoverScenario(), 15.0), Shortened(PaperWaypointScenario(), 8.0)};
  ExpectLanesAsRunScenario(plants, nominal, scenarios, CascadeParams{});
}

// Every lane full: eight spread airframes, lagged with fractional delays, on four kinds of scenario.
TEST(RunScenariosInLanes, EightRunsFillEveryLane) {
  static_assert(kLanes == 8);
  const Airframe nominal = test::GoldenAirframe();
  Spread spread;
  spread.samples = 7;
  spread.mass_fraction = 0.1;
  spread.motor_time_constant_fraction = 0.3;
  spread.motor_delay_fraction = 0.4;
  const std::vector<Airframe> plants = SpreadAirframes(nominal, spread);
  ASSERT_EQ(plants.size(), 8u);
  const std::vector<Scenario> kinds{Shortened(PaperStepScenario(), 4.0), Shortened(PaperSineScenario(), 5.0),
                                    Shortened(PaperWindHoverScenario(), 6.0), Shortened(PaperWaypointScenario(), 4.0)};
  std::vector<Scenario> scenarios;
  for (std::size_t i = 0; i < plants.size(); ++i) scenarios.push_back(kinds[i % kinds.size()]);
  ExpectLanesAsRunScenario(plants, nominal, scenarios, CascadeParams{});
  ExpectLanesAsRunScenario(plants, nominal, scenarios, DclipidParams{});
}

// DCLIPID, with its HSIC state counts; its default gains fly the paper airframe's ideal motors (with
// T_m 20 ms and τ 4 ms they tip over: the diverging run is a case too).
TEST(RunScenariosInLanes, DclipidRunsAsRunScenarioWithTheirHsicStateCounts) {
  const Airframe nominal = test::PaperAirframe();
  Airframe heavier = nominal;
  heavier.mass_kg = 2.3;
  const Airframe lagged = test::GoldenAirframe();
  const std::vector<Airframe> plants{nominal, heavier, lagged, nominal};
  const std::vector<Scenario> scenarios{PaperStepScenario(), Shortened(PaperSineScenario(), 12.0), PaperStepScenario(),
                                        Shortened(PaperWindHoverScenario(), 9.0)};
  ExpectLanesAsRunScenario(plants, nominal, scenarios, DclipidParams{});
}

TEST(RunScenariosInLanes, FewerRunsThanLanesAndADivergingRun) {
  const Airframe nominal = test::PaperAirframe();
  Airframe weak = nominal;  // cannot lift itself: falls until the position limit ends the run
  weak.motor.speed_max_rad_s = 250.0;
  const std::vector<Airframe> plants{weak, nominal};
  const std::vector<Scenario> scenarios{PaperStepScenario(), PaperStepScenario()};
  ExpectLanesAsRunScenario(plants, nominal, scenarios, CascadeParams{});
  const SimulationOptions options;
  EXPECT_EQ(RunScenario(weak, nominal, CascadeParams{}, scenarios[0], options, [](const Sample&) {}).result.status,
            SimulationStatus::kPositionRunaway);
}

TEST(RunScenariosInLanes, PidAndTheFirmwareFormsStayScalar) {
  CascadeParams px4;
  px4.velocity.thrust_form = ThrustForm::kPx4;
  EXPECT_FALSE(CanRunInLanes(px4));
  EXPECT_FALSE(CanRunInLanes(PidControllerParams{}));
  EXPECT_TRUE(CanRunInLanes(CascadeParams{}));
  EXPECT_TRUE(CanRunInLanes(DclipidParams{}));
  const Airframe airframe = test::PaperAirframe();
  const Scenario step = PaperStepScenario();
  const LaneRun run{&airframe, &airframe, &step};
  EXPECT_THROW(RunScenariosInLanes({&run, 1}, PidControllerParams{}, SimulationOptions{}), std::invalid_argument);
}

// The objective of a robust problem (spread airframes × two scenarios = 10 runs: two batches of five lanes on 2 threads):
// the same evaluation, to the bit, with lanes as without, on 1 and 2 threads.
TEST(ObjectiveInLanes, SameEvaluationWithAndWithoutLanes) {
  Problem p;
  p.name = "lanes";
  p.airframe = test::GoldenAirframe();
  p.initial = CascadeParams{};
  p.tuned_parameters = {"position_p.x", "velocity_pid.x.kp", "rate_pid.roll.kp"};
  p.scenarios = {{Shortened(PaperStepScenario(), 5.0), 1.0}, {Shortened(PaperWindHoverScenario(), 6.0), 0.5}};
  p.spread.samples = 4;
  p.spread.mass_fraction = 0.1;
  p.spread.motor_delay_fraction = 0.3;
  Objective lanes(p), scalar(p);
  scalar.set_use_lanes(false);
  ASSERT_EQ(lanes.runs_per_evaluation(), 10);
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(1.0, 2.0, 20.0), Eigen::Vector3d(1.8, 3.5, 35.0)}) {
    const Evaluation a = lanes.EvaluateDetailed(x, 2), b = scalar.EvaluateDetailed(x, 1);
    EXPECT_TRUE(SameBits(a.cost, b.cost)) << a.cost << " vs " << b.cost;
    ASSERT_EQ(a.runs.size(), b.runs.size());
    for (std::size_t i = 0; i < a.runs.size(); ++i) {
      EXPECT_TRUE(SameBits(a.runs[i].cost, b.runs[i].cost)) << "run " << i;
      EXPECT_EQ(a.runs[i].spread_index, b.runs[i].spread_index);
    }
    EXPECT_TRUE(SameBits(lanes.Evaluate(x, 1), a.cost));
  }
  // Gains the controller rejects cost the worst crash either way.
  const Eigen::Vector3d rejected(1.0, 2.0, -5.0);
  EXPECT_TRUE(SameBits(lanes.Evaluate(rejected), scalar.Evaluate(rejected)));
}

}  // namespace
}  // namespace quadtune
