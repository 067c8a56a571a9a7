// The model the residuals simulate (optimize/motor_residuals.hpp) against the analytic step response and
// its linear-in-levels form, the robust loss, and step detection with its quality flags.
#include "optimize/motor_steps.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "optimize/motor_residuals.hpp"

namespace quadtune {
namespace {

// A segment sampled every `dt` from 0 to `duration`, one command step from u0 to u1 at `step_s`.
MotorSegment OneStep(double dt, double duration, double step_s, double u0, double u1) {
  MotorSegment s;
  for (double t = 0.0; t <= duration + 1e-12; t += dt) {
    s.time_s.push_back(t);
    s.speed_rad_s.push_back(0.0);
  }
  s.throttle_before = u0;
  s.change_time_s = {step_s};
  s.change_throttle = {u1};
  return s;
}

TEST(MotorResiduals, StepResponseIsTheAnalyticFirstOrderPlusDelay) {
  const MotorSegment s = OneStep(0.004, 0.4, 0.1, 0.2, 0.7);
  const double k = 3000.0, p = 100.0, T = 0.031, tau = 0.0137;
  std::vector<double> w(s.time_s.size());
  const double w0 = k * 0.2 + p, w1 = k * 0.7 + p;
  SimulateMotorSegment(s, T, 0.05, tau, w0, k, p, w.data());
  for (std::size_t j = 0; j < w.size(); ++j) {
    const double t = s.time_s[j];
    const double expected = t < 0.1 + tau ? w0 : w1 + (w0 - w1) * std::exp(-(t - 0.1 - tau) / T);
    EXPECT_NEAR(w[j], expected, 1e-9 * w1) << "t = " << t;
  }
  // Falling uses the fall constant.
  const MotorSegment down = OneStep(0.004, 0.4, 0.1, 0.7, 0.2);
  SimulateMotorSegment(down, T, 0.05, tau, w1, k, p, w.data());
  const double t = down.time_s[60];
  EXPECT_NEAR(w[60], w0 + (w1 - w0) * std::exp(-(t - 0.1 - tau) / 0.05), 1e-9 * w1);
}

TEST(MotorResiduals, TheDelayIsContinuousBetweenSamples) {
  // Moving τ by a fraction of a sample moves the response smoothly: finite differences from both
  // sides agree and are not zero (a delay rounded to whole samples would give zero).
  const MotorSegment s = OneStep(0.005, 0.3, 0.1, 0.2, 0.7);
  const double k = 3000.0, p = 100.0, T = 0.03, tau = 0.0137, h = 1e-7;
  std::vector<double> a(s.time_s.size()), b(a.size()), c(a.size());
  SimulateMotorSegment(s, T, T, tau - h, 700.0, k, p, a.data());
  SimulateMotorSegment(s, T, T, tau, 700.0, k, p, b.data());
  SimulateMotorSegment(s, T, T, tau + h, 700.0, k, p, c.data());
  const std::size_t j = 25;  // t = 0.125 s, inside the rise
  const double left = (b[j] - a[j]) / h, right = (c[j] - b[j]) / h;
  EXPECT_LT(left, -1000.0);  // more delay: lower speed during the rise
  EXPECT_NEAR(left, right, 1e-3 * std::fabs(left));
}

TEST(MotorResiduals, LinearBasisReproducesTheSimulation) {
  MotorSegment s = OneStep(0.003, 0.5, 0.05, 0.3, 0.8);
  s.change_time_s.push_back(0.25);
  s.change_throttle.push_back(0.1);
  std::vector<double> basis, w(s.time_s.size());
  const double T = 0.04, tau = 0.0219, w0 = 1234.0, k = 2500.0, p = -80.0;
  LinearMotorBasis(s, T, tau, basis);
  SimulateMotorSegment(s, T, T, tau, w0, k, p, w.data());
  for (std::size_t j = 0; j < w.size(); ++j) {
    EXPECT_NEAR(basis[3 * j] * w0 + basis[3 * j + 1] * k + basis[3 * j + 2] * p, w[j], 1e-9 * 2500.0);
  }
}

TEST(MotorResiduals, RobustResidualSquaresToTheLoss) {
  for (const double r : {-10.0, -3.5, -1.0, 0.0, 0.5, 2.9, 3.0, 7.0, 100.0}) {
    EXPECT_DOUBLE_EQ(RobustResidual(r, RobustLoss::kNone, 3.0), r);
    const double h = RobustResidual(r, RobustLoss::kHuber, 3.0);
    const double huber = std::fabs(r) <= 3.0 ? r * r : 2.0 * 3.0 * std::fabs(r) - 9.0;
    EXPECT_NEAR(h * h, huber, 1e-12 * (1.0 + huber));
    EXPECT_EQ(std::signbit(h), std::signbit(r));
    const double c = RobustResidual(r, RobustLoss::kCauchy, 3.0);
    EXPECT_NEAR(c * c, 9.0 * std::log1p(r * r / 9.0), 1e-9 * (1.0 + r * r));
  }
}

// A channel sampled every 10 ms with the given throttle per sample and a speed following it.
MotorChannel Channel(const std::vector<double>& throttle, double dt = 0.01) {
  MotorChannel c;
  c.name = "test";
  for (std::size_t i = 0; i < throttle.size(); ++i) {
    c.time_s.push_back(dt * static_cast<double>(i));
    c.throttle.push_back(throttle[i]);
    c.speed_rad_s.push_back(500.0 + 3000.0 * throttle[i] + ((i % 2) ? 3.0 : -3.0));
  }
  return c;
}

std::vector<double> Levels(std::initializer_list<std::pair<int, double>> runs) {
  std::vector<double> v;
  for (const auto& [n, u] : runs) v.insert(v.end(), n, u);
  return v;
}

TEST(MotorSteps, FindsStepsMergesBurstsAndCutsWindows) {
  // Steps at samples 100 (up), 105 (up again 50 ms later: one burst), 300 (down).
  const MotorChannel c = Channel(Levels({{100, 0.2}, {5, 0.5}, {195, 0.8}, {200, 0.3}}));
  const std::vector<MotorStep> steps = DetectMotorSteps({c}, {});
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[0].step_times_s.size(), 2u);
  EXPECT_TRUE(steps[0].rises);
  EXPECT_FALSE(steps[0].falls);
  EXPECT_DOUBLE_EQ(steps[0].throttle_from, 0.2);
  EXPECT_DOUBLE_EQ(steps[0].throttle_to, 0.5);
  EXPECT_NEAR(c.time_s[steps[0].begin], 0.8, 0.011);      // 0.2 s before the first step
  EXPECT_NEAR(c.time_s[steps[0].end - 1], 1.65, 0.011);   // 0.6 s after the last step of the burst
  EXPECT_NEAR(c.time_s[steps[1].begin], 2.8, 0.011);
  EXPECT_TRUE(steps[1].falls);
  EXPECT_FALSE(steps[1].rises);
  EXPECT_NEAR(c.time_s[steps[1].end - 1], 3.6, 0.011);
  EXPECT_TRUE(steps[0].quality.usable());
  EXPECT_TRUE(steps[1].quality.usable());
  EXPECT_NEAR(steps[0].quality.sample_rate_hz, 100.0, 1e-6);
  EXPECT_NEAR(steps[0].quality.throttle_range, 0.6, 1e-12);
  EXPECT_GT(steps[0].quality.signal_to_noise, 100.0);
  EXPECT_EQ(steps[0].quality.saturated_fraction, 0.0);
}

TEST(MotorSteps, RampsCountAsDirections) {
  std::vector<double> u = Levels({{100, 0.1}, {10, 0.7}});
  for (int i = 0; i < 12; ++i) u.push_back(0.7 - 0.04 * i);  // ramp down by 0.44 in changes below the threshold
  u.insert(u.end(), 100, 0.25);
  const std::vector<MotorStep> steps = DetectMotorSteps({Channel(u)}, {});
  ASSERT_EQ(steps.size(), 1u);
  EXPECT_TRUE(steps[0].rises);
  EXPECT_TRUE(steps[0].falls);
}

TEST(MotorSteps, FlagsGapsStoppedMotorsDisarmedCommandsAndTruncation) {
  MotorChannel c = Channel(Levels({{100, 0.2}, {100, 0.6}, {100, 0.0}, {100, 0.5}, {100, 0.3}, {5, 0.8}}));
  // A 100 ms interval 10 ms after the first step (samples 102..110 removed).
  c.time_s.erase(c.time_s.begin() + 102, c.time_s.begin() + 111);
  c.throttle.erase(c.throttle.begin() + 102, c.throttle.begin() + 111);
  c.speed_rad_s.erase(c.speed_rad_s.begin() + 102, c.speed_rad_s.begin() + 111);
  c.driven.assign(c.time_s.size(), true);
  for (std::size_t i = 0; i < c.time_s.size(); ++i) {
    if (c.throttle[i] == 0.0) {
      c.driven[i] = false;  // DShot 0
      c.speed_rad_s[i] = 0.0;
    }
  }
  const std::vector<MotorStep> steps = DetectMotorSteps({c}, {});
  ASSERT_EQ(steps.size(), 5u);
  const StepQuality& gap = steps[0].quality;
  EXPECT_TRUE(gap.flags & kExcludeLoggingGap);
  EXPECT_NEAR(gap.gap_over_response.length_s, 0.1, 1e-9);
  EXPECT_NEAR(gap.gap_after_step_s, 0.01, 1e-9);
  EXPECT_NEAR(gap.max_interval_s, 0.1, 1e-9);
  EXPECT_TRUE(steps[1].quality.flags & kExcludeNotDriven);
  EXPECT_TRUE(steps[1].quality.flags & kExcludeStopped);
  EXPECT_GT(steps[1].quality.saturated_fraction, 0.2);
  EXPECT_TRUE(steps[2].quality.flags & kExcludeNotDriven);
  EXPECT_TRUE(steps[3].quality.usable());
  EXPECT_TRUE(steps[4].quality.flags & kExcludeTruncated);  // 40 ms of log after the last step
  // Widening the response window moves a gap from "elsewhere" to "over the response".
  std::vector<MotorStep> late = steps;
  late[3].quality.gaps = {{c.time_s.back() - 0.35, 0.05}};
  CheckGapsOverResponse(0.15, late);
  EXPECT_TRUE(late[3].quality.flags & kWarnGap);
  EXPECT_TRUE(late[3].quality.usable());
}

TEST(MotorSteps, ChannelsAreValidated) {
  MotorChannel c = Channel(Levels({{10, 0.2}}));
  c.time_s[5] = c.time_s[4] - 0.001;
  EXPECT_THROW((void)DetectMotorSteps({c}, {}), std::invalid_argument);
  c = Channel(Levels({{10, 0.2}}));
  c.speed_rad_s.pop_back();
  EXPECT_THROW((void)DetectMotorSteps({c}, {}), std::invalid_argument);
  c = Channel(Levels({{10, 0.2}}));
  c.throttle[3] = NAN;
  EXPECT_THROW((void)DetectMotorSteps({c}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace quadtune
