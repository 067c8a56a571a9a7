// Monte-Carlo validation (optimize/validation): the exact binomial interval against its closed forms, a
// case the same whatever the batch, the sample count and the thread count, and failures counted by the
// problem's own limits.
#include "optimize/validation.hpp"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "io/gains_file.hpp"
#include "io/problem_file.hpp"
#include "tests/test_data.hpp"

namespace quadtune {
namespace {

TEST(ClopperPearson, MatchesItsClosedFormsAtTheEnds) {
  // x = 0: upper = 1 − (α/2)^(1/n); x = n: lower = (α/2)^(1/n) (the beta quantiles reduce to powers).
  for (const int n : {1, 10, 1000, 100000}) {
    double lo = 0.0, hi = 0.0;
    ClopperPearson95(0, n, lo, hi);
    EXPECT_EQ(lo, 0.0);
    EXPECT_NEAR(hi, 1.0 - std::pow(0.025, 1.0 / n), 1e-12);
    ClopperPearson95(n, n, lo, hi);
    EXPECT_NEAR(lo, std::pow(0.025, 1.0 / n), 1e-12);
    EXPECT_EQ(hi, 1.0);
  }
  // 0 failures of 1000 still allow 0.37 %: what "no failure seen" is worth.
  double lo = 0.0, hi = 0.0;
  ClopperPearson95(0, 1000, lo, hi);
  EXPECT_NEAR(hi, 0.003682, 1e-6);
  // x = 1 of n: lower = 1 − (1 − α/2)^(1/n); and the symmetric case 5 of 10 is symmetric about 1/2.
  ClopperPearson95(1, 50, lo, hi);
  EXPECT_NEAR(lo, 1.0 - std::pow(0.975, 1.0 / 50), 1e-12);
  ClopperPearson95(5, 10, lo, hi);
  EXPECT_NEAR(lo + hi, 1.0, 1e-12);
  EXPECT_NEAR(lo, 0.187086, 1e-6);
}

class DefaultProblem : public ::testing::Test {
 protected:
  ProblemFile file = ReadProblemFile(test::SourceDir() / "configs/problems/dclipid_paper.yaml");
  ControllerParams gains = ReadGainsFile(test::SourceDir() / "configs/gains/dclipid_paper_table1.yaml", "dclipid").params;
};

void ExpectSameCase(const ValidationCase& a, const ValidationCase& b) {
  EXPECT_EQ(a.sample, b.sample);
  EXPECT_EQ(a.quantities, b.quantities);
  EXPECT_EQ(a.cost, b.cost);  // bits
  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (std::size_t i = 0; i < a.runs.size(); ++i) EXPECT_EQ(a.runs[i].overshoot_percent, b.runs[i].overshoot_percent);
  EXPECT_EQ(a.failed, b.failed);
}

TEST_F(DefaultProblem, ACaseIsTheSameForAnyBatchSampleCountAndThreadCount) {
  const ValidationResult all = ValidateGains(file.problem, gains, {.samples = 60, .threads = 2});
  ASSERT_EQ(all.cases.size(), 60u);
  const ValidationResult batched = ValidateGains(file.problem, gains, {.samples = 60, .threads = 1, .batch = 7});
  for (std::size_t k = 0; k < 60; ++k) ExpectSameCase(batched.cases[k], all.cases[k]);
  for (const int k : {0, 3, 41, 59}) {
    const ValidationResult one = ValidateGains(file.problem, gains, {.samples = 1, .first_sample = k, .threads = 1});
    ExpectSameCase(one.cases[0], all.cases[static_cast<std::size_t>(k)]);
  }
  const ValidationResult few = ValidateGains(file.problem, gains, {.samples = 5, .threads = 1});
  for (std::size_t k = 0; k < 5; ++k) ExpectSameCase(few.cases[k], all.cases[k]);
  // The draws are the spread's: mass within ±10 % (the problem's fraction), wider with --widen.
  double widest = 0.0;
  for (const ValidationCase& c : all.cases) widest = std::max(widest, std::fabs(c.quantities[0] - 1.0));
  EXPECT_LE(widest, 0.1);
  EXPECT_GT(widest, 0.08);
  const ValidationResult wide = ValidateGains(file.problem, gains, {.samples = 50, .widen = 3.0, .threads = 2});
  double wider = 0.0;
  for (const ValidationCase& c : wide.cases) wider = std::max(wider, std::fabs(c.quantities[0] - 1.0));
  EXPECT_GT(wider, 0.1);
}

TEST_F(DefaultProblem, FailuresAreTheProblemsLimitsBroken) {
  Problem strict = file.problem;
  strict.limits.max_overshoot_percent = 1.0;  // the bundled gains overshoot the step by ~27 %
  const ValidationResult r = ValidateGains(strict, gains, {.samples = 20, .threads = 2});
  EXPECT_EQ(r.failures, 20);
  EXPECT_EQ(r.failure_probability, 1.0);
  EXPECT_NEAR(r.lower_95, std::pow(0.025, 1.0 / 20), 1e-12);
  EXPECT_NE(r.cases[0].why.find("step: overshoot"), std::string::npos) << r.cases[0].why;
  Problem lax = file.problem;
  lax.limits.max_overshoot_percent = 1e3;
  lax.limits.max_saturated_fraction = 1.0;
  const ValidationResult none = ValidateGains(lax, gains, {.samples = 20, .threads = 2});
  EXPECT_EQ(none.failures, 0);
  for (const ValidationCase& c : none.cases) EXPECT_TRUE(c.why.empty());
}

// Dispersions that hold every quantity at its nominal value fly exactly the nominal vehicle: the
// dispersion path (given cases, their worlds and their own noise seeds) changes nothing else.
TEST_F(DefaultProblem, NominalDispersionsFlyTheNominalVehicleToTheBit) {
  Dispersions d;
  DispersedQuantity mass;
  mass.kind = DispersedKind::kMassFactor, mass.lower = 1.0, mass.upper = 1.0;
  DispersedQuantity latency;
  latency.kind = DispersedKind::kLatency, latency.lower = 0.0, latency.upper = 0.0;
  d.quantities = {mass, latency};
  const ValidationResult r = ValidateGains(file.problem, gains, {.samples = 3, .dispersions = d, .threads = 2});
  Problem nominal = file.problem;
  nominal.initial = gains;
  nominal.tuned_parameters.clear(), nominal.ties.clear(), nominal.bounds.clear();
  nominal.spread = Spread{};  // the nominal airframe alone
  const Objective objective(nominal);
  const Evaluation e = objective.EvaluateDetailed(objective.InitialVector(), 1);
  ASSERT_EQ(r.quantity_names, (std::vector<std::string>{"mass_factor", "latency_s"}));
  for (const ValidationCase& c : r.cases) {
    ASSERT_EQ(c.runs.size(), e.runs.size());
    for (std::size_t i = 0; i < e.runs.size(); ++i) {
      EXPECT_EQ(c.runs[i].cost, e.runs[i].cost);
      EXPECT_EQ(c.runs[i].overshoot_percent, e.runs[i].overshoot_percent);
    }
  }
}

TEST_F(DefaultProblem, DispersedCasesAreTheSameForAnyBatchAndThreadCountAndFollowTheirDraws) {
  const Dispersions d = ReadDispersionsFile(test::SourceDir() / "configs/dispersions/paper_quad.yaml", file.problem.airframe);
  const ValidationResult all = ValidateGains(file.problem, gains, {.samples = 24, .dispersions = d, .threads = 2});
  const ValidationResult batched = ValidateGains(file.problem, gains, {.samples = 24, .dispersions = d, .threads = 1, .batch = 5});
  for (std::size_t k = 0; k < 24; ++k) ExpectSameCase(batched.cases[k], all.cases[k]);
  const ValidationResult one = ValidateGains(file.problem, gains, {.samples = 1, .first_sample = 13, .dispersions = d, .threads = 1});
  ExpectSameCase(one.cases[0], all.cases[13]);
  // More motor lag and latency cost more: the cases' step costs rise with the lag drawn (rank correlation).
  std::vector<std::pair<double, double>> lag_cost;
  const std::size_t lag = 3;  // motor_time_constant_s, the file's fourth quantity
  ASSERT_EQ(all.quantity_names[lag], "motor_time_constant_s");
  for (const ValidationCase& c : all.cases) lag_cost.emplace_back(c.quantities[lag], c.runs[0].cost);
  std::sort(lag_cost.begin(), lag_cost.end());
  double low = 0.0, high = 0.0;
  for (std::size_t i = 0; i < 12; ++i) low += lag_cost[i].second, high += lag_cost[i + 12].second;
  EXPECT_GT(high, low);
}

TEST_F(DefaultProblem, MarginsPerCaseAreTheCoarseSweepOnTheCasesAirframeAndFailBelowTheLimits) {
  Dispersions d;
  DispersedQuantity lag;
  lag.kind = DispersedKind::kMotorDelay, lag.lower = 0.0, lag.upper = 0.03;
  d.quantities = {lag};
  const std::vector<LoopId> loops = {{LoopId::Kind::kRate, 0}};
  const MarginLimits limits{.min_gain_margin_db = 6.0, .min_phase_margin_deg = 45.0, .max_peak_sensitivity_db = kNoMargin};
  Problem lax = file.problem;  // no run limits: the margins alone decide
  lax.limits.max_overshoot_percent = 1e4;
  lax.limits.max_saturated_fraction = 1.0;
  const ValidationResult r = ValidateGains(
      lax, gains,
      {.samples = 12, .dispersions = d, .margins = true, .margin_limits = limits, .margin_loops = loops, .threads = 2});
  // Case 0 measured again by hand: the controller on the nominal model, the plant with the drawn delay.
  Airframe plant = file.problem.airframe;
  plant.motor.delay_s = r.cases[0].quantities[0];
  MarginOptions options = CoarseMarginOptions(gains, file.problem.simulation.physics_rate_hz);
  options.plant_airframe = &plant;
  const LoopMargins m = MeasureLoopMargins(file.problem.airframe, gains, loops[0], options);
  ASSERT_EQ(r.cases[0].margins.size(), 1u);
  EXPECT_EQ(r.cases[0].margins[0].phase_margin_deg, m.phase_margin_deg);
  EXPECT_EQ(r.cases[0].margins[0].gain_margin_db, m.gain_margin_db);
  // A pure delay τ takes ω_c·τ of phase: the phase margin falls as the delay drawn grows, and the cases
  // below 45° fail by their margins.
  std::vector<std::pair<double, double>> delay_pm;
  int margin_failures = 0;
  for (const ValidationCase& c : r.cases) {
    ASSERT_TRUE(c.margins[0].valid);
    delay_pm.emplace_back(c.quantities[0], c.margins[0].phase_margin_deg);
    const bool below = c.margins[0].phase_margin_deg < 45.0 || c.margins[0].gain_margin_db < 6.0;
    EXPECT_EQ(c.failed, below) << c.why;
    if (below) {
      EXPECT_TRUE(c.why.starts_with("margins rate roll: ")) << c.why;
      ++margin_failures;
    }
  }
  std::sort(delay_pm.begin(), delay_pm.end());
  for (std::size_t i = 1; i < delay_pm.size(); ++i) EXPECT_LT(delay_pm[i].second, delay_pm[i - 1].second + 1e-9);
  EXPECT_GT(margin_failures, 0);
}

}  // namespace
}  // namespace quadtune
