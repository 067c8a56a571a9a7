// The discrete PID (core/pid, paper Eq. 14 with the derivative on the measurement) against what its
// law must do: the proportional, integral and derivative parts on inputs with known answers, the
// derivative low-pass's step response, the clamps, no kick on the first call or at setpoint steps,
// and a closed loop around a first-order plant settling with zero steady-state error.
#include <cmath>

#include <gtest/gtest.h>

#include "core/pid.hpp"

namespace quadtune {
namespace {

constexpr double kDt = 1e-3;

TEST(Pid, ProportionalPartIsGainTimesError) {
  Pid pid({.kp = 2.5}, {}, kDt);
  EXPECT_DOUBLE_EQ(pid.Update(1.0, 0.2), 2.5 * 0.8);
  EXPECT_DOUBLE_EQ(pid.Update(-1.0, 0.2), 2.5 * -1.2);
}

TEST(Pid, IntegralOfAConstantErrorGrowsLinearly) {
  Pid pid({.ki = 4.0}, {.integrator_limit = 100.0}, kDt);
  double u = 0.0;
  for (int k = 0; k < 500; ++k) u = pid.Update(0.5, 0.0);  // 0.5 s of e = 0.5
  EXPECT_NEAR(u, 4.0 * 0.5 * 0.5, 1e-12);  // ki·e·t
}

TEST(Pid, IntegratorAndOutputAreClamped) {
  Pid pid({.kp = 1.0, .ki = 100.0}, {.integrator_limit = 0.3, .output_limit = 1.0}, kDt);
  double u = 0.0;
  for (int k = 0; k < 1000; ++k) u = pid.Update(0.5, 0.0);
  EXPECT_DOUBLE_EQ(u, 0.5 + 0.3);  // P + the integrator at its limit
  EXPECT_DOUBLE_EQ(pid.Update(10.0, 0.0), 1.0);  // output limit
  EXPECT_DOUBLE_EQ(pid.Update(-10.0, 0.0), -1.0);
}

TEST(Pid, DerivativeOfARampSettlesToGainTimesSlopeThroughTheLowPass) {
  // Measurement y = s·t: the raw difference quotient is s every step, and the first-order low-pass of
  // cut-off N approaches it as 1 − (1 − α)^k, α = dt·N/(1 + dt·N): the discrete step response.
  const double slope = 2.0, kd = 0.1, cutoff = 50.0;
  Pid pid({.kd = kd}, {.derivative_cutoff_rad_s = cutoff}, kDt);
  const double alpha = kDt * cutoff / (1.0 + kDt * cutoff);
  EXPECT_DOUBLE_EQ(pid.Update(0.0, 0.0), 0.0);  // first call: no kick
  for (int k = 1; k <= 200; ++k) {
    const double u = pid.Update(0.0, slope * k * kDt);
    const double filtered = slope * (1.0 - std::pow(1.0 - alpha, k));
    ASSERT_NEAR(u, -kd * filtered, 1e-12) << "step " << k;
  }
}

TEST(Pid, NoDerivativeKickOnTheFirstCallOrAtASetpointStep) {
  Pid pid({.kp = 0.0, .kd = 10.0}, {}, kDt);
  EXPECT_DOUBLE_EQ(pid.Update(0.0, 5.0), 0.0);  // a large first measurement is not a jump
  EXPECT_DOUBLE_EQ(pid.Update(100.0, 5.0), 0.0);  // the derivative acts on the measurement only
}

TEST(Pid, ResetForgetsTheIntegralAndTheDerivative) {
  Pid pid({.kp = 0.0, .ki = 1.0, .kd = 1.0}, {}, kDt);
  for (int k = 0; k < 100; ++k) pid.Update(1.0, 0.01 * k);
  pid.Reset();
  // As a fresh PID: no derivative of the jump to 123, the integral only this step's ki·e·dt.
  EXPECT_DOUBLE_EQ(pid.Update(0.0, 123.0), 1.0 * (0.0 - 123.0) * kDt);
}

TEST(Pid, PiLoopAroundAFirstOrderPlantHasNoSteadyStateError) {
  // ẏ = (−y + u)/T, T = 0.1 s (exact discretisation); PI with kp 2, ki 10: closed-loop poles of
  // 0.1 s² + 3 s + 10 at −3.8 and −26.2 1/s, integral action: y → r (e^(−3.8·10) after 10 s).
  const double time_constant_s = 0.1, reference = 1.5;
  Pid pid({.kp = 2.0, .ki = 10.0}, {.integrator_limit = 10.0}, kDt);
  const double decay = std::exp(-kDt / time_constant_s);
  double y = 0.0;
  for (int k = 0; k < 10000; ++k) {
    const double u = pid.Update(reference, y);
    y = decay * y + (1.0 - decay) * u;
  }
  EXPECT_NEAR(y, reference, 1e-9);
}

}  // namespace
}  // namespace quadtune
