// Inner-loop steps against physics: the closed forms and exact discrete models of single loops
// (hover, one axis, Eq. 20 cancelling the gyroscopic terms so that ω̇ = u), then sane figures for every
// controller, and the overrides' plumbing: an override equal to the controller's own setpoint flies
// the same trajectory bit for bit.
//
// Models (every loop and the physics at 1 kHz, h = 1 ms; docs/model.md §1.1–§1.6):
//   rate P, ideal motors:  ω_{n+1} = ω_n + h·Kp·(A − ω_n), exactly (constant torque over each step), so
//                          ω_n = A(1 − aⁿ), a = 1 − Kp h: first order with Kp_eff = −ln(a)/h (Kp within Kp h/2).
//   rate P, motor lag T:   linearised at hover the lag acts on the torque, ẋ = (u − x)/T, ω̇ = x: second
//                          order ωn = √(Kp/T), ζ = 1/(2√(Kp T)); the test also steps the exact ZOH discretisation.
//   attitude P around rate P (ideal motors, θ = 0 so φ̇ = p): u = Kr(K(A − φ) − p), φ̈ = u: poles of
//                          s² + Kr s + K Kr, the slow one → −K as Kr → ∞ (first order 1/K).
#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "core/ardupilot_form_controller.hpp"
#include "core/px4_form_controller.hpp"
#include "cost/step_response.hpp"
#include "tests/core/loop_params.hpp"
#include "tests/core/paper_airframe.hpp"

