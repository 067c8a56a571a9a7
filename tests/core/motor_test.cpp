// The motor model (docs/model.md §1.3, paper Eq. 2 corrected): Ω(s) = e^(−τs)/(T_m s + 1)·Ω_cmd(s). A
// command step from Ω0 to Ω1 at t = 0 must give Ω = Ω0 up to t = τ and
//   Ω(t) = Ω1 + (Ω0 − Ω1)·exp(−(t − τ)/T_m)   after it,
// with T_m the fall time constant when the speed decreases.
#include <cmath>

#include <gtest/gtest.h>

#include "core/plant.hpp"
#include "tests/core/paper_airframe.hpp"
#include "tests/core/report.hpp"

namespace quadtune {
namespace {

constexpr double kStep = 1e-3;
constexpr double kDuration = 0.2;  // 10 T_m: the transient is over

double Analytic(double t, double w0, double w1, double tau, double time_constant) {
  return t <= tau ? w0 : w1 + (w0 - w1) * std::exp(-(t - tau) / time_constant);
}

// Largest deviation of the simulated rotor speed from the analytic step response, each sample's
// deviation divided by `allowed(t)`; also checks Ω = Ω0 exactly at the samples t ≤ τ.
template <class Allowed>
double WorstRatio(const Airframe& airframe, double w0, double w1, double tau_true, double time_constant,
                  Allowed&& allowed) {
  Plant plant(airframe, kStep);
  PlantState s;
  s.rotor_speed_rad_s.setConstant(w0);  // the delay line holds Ω0: the command before t = 0
  plant.Reset(s);
  double worst = 0.0;
  const long steps = std::lround(kDuration / kStep);
  for (long k = 0; k < steps; ++k) {
    plant.Step(Eigen::Vector4d::Constant(w1));
    const double t = plant.time_s();
    const Eigen::Vector4d& w = plant.state().rotor_speed_rad_s;
    EXPECT_EQ(w, Eigen::Vector4d::Constant(w[0])) << "all four motors see the same command";
    if (t <= tau_true - 1e-12) {
      EXPECT_EQ(w[0], w0) << "t = " << t;
    }
    worst = std::max(worst, std::fabs(w[0] - Analytic(t, w0, w1, tau_true, time_constant)) / allowed(t));
  }
  return worst;
}

// The error classical RK4 (docs/model.md §1.6) makes on this linear equation: it multiplies the deviation
// by R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 per step, z = −h/T_m = −0.05, instead of e^z; |R − e^z| ≈
// |z|⁵/120 = 2.6e-9, so after n steps the error is ≈ n·2.6e-9·e^(−0.05 n)·|ΔΩ|, at most 1.9e-8·|ΔΩ|
// (n = 20). Allow 3e-8·|ΔΩ| plus round-off. (A plant that solves the lag exactly, as core/plant.cpp
// does, stays at round-off; both are accepted.)
double Rk4Allowance(double delta) { return 3e-8 * std::fabs(delta) + 1e-12 * 500.0; }

TEST(MotorStep, WholeStepDelayRise) {
  const Airframe airframe = test::PaperAirframe(0.02, 0.004);
  const double w0 = 400.0, w1 = 500.0;
  const double ratio = WorstRatio(airframe, w0, w1, 0.004, 0.02, [&](double) { return Rk4Allowance(w1 - w0); });
  EXPECT_LE(ratio, 1.0);
  test::Report("error_over_allowance", ratio, 1.0);
}

// τ = 4.3 ms is not a multiple of the 1 ms step. The motors see Ω0 on [4, 4.3) ms and Ω1 after;
// the plant (core/plant.hpp) solves the lag exactly on both pieces of that step, so the samples must
// match the analytic response to the same allowance as a whole-step delay. Rounding the delay to 4 or
// 5 steps instead gives 0.014·ΔΩ or 0.034·ΔΩ at 5 ms, far over this bound (the last two checks).
TEST(MotorStep, FractionalDelayRise) {
  const double tau = 0.0043, T = 0.02, w0 = 400.0, w1 = 500.0;
  const auto allowed = [&](double) { return Rk4Allowance(w1 - w0); };
  const double ratio = WorstRatio(test::PaperAirframe(T, tau), w0, w1, tau, T, allowed);
  EXPECT_LE(ratio, 1.0);
  test::Report("error_over_allowance", ratio, 1.0);
  // The same bound rejects a delay rounded to whole steps.
  for (const double rounded : {0.004, 0.005}) {
    const double wrong = WorstRatio(test::PaperAirframe(T, rounded), w0, w1, tau, T, allowed);
    EXPECT_GT(wrong, 1e3) << "delay " << rounded << " s must not pass for 4.3 ms";
  }
}

// A fractional delay on a falling step with separate constants: the switch inside the step and the
// fall constant are both taken exactly.
TEST(MotorStep, FractionalDelayFallWithOwnConstant) {
  Airframe airframe = test::PaperAirframe(0.02, 0.0067);
  airframe.motor.time_constant_fall_s = 0.035;
  const double ratio =
      WorstRatio(airframe, 500.0, 420.0, 0.0067, 0.035, [&](double) { return Rk4Allowance(80.0); });
  EXPECT_LE(ratio, 1.0);
  test::Report("error_over_allowance", ratio, 1.0);
}

// Falling speed uses time_constant_fall_s; rising speed keeps time_constant_s.
TEST(MotorStep, RiseAndFallTimeConstantsDiffer) {
  Airframe airframe = test::PaperAirframe(0.02, 0.004);
  airframe.motor.time_constant_fall_s = 0.05;
  const double lo = 400.0, hi = 500.0;
  const double rise = WorstRatio(airframe, lo, hi, 0.004, 0.02, [&](double) { return Rk4Allowance(hi - lo); });
  const double fall = WorstRatio(airframe, hi, lo, 0.004, 0.05, [&](double) { return Rk4Allowance(hi - lo); });
  EXPECT_LE(rise, 1.0);
  EXPECT_LE(fall, 1.0);
  // A fall with the rise constant is far off: e^(−t/0.02) vs e^(−t/0.05) differ by up to 0.33·ΔΩ.
  const double fall_with_rise_constant =
      WorstRatio(airframe, hi, lo, 0.004, 0.02, [&](double) { return Rk4Allowance(hi - lo); });
  EXPECT_GT(fall_with_rise_constant, 1e3);
}

// Ideal motors (T_m = 0) with a whole-step delay: Ω jumps from Ω0 to Ω1 exactly at τ.
TEST(MotorStep, IdealMotorWithDelayJumps) {
  const Airframe airframe = test::PaperAirframe(0.0, 0.004);
  Plant plant(airframe, kStep);
  PlantState s;
  s.rotor_speed_rad_s.setConstant(400.0);
  plant.Reset(s);
  for (int k = 1; k <= 10; ++k) {
    plant.Step(Eigen::Vector4d::Constant(500.0));
    // The sample at t_k is the speed held over the step [t_(k−1), t_k).
    const double expected = plant.time_s() <= 0.004 + 1e-12 ? 400.0 : 500.0;
    EXPECT_EQ(plant.state().rotor_speed_rad_s[0], expected) << "t = " << plant.time_s();
  }
}

// Commands are clamped to [Ω_min, Ω_max] before they enter the delay line.
TEST(MotorStep, CommandsAreClampedToTheSpeedLimits) {
  Airframe airframe = test::PaperAirframe();
  airframe.motor.speed_min_rad_s = 100.0;
  Plant plant(airframe, kStep);
  plant.Step(Eigen::Vector4d(-50.0, 50.0, 900.0, 1e9));
  EXPECT_EQ(plant.state().rotor_speed_rad_s, Eigen::Vector4d(100.0, 100.0, 800.0, 800.0));
}

}  // namespace
}  // namespace quadtune
