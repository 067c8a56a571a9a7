// The post-tune check on small problems built in code on the paper airframe: a gain set that tips the
// vehicle over is named on every run it diverges on (nominal and spread airframes, with and without the
// nominal one), a good one flies every run with the search's own evaluation, and margin limits are
// re-checked on the full sweep of the initial and tuned gains, for any thread count.
#include "optimize/tuned_check.hpp"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/core/paper_airframe.hpp"

namespace quadtune {
namespace {

using Names = std::vector<std::string>;

// The bundled cascade gains on the paper airframe: a 4 s step in x and y (which needs the roll loop), and
// a climb (z only: the roll loop is never excited), each on the nominal airframe and two of ±10 % mass.
Problem CascadeProblem(const Airframe& airframe = test::PaperAirframe()) {
  Problem p;
  p.name = "tuned_check";
  p.airframe = airframe;
  p.initial = CascadeParams{};
  p.tuned_parameters = {"position_p.x", "velocity_pid.x.kp", "rate_pid.roll.kp"};
  Scenario step = PaperStepScenario();
  step.duration_s = 4.0;
  step.amplitude_m = Eigen::Vector3d(1.0, 1.0, 0.0);
  Scenario climb = step;
  climb.name = "climb";
  climb.amplitude_m = Eigen::Vector3d(0.0, 0.0, 1.0);
  p.scenarios = {{step, 1.0}, {climb, 0.5}};
  p.spread = {.samples = 2, .mass_fraction = 0.1, .seed = 3};
  return p;
}

// position_p.x, velocity_pid.x.kp, rate_pid.roll.kp: a roll-rate gain far too small tips the vehicle over.
const Eigen::Vector3d kTipsOver(1.0, 2.0, 0.01);

TEST(CheckTunedGains, AGoodGainSetFliesEveryRunAsTheSearchEvaluatedIt) {
  const Objective objective(CascadeProblem());
  const Eigen::VectorXd x = objective.InitialVector();
  const TunedGainsCheck check = CheckTunedGains(objective, x, 2);
  EXPECT_TRUE(check.flies());
  EXPECT_TRUE(check.diverged.empty());
  ASSERT_EQ(check.evaluation.runs.size(), 6u);  // 2 scenarios × (nominal + 2)
  for (const RunCost& run : check.evaluation.runs) {
    EXPECT_FALSE(run.diverged) << run.scenario << " " << run.spread_index;
    EXPECT_LT(run.cost, kDivergencePenalty);
  }
  EXPECT_EQ(check.evaluation.cost, objective.Evaluate(x));  // the very cost the search saw
  // No margin limits: nothing measured, nothing to break.
  EXPECT_FALSE(check.margins.enabled);
  EXPECT_TRUE(check.margins.loops.empty());
  EXPECT_TRUE(check.margins.hold());
}

TEST(CheckTunedGains, ADivergingGainSetIsNamedOnEveryRunItDivergesOn) {
  const Objective objective(CascadeProblem());
  const TunedGainsCheck check = CheckTunedGains(objective, kTipsOver, 2);
  EXPECT_FALSE(check.flies());
  // The step needs the roll loop and crashes on every airframe; the climb never tilts and flies.
  EXPECT_EQ(check.diverged, (Names{"step (nominal airframe)", "step (spread airframe 1)", "step (spread airframe 2)"}));
  for (const RunCost& run : check.evaluation.runs) {
    EXPECT_EQ(run.diverged, run.scenario == "step") << run.scenario << " " << run.spread_index;
    if (run.diverged) {
      EXPECT_GE(run.cost, kDivergencePenalty);
    }
  }
  // The same for one thread.
  EXPECT_EQ(CheckTunedGains(objective, kTipsOver, 1).diverged, check.diverged);

  // Without the nominal airframe, the spread airframes are still counted from 1.
  Problem spread_only = CascadeProblem();
  spread_only.spread.include_nominal = false;
  const TunedGainsCheck without = CheckTunedGains(Objective(spread_only), kTipsOver, 2);
  EXPECT_EQ(without.diverged, (Names{"step (spread airframe 1)", "step (spread airframe 2)"}));
  EXPECT_EQ(without.evaluation.runs.size(), 4u);

  // Nominal airframe only.
  Problem nominal_only = CascadeProblem();
  nominal_only.spread = {};
  EXPECT_EQ(CheckTunedGains(Objective(nominal_only), kTipsOver).diverged, Names{"step (nominal airframe)"});
}

TEST(CheckTunedGains, MarginLimitsAreCheckedOnTheFullSweepOfTheInitialAndTunedGains) {
  // The golden airframe (20 ms motor lag, 4 ms delay): finite margins on the rate roll loop.
  Problem p = CascadeProblem(test::GoldenAirframe());
  p.spread = {};
  const LoopId rate_roll{.kind = LoopId::Kind::kRate, .axis = 0};
  p.limits.margin_loops = {rate_roll};
  p.limits.margins = MarginLimits::None();
  const Eigen::Vector3d x(1.0, 2.0, 30.0);  // a stiffer rate loop than the initial gains' 20

  // Measured here with the full sweep: the initial gains at PM 46.0 deg, the stiffer ones at 42.0 deg.
  const ControllerParams tuned = Objective(p).ParamsFromVector(x);
  const double rate_hz = p.simulation.physics_rate_hz;
  const LoopMargins initial_full =
      MeasureLoopMargins(p.airframe, p.initial, rate_roll, FullMarginOptions(p.initial, rate_hz));
  const LoopMargins tuned_full = MeasureLoopMargins(p.airframe, tuned, rate_roll, FullMarginOptions(tuned, rate_hz));
  ASSERT_TRUE(initial_full.valid && tuned_full.valid) << initial_full.note << tuned_full.note;
  ASSERT_GT(initial_full.phase_margin_deg, 44.0);
  ASSERT_LT(tuned_full.phase_margin_deg, 44.0);

  // PM >= 44 deg: the tuned gains break it, the initial ones do not.
  p.limits.margins.min_phase_margin_deg = 44.0;
  const Objective objective(p);
  const TunedGainsCheck check = CheckTunedGains(objective, x, 2);
  EXPECT_TRUE(check.flies());  // a margin verdict, not a divergence
  const MarginCheck& m = check.margins;
  ASSERT_TRUE(m.enabled);
  EXPECT_EQ(m.limits.min_phase_margin_deg, 44.0);
  EXPECT_EQ(m.guard.min_phase_margin_deg, p.limits.margin_guard.min_phase_margin_deg);
  ASSERT_EQ(m.loops.size(), 1u);
  EXPECT_EQ(m.loops[0].loop, rate_roll);
  // The full sweep of each gain set, to the bit; the coarse estimate is the objective's.
  EXPECT_EQ(m.loops[0].initial.phase_margin_deg, initial_full.phase_margin_deg);
  EXPECT_EQ(m.loops[0].initial.gain_margin_db, initial_full.gain_margin_db);
  EXPECT_EQ(m.loops[0].tuned.phase_margin_deg, tuned_full.phase_margin_deg);
  EXPECT_EQ(m.loops[0].tuned.peak_sensitivity_db, tuned_full.peak_sensitivity_db);
  EXPECT_EQ(m.loops[0].tuned_coarse.phase_margin_deg, objective.EstimateMargins(&tuned, rate_roll).phase_margin_deg);
  EXPECT_NEAR(m.loops[0].tuned_coarse.phase_margin_deg, tuned_full.phase_margin_deg, 1.0);
  EXPECT_GT(m.wall_time_s, 0.0);
  const std::vector<MarginViolation> expected = CheckMarginLimits(tuned_full, m.limits);
  ASSERT_EQ(expected.size(), 1u);
  EXPECT_EQ(expected[0].quantity, "phase_margin_deg");
  EXPECT_EQ(m.violations, Names{expected[0].message});
  EXPECT_TRUE(m.initial_violations.empty());
  EXPECT_FALSE(m.hold());

  // The figures do not depend on the thread count.
  const TunedGainsCheck serial = CheckTunedGains(objective, x, 1);
  EXPECT_EQ(serial.evaluation.cost, check.evaluation.cost);
  EXPECT_EQ(serial.margins.loops[0].tuned.phase_margin_deg, m.loops[0].tuned.phase_margin_deg);
  EXPECT_EQ(serial.margins.loops[0].tuned_coarse.phase_margin_deg, m.loops[0].tuned_coarse.phase_margin_deg);
  EXPECT_EQ(serial.margins.violations, m.violations);

  // PM >= 40 deg and GM >= 18 dB: the tuned gains meet the PM limit but break the GM one (16.5 dB), which
  // the initial gains (20.0 dB) meet.
  p.limits.margins.min_phase_margin_deg = 40.0;
  p.limits.margins.min_gain_margin_db = 18.0;
  const MarginCheck gm = CheckTunedGains(Objective(p), x, 2).margins;
  ASSERT_EQ(gm.violations.size(), 1u);
  EXPECT_NE(gm.violations[0].find("gain margin"), std::string::npos) << gm.violations[0];
  EXPECT_TRUE(gm.initial_violations.empty());

  // PM >= 40 deg alone: met by both.
  p.limits.margins.min_gain_margin_db = MarginLimits::None().min_gain_margin_db;
  const MarginCheck met = CheckTunedGains(Objective(p), x, 2).margins;
  EXPECT_TRUE(met.hold());
  EXPECT_TRUE(met.violations.empty());
  EXPECT_TRUE(met.initial_violations.empty());
}

}  // namespace
}  // namespace quadtune