namespace quadtune {
namespace {

constexpr double kH = 1e-3;
constexpr double kPi = std::numbers::pi;

InnerLoopStepOptions RateStep(int axis, double amplitude) {
  InnerLoopStepOptions o = InnerLoopStepOptions::For(InnerLoop::kRate, axis);
  o.amplitude = amplitude;
  return o;
}

/// Root of f in [lo, hi] by bisection (f(lo), f(hi) of opposite sign).
double Bisect(const std::function<double(double)>& f, double lo, double hi) {
  const bool rising = f(hi) > f(lo);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    ((f(mid) > 0.0) == rising ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

/// StepMeter figures of a model's samples y_n (n = 0.. from the step at t = t0), step 0 → A.
StepMetrics ModelMetrics(const std::vector<double>& y, double amplitude, double t0) {
  std::vector<double> t(y.size());
  for (std::size_t n = 0; n < y.size(); ++n) t[n] = t0 + static_cast<double>(n) * kH;
  return ComputeStepMetrics(t, y, 0.0, amplitude);
}

TEST(InnerLoopStep, RateProportionalLoopWithIdealMotorsIsFirstOrder) {
  const double kp = 20.0, amplitude = 1.0;
  const InnerLoopStepResponse r = InnerLoopStep(test::PaperAirframe(), test::RateLoopAlone(kp), RateStep(0, amplitude));
  ASSERT_FALSE(r.result.diverged());
  const double a = 1.0 - kp * kH, kp_eff = -std::log(a) / kH;
  // The samples are the exact geometric sequence (nothing is neglected: one axis, Ω = Ω_cmd).
  const std::size_t k0 = 100;  // the step sample (t = 0.1 s)
  EXPECT_EQ(r.response[k0], 0.0);
  double worst = 0.0;
  for (std::size_t n = 0; k0 + n < r.response.size(); ++n) {
    worst = std::max(worst, std::fabs(r.response[k0 + n] - amplitude * (1.0 - std::pow(a, n))));
  }
  EXPECT_LT(worst, 1e-12);
  // Rise 10–90 % = ln 9 / Kp_eff, up to the linear interpolation between samples (≈ h² Kp / 8 = 2.5e-6 s);
  // the continuous first order's ln 9 / Kp within Kp h / 2 = 1 %.
  EXPECT_NEAR(r.metrics.rise_time_s, std::log(9.0) / kp_eff, 1e-5);
  EXPECT_NEAR(r.metrics.rise_time_s, std::log(9.0) / kp, 0.011 * std::log(9.0) / kp);
  EXPECT_NEAR(r.rise_end_s - r.rise_start_s, r.metrics.rise_time_s, 1e-15);
  EXPECT_NEAR(r.rise_start_s, 0.1 + std::log(1.0 / 0.9) / kp_eff, 1e-5);
  EXPECT_EQ(r.metrics.overshoot_percent, 0.0);
  // Settling into ±2 %: the first sample n with aⁿ ≤ 0.02 (ln 50 / Kp = 0.196 s continuous).
  EXPECT_NEAR(r.metrics.settling_time_s, std::ceil(std::log(0.02) / std::log(a)) * kH, 1e-12);
  EXPECT_NEAR(r.metrics.settling_time_s, std::log(50.0) / kp, 0.011 * std::log(50.0) / kp);
  EXPECT_LT(std::fabs(r.steady_state_error), 1e-6);
  EXPECT_EQ(r.saturated_fraction, 0.0);
  EXPECT_EQ(r.time_s.size(), 1001u);
  EXPECT_EQ(r.command_rad_s.size(), r.time_s.size());
}

TEST(InnerLoopStep, RateProportionalLoopWithMotorLagIsSecondOrder) {
  // Kp = 50, T = 0.02 s: ωn = 50 rad/s, ζ = 0.5 → overshoot e^{−πζ/√(1−ζ²)} = 16.30 %, peak at π/ωd.
  // A = 0.1 rad/s keeps the rotor speeds within 1 % of hover, where the lag on Ω is a lag on the torque.
  const double kp = 50.0, tm = 0.02, amplitude = 0.1;
  const InnerLoopStepResponse r =
      InnerLoopStep(test::PaperAirframe(tm), test::RateLoopAlone(kp), RateStep(0, amplitude));
  ASSERT_FALSE(r.result.diverged());
  const double wn = std::sqrt(kp / tm), zeta = 1.0 / (2.0 * std::sqrt(kp * tm)), wd = wn * std::sqrt(1.0 - zeta * zeta);
  const double overshoot = 100.0 * std::exp(-kPi * zeta / std::sqrt(1.0 - zeta * zeta));
  EXPECT_NEAR(overshoot, 16.30, 0.01);
  // The exact ZOH discretisation of the linear loop: u = Kp(A − ω) held over a step.
  const double e = std::exp(-kH / tm);
  std::vector<double> model;
  double w = 0.0, x = 0.0;
  for (int n = 0; n <= 900; ++n) {
    model.push_back(w);
    const double u = kp * (amplitude - w);
    w += kH * u + (x - u) * tm * (1.0 - e);
    x = u + (x - u) * e;
  }
  const StepMetrics m = ModelMetrics(model, amplitude, 0.1);
  // Against the discrete linear model: what is left is the square law of the rotors (≈ 0.1 % of A).
  EXPECT_NEAR(r.metrics.overshoot_percent, m.overshoot_percent, 0.1);
  EXPECT_NEAR(r.metrics.rise_time_s, m.rise_time_s, 2e-5);
  EXPECT_NEAR(r.metrics.settling_time_s, m.settling_time_s, 2e-3);
  // Against the continuous closed form: the hold's h/2 delay costs ≈ ωc·h/2 ≈ 1.1° of phase margin.
  EXPECT_NEAR(r.metrics.overshoot_percent, overshoot, 1.5);
  EXPECT_NEAR(r.peak_time_s - 0.1, kPi / wd, 2e-3);
  const auto closed_form = [&](double t) {
    return 1.0 - std::exp(-zeta * wn * t) * (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t));
  };
  const double rise = Bisect([&](double t) { return closed_form(t) - 0.9; }, 0.0, kPi / wd) -
                      Bisect([&](double t) { return closed_form(t) - 0.1; }, 0.0, kPi / wd);
  EXPECT_NEAR(r.metrics.rise_time_s, rise, 0.05 * rise);
}

TEST(InnerLoopStep, AttitudeProportionalLoopAroundAFastRateLoopIsFirstOrder) {
  // K = 5 1/s around a rate P of Kr = 100 1/s: poles of s² + 100 s + 500 at −5.28 and −94.7; the slow
  // one is the first order 1/K within K/Kr ≈ 5.6 %.
  const double k = 5.0, kr = 100.0;
  CascadeParams p;
  p.rate_roll = {.kp = kr, .ki = 0.0, .kd = 0.0};
  p.attitude_p_1_s.x() = k;
  const InnerLoopStepOptions o = InnerLoopStepOptions::For(InnerLoop::kAttitude, 0);
  EXPECT_NEAR(o.amplitude, 10.0 * kPi / 180.0, 1e-15);
  const InnerLoopStepResponse r = InnerLoopStep(test::PaperAirframe(), p, o);
  ASSERT_FALSE(r.result.diverged());
  // The exact discrete loop: rate loop fed by the attitude P in the same update, φ̈ = u held over a step.
  std::vector<double> model;
  double phi = 0.0, rate = 0.0;
  for (int n = 0; n <= 1900; ++n) {
    model.push_back(phi);
    const double u = kr * (k * (o.amplitude - phi) - rate);
    phi += kH * rate + 0.5 * kH * kH * u;
    rate += kH * u;
  }
  const StepMetrics m = ModelMetrics(model, o.amplitude, 0.1);
  EXPECT_NEAR(r.metrics.rise_time_s, m.rise_time_s, 1e-6);
  EXPECT_NEAR(r.metrics.settling_time_s, m.settling_time_s, 1e-9);
  EXPECT_LT(r.metrics.overshoot_percent, 1e-6);
  EXPECT_LT(m.overshoot_percent, 1e-6);
  // Continuous two-pole and first-order forms.
  const double slow = 0.5 * (kr - std::sqrt(kr * kr - 4.0 * k * kr)), fast = 0.5 * (kr + std::sqrt(kr * kr - 4.0 * k * kr));
  const auto two_pole = [&](double t) {
    return 1.0 - (fast * std::exp(-slow * t) - slow * std::exp(-fast * t)) / (fast - slow);
  };
  const double rise = Bisect([&](double t) { return two_pole(t) - 0.9; }, 0.0, 2.0) -
                      Bisect([&](double t) { return two_pole(t) - 0.1; }, 0.0, 2.0);
  EXPECT_NEAR(r.metrics.rise_time_s, rise, 0.01 * rise);
  EXPECT_NEAR(r.metrics.rise_time_s, std::log(9.0) / k, 0.07 * std::log(9.0) / k);
  EXPECT_LT(std::fabs(r.steady_state_error), 1e-4 * o.amplitude);
}

void ExpectSane(const InnerLoopStepResponse& r, const std::string& what) {
  SCOPED_TRACE(what + " " + InnerLoopName(r.options.loop) + " " + BodyAxisName(r.options.axis));
  ASSERT_FALSE(r.result.diverged()) << ToString(r.result.status);
  EXPECT_TRUE(std::isfinite(r.metrics.rise_time_s));
  EXPECT_GT(r.metrics.rise_time_s, 0.0);
  EXPECT_LT(r.metrics.rise_time_s, 0.5 * r.options.duration_s);
  EXPECT_TRUE(std::isfinite(r.metrics.overshoot_percent));
  EXPECT_LT(r.metrics.overshoot_percent, 60.0);
  EXPECT_TRUE(std::isfinite(r.metrics.settling_time_s));
  EXPECT_LT(std::fabs(r.steady_state_error), 0.05 * std::fabs(r.options.amplitude));
  EXPECT_GE(r.saturated_fraction, 0.0);
  EXPECT_LE(r.saturated_fraction, 1.0);
  EXPECT_GT(r.min_command_fraction, 0.0);
  EXPECT_LT(r.max_command_fraction, 1.0);
}

TEST(InnerLoopStep, BundledControllersGiveSaneFiguresOnEveryAxis) {
  const Airframe airframe = test::GoldenAirframe();
  for (const char* family : {"cascade", "pid"}) {
    const InnerLoopStepSet set = InnerLoopSteps(airframe, DefaultParams(family));
    EXPECT_EQ(set.rate.has_value(), std::string(family) != "pid");
    if (set.rate) {
      for (const InnerLoopStepResponse& r : *set.rate) ExpectSane(r, family);
    }
    for (const InnerLoopStepResponse& r : set.attitude) ExpectSane(r, family);
  }
  // The bundled cascade: rate loops (20, 2, 0) on ω = u/s behind the 20 ms motor, ≈ 4.5 % overshoot; the
  // attitude loops P 6 (roll, pitch) and 4 (yaw) behind them, no overshoot.
  const InnerLoopStepSet cascade = InnerLoopSteps(airframe, CascadeParams{});
  EXPECT_NEAR((*cascade.rate)[0].metrics.overshoot_percent, 4.5, 0.5);
  EXPECT_EQ(cascade.attitude[0].metrics.overshoot_percent, 0.0);
  EXPECT_LT(cascade.attitude[0].metrics.rise_time_s, cascade.attitude[2].metrics.rise_time_s);  // 6 against 4 1/s
  // DCLIPID's HSIC holds its output while |e| ≤ M_min = 0.5 rad/s, so a 1 rad/s rate step keeps an error
  // within that band, and on a 10° attitude step its rules cycle: the figures are finite, not settled.
  const InnerLoopStepSet dclipid = InnerLoopSteps(airframe, DclipidParams{});
  for (const InnerLoopStepResponse& r : *dclipid.rate) {
    EXPECT_FALSE(r.result.diverged());
    EXPECT_TRUE(std::isfinite(r.metrics.rise_time_s) && std::isfinite(r.metrics.overshoot_percent));
    EXPECT_LE(std::fabs(r.steady_state_error), 0.5);
  }
  for (const InnerLoopStepResponse& r : dclipid.attitude) {
    EXPECT_FALSE(r.result.diverged());
    EXPECT_TRUE(std::isfinite(r.metrics.rise_time_s) && std::isfinite(r.metrics.overshoot_percent));
  }
  for (const ThrustForm form : {ThrustForm::kPx4, ThrustForm::kArduPilot}) {
    CascadeParams p;
    p.velocity.thrust_form = form;
    const InnerLoopStepSet set = InnerLoopSteps(airframe, p);
    for (const InnerLoopStepResponse& r : *set.rate) ExpectSane(r, form == ThrustForm::kPx4 ? "px4 form" : "ardupilot form");
    for (const InnerLoopStepResponse& r : set.attitude) ExpectSane(r, form == ThrustForm::kPx4 ? "px4 form" : "ardupilot form");
  }
}

TEST(InnerLoopStep, FirmwareFormControllersStepToo) {
  const Airframe airframe = test::GoldenAirframe();
  Px4Parameters px4;
  px4.hover_thrust = airframe.mass_kg * airframe.gravity_m_s2 / Px4Allocation(airframe).thrust_per_unit_N();
  ArduPilotParameters ardupilot;
  ardupilot.hover_throttle = airframe.mass_kg * airframe.gravity_m_s2 / ArduPilotMotors(airframe).thrust_per_unit_N();
  Px4FormController px4_controller(airframe, px4, LoopRates{});
  ArduPilotFormController ardupilot_controller(airframe, ardupilot, LoopRates{});
  for (const InnerLoop loop : {InnerLoop::kRate, InnerLoop::kAttitude}) {
    for (int axis = 0; axis < 3; ++axis) {
      const InnerLoopStepOptions o = InnerLoopStepOptions::For(loop, axis);
      const InnerLoopStepResponse a = InnerLoopStepOfController(airframe, px4_controller, o);
      EXPECT_FALSE(a.result.diverged());
      EXPECT_TRUE(std::isfinite(a.metrics.rise_time_s)) << "px4 " << InnerLoopName(loop) << " " << axis;
      const InnerLoopStepResponse b = InnerLoopStepOfController(airframe, ardupilot_controller, o);
      EXPECT_FALSE(b.result.diverged());
      EXPECT_TRUE(std::isfinite(b.metrics.rise_time_s)) << "ardupilot " << InnerLoopName(loop) << " " << axis;
    }
  }
}

TEST(InnerLoopStep, NegativeStepsAreMeasuredAsSteps) {
  const InnerLoopStepResponse up = InnerLoopStep(test::PaperAirframe(), test::RateLoopAlone(20.0), RateStep(0, 0.5));
  const InnerLoopStepResponse down = InnerLoopStep(test::PaperAirframe(), test::RateLoopAlone(20.0), RateStep(0, -0.5));
  EXPECT_NEAR(down.metrics.rise_time_s, up.metrics.rise_time_s, 1e-9);
  EXPECT_NEAR(down.metrics.settling_time_s, up.metrics.settling_time_s, 1e-9);
  EXPECT_NEAR(down.peak_time_s, up.peak_time_s, 1e-9);
}

TEST(InnerLoopStep, BadRequestsAreRefused) {
  const Airframe airframe = test::PaperAirframe();
  EXPECT_THROW((void)InnerLoopStep(airframe, PidControllerParams{}, InnerLoopStepOptions::For(InnerLoop::kRate, 0)),
               std::invalid_argument);
  InnerLoopStepOptions o = InnerLoopStepOptions::For(InnerLoop::kAttitude, 3);
  EXPECT_THROW((void)InnerLoopStep(airframe, CascadeParams{}, o), std::invalid_argument);
  o.axis = 0;
  o.amplitude = 0.0;
  EXPECT_THROW((void)InnerLoopStep(airframe, CascadeParams{}, o), std::invalid_argument);
  o = InnerLoopStepOptions::For(InnerLoop::kRate, 0, 1500.0);  // not a multiple of the 1 kHz rate loop
  EXPECT_THROW((void)InnerLoopStep(airframe, CascadeParams{}, o), std::invalid_argument);
  o = InnerLoopStepOptions::For(InnerLoop::kRate, 0);
  o.duration_s = 0.1;
  try {
    (void)InnerLoopStep(airframe, CascadeParams{}, o);
    ADD_FAILURE() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("duration_s"), std::string::npos) << e.what();
  }
}

// ----- The overrides' plumbing ------------------------------------------------------------------------

/// Flies a position step twice in lock step: controller a as it is, controller b with `override_of(a)`
/// (its own setpoint of the same update) as the override. Returns the largest command difference.
template <class Controller>
double LockStepDifference(const Airframe& airframe, Controller& a, Controller& b,
                          const std::function<LoopInjection(const ControllerTelemetry&)>& override_of) {
  Plant plant_a(airframe, kH), plant_b(airframe, kH);
  plant_a.ResetToHover(Eigen::Vector3d::Zero());
  plant_b.ResetToHover(Eigen::Vector3d::Zero());
  const Setpoint sp{.position_W_m = Eigen::Vector3d(1.0, -1.0, 0.5), .yaw_rad = 0.3};
  double worst = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Vector4d ca = a.Update(plant_a.state(), sp);
    const Eigen::Vector4d cb = b.Update(plant_b.state(), sp, override_of(a.telemetry()));
    worst = std::max(worst, (ca - cb).cwiseAbs().maxCoeff());
    plant_a.Step(ca);
    plant_b.Step(cb);
  }
  return worst;
}

LoopInjection RateOverride(const ControllerTelemetry& t) {
  LoopInjection i;
  i.rate_sp_B_rad_s = t.rate_sp_B_rad_s;
  return i;
}
LoopInjection AttitudeOverride(const ControllerTelemetry& t) {
  LoopInjection i;
  i.attitude_sp_rad = t.attitude_sp_rad;
  return i;
}

TEST(LoopInjectionOverrides, TheControllersOwnSetpointAsOverrideChangesNothing) {
  const Airframe airframe = test::GoldenAirframe();
  // Slower outer loops, so that the override is also held between attitude updates as the own output is.
  const LoopRates rates{.position_hz = 250.0, .attitude_hz = 500.0, .rate_hz = 1000.0};
  for (const ThrustForm form : {ThrustForm::kPaperEq20, ThrustForm::kPx4, ThrustForm::kArduPilot}) {
    CascadeParams p;
    p.loop_rates_hz = rates;
    p.velocity.thrust_form = form;
    CascadeController a(airframe, p), b(airframe, p);
    EXPECT_EQ(LockStepDifference(airframe, a, b, RateOverride), 0.0) << static_cast<int>(form);
    a.Reset();
    b.Reset();
    // Not in the px4 form: its flown attitude is the quaternion of PX4's own thrust direction, which the
    // Euler tilt setpoints of its telemetry only approximate (AttitudeFromEuler is checked below).
    if (form != ThrustForm::kPx4) {
      EXPECT_EQ(LockStepDifference(airframe, a, b, AttitudeOverride), 0.0) << static_cast<int>(form);
    }
  }
  DclipidParams d;
  d.loop_rates_hz = rates;
  DclipidController da(airframe, d), db(airframe, d);
  EXPECT_EQ(LockStepDifference(airframe, da, db, RateOverride), 0.0);
  da.Reset();
  db.Reset();
  EXPECT_EQ(LockStepDifference(airframe, da, db, AttitudeOverride), 0.0);
  PidController pa(airframe, PidControllerParams{}), pb(airframe, PidControllerParams{});
  EXPECT_EQ(LockStepDifference(airframe, pa, pb, AttitudeOverride), 0.0);
  ArduPilotParameters ap;
  ap.hover_throttle = airframe.mass_kg * airframe.gravity_m_s2 / ArduPilotMotors(airframe).thrust_per_unit_N();
  ArduPilotFormController aa(airframe, ap, rates), ab(airframe, ap, rates);
  EXPECT_EQ(LockStepDifference(airframe, aa, ab, RateOverride), 0.0);
  aa.Reset();
  ab.Reset();
  EXPECT_EQ(LockStepDifference(airframe, aa, ab, AttitudeOverride), 0.0);
  Px4Parameters px;
  px.hover_thrust = airframe.mass_kg * airframe.gravity_m_s2 / Px4Allocation(airframe).thrust_per_unit_N();
  Px4FormController xa(airframe, px, rates), xb(airframe, px, rates);
  EXPECT_EQ(LockStepDifference(airframe, xa, xb, RateOverride), 0.0);
  // Its telemetry is the Euler angles of its quaternion setpoint: back through AttitudeFromEuler the same
  // rotation up to rounding, which 3 s of closed loop grow to ≈ 1e-5 rad/s of ≈ 400 rad/s commands.
  xa.Reset();
  xb.Reset();
  EXPECT_LT(LockStepDifference(airframe, xa, xb, AttitudeOverride), 1e-4);
}

TEST(LoopInjectionOverrides, AttitudeFromEulerIsTheRotationOfTheAngles) {
  const Eigen::Vector3d euler(0.3, -0.2, 1.1);
  const EulerAngles back = EulerFromQuaternion(AttitudeFromEuler(euler));
  EXPECT_NEAR(back.roll_rad, euler[0], 1e-12);
  EXPECT_NEAR(back.pitch_rad, euler[1], 1e-12);
  EXPECT_NEAR(back.yaw_rad, euler[2], 1e-12);
}

}  // namespace
}  // namespace quadtune
