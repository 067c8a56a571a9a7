// The objective: thread-safe, deterministic, finite on crashes (earlier crash worse), and problem
// validation with messages naming the field.
#include "cost/objective.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

#include "tests/core/paper_airframe.hpp"

namespace quadtune {
namespace {

Problem CascadeProblem() {
  Problem p;
  p.name = "test";
  p.airframe = test::PaperAirframe();
  p.initial = CascadeParams{};
  p.tuned_parameters = {"position_p.x", "velocity_pid.x.kp", "rate_pid.roll.kp"};
  Scenario step = PaperStepScenario();
  step.duration_s = 4.0;
  p.scenarios = {{step, 1.0}};
  return p;
}

TEST(Objective, MapsTheTunedSubsetAndCostsTheInitialGainsAsTheScenarioDoes) {
  const Objective objective(CascadeProblem());
  ASSERT_EQ(objective.dimension(), 3);
  EXPECT_EQ(objective.parameters()[1].name, "velocity_pid.x.kp");
  const Eigen::VectorXd x0 = objective.InitialVector();
  EXPECT_EQ(x0, Eigen::Vector3d(1.0, 2.0, 20.0));
  const auto params = std::get<CascadeParams>(objective.ParamsFromVector(x0));
  EXPECT_EQ(ToVector(params), ToVector(CascadeParams{}));

  const Problem& p = objective.problem();
  const ScenarioFigures f = RunScenario(p.airframe, p.initial, p.scenarios[0].scenario);
  double itae = 0.0;
  for (const StepMetrics& m : *f.step) itae += m.itae_m_s2 + std::max(0, m.oscillation_count - 1);
  EXPECT_DOUBLE_EQ(objective.Evaluate(x0), itae);
}

TEST(Objective, TiedParametersFollowTheirLeader) {
  Problem p = CascadeProblem();
  p.ties = {{"position_p.y", "position_p.x"}, {"rate_pid.pitch.kp", "rate_pid.roll.kp"}};
  const Objective objective(p);
  EXPECT_EQ(objective.dimension(), 3);
  const auto params = std::get<CascadeParams>(objective.ParamsFromVector(Eigen::Vector3d(1.7, 2.0, 33.0)));
  EXPECT_EQ(params.position_p_1_s.y(), 1.7);
  EXPECT_EQ(params.rate_pitch.kp, 33.0);
  EXPECT_EQ(params.position_p_1_s.z(), 1.0);  // untied, untuned: the initial value
  Problem bad = CascadeProblem();
  bad.ties = {{"position_p.x", "position_p.y"}};  // position_p.x is tuned
  EXPECT_THROW(Objective{bad}, std::invalid_argument);
}

TEST(Objective, IsDeterministicAndThreadSafe) {
  const Objective objective(CascadeProblem());
  const Eigen::VectorXd a = objective.InitialVector(), b = Eigen::Vector3d(1.5, 3.0, 30.0);
  const double serial_a = objective.Evaluate(a), serial_b = objective.Evaluate(b);
  double parallel_a = 0.0, parallel_b = 0.0;
  std::thread t1([&] { parallel_a = objective.Evaluate(a); });
  std::thread t2([&] { parallel_b = objective.Evaluate(b); });
  t1.join();
  t2.join();
  EXPECT_EQ(parallel_a, serial_a);  // bit-identical, not just close
  EXPECT_EQ(parallel_b, serial_b);
  EXPECT_NE(serial_a, serial_b);
}

TEST(Objective, ParallelRunsGiveTheSameBitsAsSerial) {
  Problem p = CascadeProblem();
  p.scenarios.push_back({PaperSineScenario(), 0.5});
  p.scenarios.back().scenario.duration_s = 13.0;
  p.spread = {.samples = 3, .mass_fraction = 0.1, .motor_time_constant_fraction = 0.2, .seed = 3};
  const Objective objective(p);
  ASSERT_EQ(objective.runs_per_evaluation(), 8);  // 2 scenarios × (nominal + 3)
  const Eigen::VectorXd x = Eigen::Vector3d(1.3, 2.5, 25.0);
  const Evaluation serial = objective.EvaluateDetailed(x, 1), parallel = objective.EvaluateDetailed(x, 2);
  EXPECT_EQ(serial.cost, parallel.cost);
  for (std::size_t i = 0; i < serial.runs.size(); ++i) EXPECT_EQ(serial.runs[i].cost, parallel.runs[i].cost);
  EXPECT_EQ(objective.Evaluate(x, 7), serial.cost);  // more threads than useful: still the same
}

TEST(Objective, CrashesCostALargeFinitePenaltyRankingEarlierCrashesWorse) {
  const Objective objective(CascadeProblem());
  // A roll-rate gain far too small for the rate loop: the vehicle tips over within the 4 s step.
  double cost[2], end_s[2];
  const double gains[2] = {0.01, 0.5};
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d x(1.0, 2.0, gains[i]);
    cost[i] = objective.Evaluate(x);
    const Problem& p = objective.problem();
    const ScenarioFigures f = RunScenario(p.airframe, objective.ParamsFromVector(x), p.scenarios[0].scenario);
    ASSERT_TRUE(f.result.diverged());
    end_s[i] = f.result.end_time_s;
    EXPECT_TRUE(std::isfinite(cost[i]));
    EXPECT_GE(cost[i], kDivergencePenalty);
    EXPECT_LE(cost[i], 2.0 * kDivergencePenalty);
    EXPECT_DOUBLE_EQ(cost[i], kDivergencePenalty * (2.0 - end_s[i] / 4.0));
  }
  ASSERT_NE(end_s[0], end_s[1]);
  EXPECT_EQ(end_s[0] < end_s[1], cost[0] > cost[1]);  // the earlier crash costs more
  // A vector the controller rejects (negative gain) or of the wrong size: the worst cost, no throw.
  EXPECT_EQ(objective.Evaluate(Eigen::Vector3d(-1.0, 2.0, 20.0)), 2.0 * kDivergencePenalty);
  EXPECT_EQ(objective.Evaluate(Eigen::Vector2d(1.0, 2.0)), 2.0 * kDivergencePenalty);
}

TEST(Objective, OvershootLimitAddsAPenaltyAndAConstraint) {
  Problem p = CascadeProblem();
  p.limits.max_overshoot_percent = 1.0;  // the default gains overshoot 8.5 % in x
  const Objective limited(p);
  const Objective free(CascadeProblem());
  const Evaluation e = limited.EvaluateDetailed(limited.InitialVector());
  EXPECT_GT(e.cost, free.Evaluate(free.InitialVector()));
  EXPECT_NEAR(e.constraints[0], e.runs[0].overshoot_percent - 1.0, 1e-12);
  EXPECT_GT(e.constraints[0], 5.0);
}

// The cascade on the paper airframe with the 20 ms / 4 ms motor: rate roll PM 46.0°, GM 20.0 dB,
// Ms 3.5 dB (full sweep) with the default gains; rate Kp × 2 gives PM 37.3°, Ms 5.6 dB.
Problem LagMarginProblem(double min_phase_margin_deg) {
  Problem p = CascadeProblem();
  p.airframe = test::PaperAirframe(0.02, 0.004);
  p.limits.margins.min_phase_margin_deg = min_phase_margin_deg;
  p.limits.margin_loops = {{LoopId::Kind::kRate, 0}};
  return p;
}

TEST(Objective, MarginLimitsAddAConstraintAndAPenalty) {
  Problem free_problem = LagMarginProblem(40.0);
  free_problem.limits.margins = MarginLimits::None();
  free_problem.limits.margin_loops.clear();
  const Objective free(free_problem), loose(LagMarginProblem(40.0)), strict(LagMarginProblem(45.0));
  EXPECT_EQ(free.active_constraints(), std::vector<int>{});
  EXPECT_EQ(strict.active_constraints(), std::vector<int>{kMarginConstraint});
  EXPECT_EQ(free.EvaluateDetailed(free.InitialVector()).constraints.size(), 2u);  // as without margins

  // The default gains meet PM ≥ 40° (+ the 1.5° guard): feasible, no penalty.
  const Eigen::VectorXd x0 = loose.InitialVector();
  const Evaluation met = loose.EvaluateDetailed(x0);
  ASSERT_EQ(met.constraints.size(), 3u);
  EXPECT_LT(met.constraints[kMarginConstraint], 0.0);
  EXPECT_EQ(met.cost, free.Evaluate(x0));

  // Rate Kp doubled: PM ≈ 37° < 45°: infeasible by ≈ (46.5 − 37.3)/46.5, and 100 × that in the cost.
  const Eigen::Vector3d doubled(1.0, 2.0, 40.0);
  const Evaluation broken = strict.EvaluateDetailed(doubled);
  const ControllerParams doubled_params = strict.ParamsFromVector(doubled);
  const LoopMargins estimate = strict.EstimateMargins(&doubled_params, {LoopId::Kind::kRate, 0});
  ASSERT_TRUE(estimate.valid) << estimate.note;
  EXPECT_NEAR(estimate.phase_margin_deg, 37.3, 0.5);
  const double violation = (46.5 - estimate.phase_margin_deg) / 46.5;
  EXPECT_NEAR(broken.constraints[kMarginConstraint], violation, 1e-12);
  EXPECT_NEAR(broken.cost, free.Evaluate(doubled) + 100.0 * violation, 1e-9);
  // Bit-identical with two threads (the margin loop is one more task of the pool).
  EXPECT_EQ(strict.EvaluateDetailed(doubled, 2).cost, broken.cost);
  EXPECT_EQ(strict.EvaluateDetailed(doubled, 2).constraints, broken.constraints);

  // A loop that cannot be measured (vector the controller cannot take): the invalid violation, no throw.
  const Evaluation rejected = strict.EvaluateDetailed(Eigen::Vector2d(1.0, 2.0));
  EXPECT_EQ(rejected.constraints[kMarginConstraint], kInvalidMarginViolation);
  EXPECT_TRUE(std::isfinite(rejected.cost));
}

TEST(Problem, BadProblemsNameTheField) {
  auto message = [](Problem p) {
    try {
      p.Validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  Problem unknown = CascadeProblem();
  unknown.tuned_parameters = {"rate_pid.roll.kq"};
  EXPECT_NE(message(unknown).find("unknown parameter 'rate_pid.roll.kq'"), std::string::npos) << message(unknown);
  Problem weight = CascadeProblem();
  for (const double w : {-1.0, 1e308, double{INFINITY}, double{NAN}}) {
    weight.scenarios[0].weight = w;
    EXPECT_NE(message(weight).find(".weight: expected a weight from 0 to 1e+06"), std::string::npos) << message(weight);
  }
  weight.scenarios[0].weight = 1e6;  // the largest weight there is
  EXPECT_EQ(message(weight), "no error");
  for (ScenarioTerm& term : weight.scenarios) term.weight = 0.0;  // every cost 0: nothing to tune
  EXPECT_NE(message(weight).find("scenarios: expected a scenario with a weight above 0"), std::string::npos)
      << message(weight);
  Problem bounds = CascadeProblem();
  bounds.bounds = {{"position_p.x", {2.0, 1.0}}};
  EXPECT_NE(message(bounds).find("bounds.position_p.x: expected lower <= upper"), std::string::npos);
  Problem none = CascadeProblem();
  none.scenarios.clear();
  EXPECT_NE(message(none).find("scenarios"), std::string::npos);
  Problem margins = CascadeProblem();
  margins.limits.margins.min_gain_margin_db = 6.0;
  EXPECT_NE(message(margins).find("limits.margin_loops: expected at least one loop"), std::string::npos)
      << message(margins);
  margins.limits.margin_loops = {{LoopId::Kind::kRate, 0}};
  margins.limits.margins.min_phase_margin_deg = -5.0;
  EXPECT_NE(message(margins).find("limits.min_phase_margin_deg: expected a value in [0"), std::string::npos)
      << message(margins);
  Problem intervals = CascadeProblem();
  intervals.spread.motor_from_identified_intervals = true;
  EXPECT_NE(message(intervals).find("*_ci95"), std::string::npos);
  Problem body = CascadeProblem();
  body.spread.airframe_from_identified_intervals = true;
  EXPECT_EQ(message(body),
            "spread.airframe_from_identified_intervals: the airframe has no inertia/thrust/torque *_ci95 intervals "
            "(run quadtune identify --vehicle)");
  body.airframe.torque_coefficient_ci95_Nm_per_rad2_s2 = Interval{7e-7, 8e-7};  // one interval is enough
  EXPECT_EQ(message(body), "no error");
}

TEST(Spread, PerturbedAirframesAreDeterministicAndInsideTheirRanges) {
  Spread s;
  s.samples = 50;
  s.mass_fraction = 0.1;
  s.motor_time_constant_fraction = 0.3;
  s.seed = 9;
  const Airframe nominal = test::PaperAirframe(0.02, 0.004);
  const auto a = SpreadAirframes(nominal, s), b = SpreadAirframes(nominal, s);
  ASSERT_EQ(a.size(), 51u);
  EXPECT_EQ(a[0].mass_kg, nominal.mass_kg);  // nominal first
  double lo = INFINITY, hi = 0.0;
  for (std::size_t i = 1; i < a.size(); ++i) {
    EXPECT_EQ(a[i].mass_kg, b[i].mass_kg);
    EXPECT_LE(std::fabs(a[i].mass_kg / nominal.mass_kg - 1.0), 0.1);
    EXPECT_LE(std::fabs(a[i].motor.time_constant_s / 0.02 - 1.0), 0.3 + 1e-12);
    EXPECT_EQ(a[i].inertia_kg_m2, nominal.inertia_kg_m2);  // not spread
    lo = std::min(lo, a[i].mass_kg), hi = std::max(hi, a[i].mass_kg);
  }
  EXPECT_LT(lo, 1.85);  // 50 uniform draws cover most of ±10 %
  EXPECT_GT(hi, 2.15);

  Airframe identified = nominal;
  identified.motor.time_constant_ci95_s = Interval{0.030, 0.040};
  s.motor_from_identified_intervals = true;
  for (const Airframe& x : SpreadAirframes(identified, s)) {
    EXPECT_GE(x.motor.time_constant_s, x.mass_kg == nominal.mass_kg ? 0.02 : 0.030);
    if (x.mass_kg != nominal.mass_kg) {
      EXPECT_LE(x.motor.time_constant_s, 0.040);
    }
  }
}

TEST(Spread, BodyQuantitiesFromIdentifiedIntervals) {
  Spread off;
  off.samples = 200;
  off.mass_fraction = 0.1;
  off.inertia_fraction = 0.2;
  off.thrust_coefficient_fraction = 0.1;
  off.motor_time_constant_fraction = 0.3;
  off.motor_delay_fraction = 0.2;
  off.seed = 5;
  const Airframe nominal = test::PaperAirframe(0.02, 0.004);
  Airframe identified = nominal;
  const std::array<Interval, 3> inertia{{{0.010, 0.012}, {0.0105, 0.0110}, {0.012, 0.013}}};
  const Interval thrust{3.0e-5, 3.2e-5}, torque{7.0e-7, 8.0e-7};
  identified.inertia_ci95_kg_m2 = inertia;
  identified.thrust_coefficient_ci95_N_per_rad2_s2 = thrust;
  identified.torque_coefficient_ci95_Nm_per_rad2_s2 = torque;

  // Flag off: the intervals change nothing, draw for draw.
  const auto before = SpreadAirframes(nominal, off), with_intervals = SpreadAirframes(identified, off);
  ASSERT_EQ(before.size(), 201u);
  ASSERT_EQ(with_intervals.size(), before.size());
  for (std::size_t i = 0; i < before.size(); ++i) {
    EXPECT_EQ(with_intervals[i].mass_kg, before[i].mass_kg);
    EXPECT_EQ(with_intervals[i].inertia_kg_m2, before[i].inertia_kg_m2);
    EXPECT_EQ(with_intervals[i].thrust_coefficient_N_per_rad2_s2, before[i].thrust_coefficient_N_per_rad2_s2);
    EXPECT_EQ(with_intervals[i].torque_coefficient_Nm_per_rad2_s2, nominal.torque_coefficient_Nm_per_rad2_s2);
    EXPECT_EQ(with_intervals[i].motor.time_constant_s, before[i].motor.time_constant_s);
    EXPECT_EQ(with_intervals[i].motor.delay_s, before[i].motor.delay_s);
  }

  // Flag on: inertia, c_T and c_Q inside their intervals; the other draws as with the flag off.
  Spread on = off;
  on.airframe_from_identified_intervals = true;
  const auto a = SpreadAirframes(identified, on), b = SpreadAirframes(identified, on);
  ASSERT_EQ(a.size(), before.size());
  EXPECT_EQ(a[0].inertia_kg_m2, nominal.inertia_kg_m2);  // nominal first, untouched
  EXPECT_EQ(a[0].torque_coefficient_Nm_per_rad2_s2, nominal.torque_coefficient_Nm_per_rad2_s2);
  auto inside = [](double value, const Interval& ci) { return value >= ci.lo && value <= ci.hi; };
  double torque_lo = INFINITY, torque_hi = 0.0;
  for (std::size_t i = 1; i < a.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(inside(a[i].inertia_kg_m2[k], inertia[static_cast<std::size_t>(k)])) << i << " " << k;
      EXPECT_EQ(a[i].inertia_kg_m2[k], b[i].inertia_kg_m2[k]);  // deterministic for the seed
    }
    EXPECT_TRUE(inside(a[i].thrust_coefficient_N_per_rad2_s2, thrust)) << i;
    EXPECT_TRUE(inside(a[i].torque_coefficient_Nm_per_rad2_s2, torque)) << i;
    EXPECT_EQ(a[i].thrust_coefficient_N_per_rad2_s2, b[i].thrust_coefficient_N_per_rad2_s2);
    EXPECT_EQ(a[i].torque_coefficient_Nm_per_rad2_s2, b[i].torque_coefficient_Nm_per_rad2_s2);
    EXPECT_EQ(a[i].mass_kg, before[i].mass_kg);
    EXPECT_EQ(a[i].motor.time_constant_s, before[i].motor.time_constant_s);
    EXPECT_EQ(a[i].motor.delay_s, before[i].motor.delay_s);
    EXPECT_NE(a[i].inertia_kg_m2.x(), a[i].inertia_kg_m2.y());  // three draws, not one factor
    torque_lo = std::min(torque_lo, a[i].torque_coefficient_Nm_per_rad2_s2);
    torque_hi = std::max(torque_hi, a[i].torque_coefficient_Nm_per_rad2_s2);
  }
  EXPECT_LT(torque_lo, 7.1e-7);  // 200 uniform draws cover most of the interval
  EXPECT_GT(torque_hi, 7.9e-7);
  Spread other_seed = on;
  other_seed.seed = 6;
  EXPECT_NE(SpreadAirframes(identified, other_seed)[1].thrust_coefficient_N_per_rad2_s2,
            a[1].thrust_coefficient_N_per_rad2_s2);

  // Normal: σ = half-width / 1.96, so about 95 % of the draws fall inside.
  Spread normal = on;
  normal.distribution = Spread::Distribution::kNormal;
  int thrust_inside = 0;
  double thrust_sum = 0.0;
  const auto n = SpreadAirframes(identified, normal);
  for (std::size_t i = 1; i < n.size(); ++i) {
    thrust_inside += inside(n[i].thrust_coefficient_N_per_rad2_s2, thrust) ? 1 : 0;
    thrust_sum += n[i].thrust_coefficient_N_per_rad2_s2;
  }
  EXPECT_GE(thrust_inside, 180);
  EXPECT_LE(thrust_inside, 199);
  EXPECT_NEAR(thrust_sum / 200.0, 3.1e-5, 0.02e-5);

  // Only c_T identified: the inertia keeps its fraction (the flag-off draw), c_Q stays nominal.
  Airframe thrust_only = nominal;
  thrust_only.thrust_coefficient_ci95_N_per_rad2_s2 = thrust;
  const auto t = SpreadAirframes(thrust_only, on);
  for (std::size_t i = 1; i < t.size(); ++i) {
    EXPECT_EQ(t[i].inertia_kg_m2, before[i].inertia_kg_m2);
    EXPECT_EQ(t[i].torque_coefficient_Nm_per_rad2_s2, nominal.torque_coefficient_Nm_per_rad2_s2);
    EXPECT_TRUE(inside(t[i].thrust_coefficient_N_per_rad2_s2, thrust)) << i;
  }
}

}  // namespace
}  // namespace quadtune
