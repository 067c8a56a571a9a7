// Monte-Carlo validation (optimize/validation): the exact binomial interval against its closed forms, a
// case the same whatever the batch, the sample count and the thread count, and failures counted by the
// problem's own limits.
#include "optimize/validation.hpp"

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
  EXPECT_EQ(a.quantities.mass_factor, b.quantities.mass_factor);
  EXPECT_EQ(a.quantities.inertia_x_factor, b.quantities.inertia_x_factor);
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
  for (const ValidationCase& c : all.cases) widest = std::max(widest, std::fabs(c.quantities.mass_factor - 1.0));
  EXPECT_LE(widest, 0.1);
  EXPECT_GT(widest, 0.08);
  const ValidationResult wide = ValidateGains(file.problem, gains, {.samples = 50, .widen = 3.0, .threads = 2});
  double wider = 0.0;
  for (const ValidationCase& c : wide.cases) wider = std::max(wider, std::fabs(c.quantities.mass_factor - 1.0));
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

}  // namespace
}  // namespace quadtune
