// Loop margins against closed forms: first the margin extraction on analytic L(jω), then the sine-dwell
// measurement on the simulator against linear models of the same loops derived below.
//
// Linear models used here (hover, small angles, all loops at 1 kHz, physics at 1 kHz; docs/model.md §1.1–§1.6 and docs/controllers.md §2.1–§2.7):
//   motor:       M(s) = e^{−s(τ + h/2)}·sinc(ωh/2) / (T_m s + 1). The lag acts on Ω and torque ∝ Ω², so to
//                first order it acts on the torque. e^{−sh/2}·sinc(ωh/2) = (1 − e^{−sh})/(sh) is the
//                controller's zero-order hold; with a lag (relative degree 2) the aliased terms it neglects
//                are < 4e-4 of |L| at 300 rad/s. With ideal motors the sampled integrators are exact
//                instead: h/(z − 1) = e^{−sh/2}/(s·sinc) and h²(z + 1)/(2(z − 1)²) ≈ e^{−sh/2}/s²·(1 + (ωh)²/24),
//                so M = e^{−sh/2} there, within (ωh)²/24 (2e-5 at 20 rad/s; exact for the rate P test).
//   body axis:   Eq. 20 cancels the gyroscopic terms, so ω = u/s and φ = u/s² (u: angular acceleration).
//   controllers: exact discrete forms at z = e^{jωh}: integrator h·z/(z − 1) (Pid adds ki·e·dt before
//                using it), derivative on the measurement α(1 − z⁻¹)/h / (1 − (1 − α)z⁻¹), α = hN/(1 + hN).
//   translation: θ > 0 gives ẍ = +gθ, φ > 0 gives ÿ = −gφ; the tilt setpoints are θ_sp = u_x/g,
//                φ_sp = −u_y/g; thrust gives z̈ = u_z (through M).
// With u_c the controller's output and u the plant input, u_c = −L·u.
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "analysis/margins.hpp"
#include "tests/core/loop_params.hpp"
#include "tests/core/paper_airframe.hpp"

namespace quadtune {
namespace {

using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;
constexpr double kH = 1e-3;  // every loop and the physics run at 1 kHz (LoopRates defaults)
constexpr double kG = 9.8;

double Db(double x) { return 20.0 * std::log10(x); }
double Deg(double rad) { return rad * 180.0 / kPi; }

/// Root of f in [lo, hi] (f(lo), f(hi) of opposite sign), by bisection on a log scale.
double Bisect(const std::function<double(double)>& f, double lo, double hi) {
  const bool rising = f(hi) > f(lo);
  for (int i = 0; i < 200; ++i) {
    const double mid = std::sqrt(lo * hi);
    ((f(mid) > 0.0) == rising ? hi : lo) = mid;
  }
  return std::sqrt(lo * hi);
}

// ----- The model's pieces -----------------------------------------------------------------------

Complex Z(double w) { return std::polar(1.0, w * kH); }
Complex Integrator(double w) { return kH * Z(w) / (Z(w) - 1.0); }
Complex Derivative(double w, double cutoff_rad_s) {
  const double alpha = kH * cutoff_rad_s / (1.0 + kH * cutoff_rad_s);
  const Complex zi = 1.0 / Z(w);
  return alpha * (1.0 - zi) / kH / (1.0 - (1.0 - alpha) * zi);
}
Complex Motor(const Airframe& a, double w) {
  const Complex s(0.0, w);
  const double sinc = a.motor.time_constant_s > 0.0 ? std::sin(0.5 * w * kH) / (0.5 * w * kH) : 1.0;
  return sinc * std::exp(-s * (a.motor.delay_s + 0.5 * kH)) / (a.motor.time_constant_s * s + 1.0);
}
/// Output of Pid (derivative on the measurement) for error e and measurement y.
Complex PidOut(const PidGains& g, double cutoff, double w, Complex e, Complex y) {
  return (g.kp + g.ki * Integrator(w)) * e - g.kd * Derivative(w, cutoff) * y;
}

/// Roll rate loop of the cascade, broken at the angular-acceleration command: per unit u, ω = M/s,
/// φ = M/s², y = −gφ/s²; the velocity PID asks φ_sp = −a_y/g, the attitude P ω_sp = K_att(φ_sp − φ).
Complex CascadeRateRollModel(const CascadeParams& p, const Airframe& a, double w) {
  const Complex s(0.0, w), rate = Motor(a, w) / s, roll = Motor(a, w) / (s * s);
  const Complex velocity_y = -kG * roll / s, position_y = velocity_y / s;
  const Complex accel_sp = PidOut(p.velocity.y, p.velocity.limits.derivative_cutoff_rad_s, w,
                                  -p.position_p_1_s.y() * position_y - velocity_y, velocity_y);
  const Complex rate_sp = p.attitude_p_1_s.x() * (-accel_sp / kG - roll);
  return -PidOut(p.rate_roll, p.rate_limits.derivative_cutoff_rad_s, w, rate_sp - rate, rate);
}

/// Pitch attitude closed loop θ/θ_sp: u_θ = C_r(K_att(θ_sp − θ) − q) − K_d D q with q = M u/s, θ = M u/s².
Complex PitchAttitudeClosedLoop(const CascadeParams& p, const Airframe& a, double w) {
  const Complex s(0.0, w), m = Motor(a, w);
  const Complex c = p.rate_pitch.kp + p.rate_pitch.ki * Integrator(w);
  const Complex d = p.rate_pitch.kd * Derivative(w, p.rate_limits.derivative_cutoff_rad_s);
  const double k = p.attitude_p_1_s.y();
  return m / (s * s) * c * k / (1.0 + c * (k * m / (s * s) + m / s) + d * m / s);
}

/// x position loop broken at the world acceleration command: ẍ = g·θ, θ = T_θ·u/g.
Complex CascadePositionXModel(const CascadeParams& p, const Airframe& a, double w) {
  const Complex s(0.0, w), accel = PitchAttitudeClosedLoop(p, a, w);
  const Complex velocity = accel / s, position = velocity / s;
  return -PidOut(p.velocity.x, p.velocity.limits.derivative_cutoff_rad_s, w,
                 -p.position_p_1_s.x() * position - velocity, velocity);
}

/// z position loop: z̈ = M·u exactly (thrust m(g + u_z)/cos(tilt), no tilt here).
Complex CascadePositionZModel(const CascadeParams& p, const Airframe& a, double w) {
  const Complex s(0.0, w), velocity = Motor(a, w) / s, position = velocity / s;
  return -PidOut(p.velocity.z, p.velocity.limits.derivative_cutoff_rad_s, w,
                 -p.position_p_1_s.z() * position - velocity, velocity);
}

using Model = std::function<Complex(double)>;

/// Gain and phase crossovers of a model near the measured ones (brackets of ±20 %).
double ModelGainCrossover(const Model& L, double near) {
  return Bisect([&](double w) { return std::abs(L(w)) - 1.0; }, 0.8 * near, 1.25 * near);
}
double ModelPhaseCrossover(const Model& L, double near) {
  return Bisect([&](double w) { return std::arg(-L(w)); }, 0.8 * near, 1.25 * near);
}
double ModelPhaseMargin(const Model& L, double crossover) { return Deg(std::arg(-L(crossover))); }

/// Largest relative error |L_measured − L_model| / |L_model| over the measured dwells.
double WorstRelativeError(const LoopMargins& m, const Model& L) {
  double worst = 0.0;
  for (const FrequencyPoint& p : m.response) {
    const Complex model = L(p.frequency_rad_s);
    worst = std::max(worst, std::abs(p.open_loop - model) / std::abs(model));
  }
  return worst;
}

/// L(jω) sampled on a log grid, as a sweep would give it.
std::vector<FrequencyPoint> Sample(const Model& L, double lo, double hi, int n) {
  std::vector<FrequencyPoint> r(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    r[i].frequency_rad_s = lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1));
    r[i].open_loop = L(r[i].frequency_rad_s);
  }
  return r;
}

bool HasWarning(const LoopMargins& m, const std::string& part) {
  for (const std::string& w : m.warnings) {
    if (w.find(part) != std::string::npos) return true;
  }
  return false;
}

using test::RateLoopAlone;  // rate P only on roll, the roll attitude loop open

MarginOptions RateSweep(double lo, double hi) {
  MarginOptions o;
  o.rate.min_rad_s = lo;
  o.rate.max_rad_s = hi;
  return o;
}

// ----- Margin extraction on analytic responses ------------------------------------------------------

TEST(MarginsFromResponseTest, DelayedIntegratorHasItsClosedFormMargins) {
  // L = K·e^{−sτ}/s: |L| = K/ω ⇒ ω_c = K; ∠L = −90° − ωτ ⇒ PM = 90° − Kτ [deg], ω_pc = π/(2τ),
  // GM = 20·log10(ω_pc/K). Interpolation: |L| is a straight line in log-log (exact); the phase is linear
  // in ω, not in log ω, so between grid points (ratio 1.22) it bends by b = ln(ratio)²/8 = 0.5 % of ωτ:
  // PM is off by ≤ b·Kτ, the phase crossover by ≤ b·ω_pc (slope τ), GM by the |L| slope over that.
  const double k = 20.0, tau = 0.01, lo = 1.0, hi = 300.0;
  const int n = 30;
  const double bend = std::pow(std::log(hi / lo) / (n - 1), 2) / 8.0, wpc = kPi / (2.0 * tau);
  const Model L = [&](double w) { return k * std::exp(Complex(0.0, -w * tau)) / Complex(0.0, w); };
  const LoopMargins m = MarginsFromResponse(Sample(L, lo, hi, n));
  ASSERT_TRUE(m.valid);
  ASSERT_TRUE(m.gain_crossover_rad_s && m.phase_crossover_rad_s);
  EXPECT_NEAR(*m.gain_crossover_rad_s, k, 1e-9 * k);
  EXPECT_NEAR(m.phase_margin_deg, 90.0 - Deg(k * tau), Deg(bend * k * tau));
  EXPECT_NEAR(*m.phase_crossover_rad_s, wpc, bend * wpc);
  EXPECT_NEAR(m.gain_margin_db, Db(wpc / k), Db(1.0 + bend));
  EXPECT_NEAR(m.delay_margin_s, (kPi / 2.0 - k * tau) / k, bend * tau);  // PM/ω_c = π/(2K) − τ
  EXPECT_FALSE(m.lower_phase_crossover_rad_s);
  // Ms = 1/min|1 + L| over the grid: the sweep's own points, the same minimum.
  double min_return = INFINITY;
  for (const FrequencyPoint& p : m.response) min_return = std::min(min_return, std::abs(1.0 + p.open_loop));
  EXPECT_DOUBLE_EQ(m.peak_sensitivity, 1.0 / min_return);
  EXPECT_DOUBLE_EQ(m.peak_sensitivity_db, Db(1.0 / min_return));
}

TEST(MarginsFromResponseTest, ConditionallyStableLoopHasALowerGainMargin) {
  // The cascade's z position loop without its sampling: L = (3 + 1/s)(s + 1)/s². ∠L = −180° −
  // atan(1/(3ω)) + atan(ω) ⇒ ∠L = −180° at ω² = 1/3, where |L| = √(9 + 1/ω²)·√(1 + ω²)/ω² = √12·√(4/3)·3
  // = 12 ⇒ lower GM −20·log10 12 = −21.58 dB. |L| = 1 at ω⁶ − 9ω⁴ − 10ω² − 1 = 0 (ω_c ≈ 3.15),
  // PM = atan ω_c − atan(1/(3ω_c)) ≈ 66.4°.
  const Model L = [](double w) {
    const Complex s(0.0, w);
    return (3.0 + 1.0 / s) * (s + 1.0) / (s * s);
  };
  // Grid ratio 1.23: linear interpolation in log ω of these smooth curves is off by ≈ 1e-4 of ω and
  // a few hundredths of a degree or decibel; the tolerances are a few times that.
  const LoopMargins m = MarginsFromResponse(Sample(L, 0.05, 20.0, 30));
  const double wc = Bisect([](double w) { return std::pow(w, 6) - 9 * std::pow(w, 4) - 10 * w * w - 1; }, 1.0, 10.0);
  ASSERT_TRUE(m.gain_crossover_rad_s && m.lower_phase_crossover_rad_s);
  EXPECT_NEAR(*m.gain_crossover_rad_s, wc, 1e-3 * wc);
  EXPECT_NEAR(m.phase_margin_deg, Deg(std::atan(wc) - std::atan(1.0 / (3.0 * wc))), 0.05);
  EXPECT_NEAR(*m.lower_phase_crossover_rad_s, 1.0 / std::sqrt(3.0), 1e-3 / std::sqrt(3.0));
  EXPECT_NEAR(m.lower_gain_margin_db, -Db(12.0), 0.05);
  EXPECT_EQ(m.gain_margin_db, kNoMargin);  // the phase never falls back to −180° above ω_c
  EXPECT_FALSE(m.phase_crossover_rad_s);
}

TEST(MarginsFromResponseTest, NoCrossoverInTheRangeIsNoneAndSaid) {
  const Model L = [](double w) { return 0.5 / (1.0 + Complex(0.0, w)); };  // |L| < 1, ∠L > −90°
  const LoopMargins m = MarginsFromResponse(Sample(L, 0.1, 100.0, 20));
  ASSERT_TRUE(m.valid);
  EXPECT_EQ(m.phase_margin_deg, kNoMargin);
  EXPECT_EQ(m.gain_margin_db, kNoMargin);
  EXPECT_FALSE(m.gain_crossover_rad_s);
  EXPECT_TRUE(HasWarning(m, "no gain crossover")) << ::testing::PrintToString(m.warnings);
  EXPECT_NE(m.BriefReport().find("PM none"), std::string::npos) << m.BriefReport();
}

TEST(MarginsFromResponseTest, CrossoverAtTheEdgeOfTheRangeIsWarned) {
  const Model L = [](double w) { return 1.1 / Complex(0.0, w); };  // ω_c = 1.1, in the first interval
  const LoopMargins m = MarginsFromResponse(Sample(L, 1.0, 100.0, 20));
  ASSERT_TRUE(m.gain_crossover_rad_s);
  EXPECT_NEAR(*m.gain_crossover_rad_s, 1.1, 1e-9);
  EXPECT_TRUE(HasWarning(m, "gain crossover at the edge")) << ::testing::PrintToString(m.warnings);
}

TEST(MarginLimitsTest, ReportsEachBrokenLimit) {
  LoopMargins m;
  m.loop = "rate roll";
  m.valid = true;
  m.gain_margin_db = 4.0;
  m.phase_margin_deg = 50.0;
  m.peak_sensitivity_db = 7.5;
  const std::vector<MarginViolation> v = CheckMarginLimits(m, {});
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0].quantity, "gain_margin_db");
  EXPECT_EQ(v[0].measured, 4.0);
  EXPECT_EQ(v[0].limit, 6.0);
  EXPECT_EQ(v[1].quantity, "peak_sensitivity_db");
  m.gain_margin_db = kNoMargin;  // no phase crossover: no limit can fail
  m.peak_sensitivity_db = 1.0;
  EXPECT_TRUE(CheckMarginLimits(m, {}).empty());
  m.lower_gain_margin_db = -3.0;
  EXPECT_EQ(CheckMarginLimits(m, {.max_lower_gain_margin_db = -6.0}).size(), 1u);
  m.valid = false;
  m.note = "diverged";
  const std::vector<MarginViolation> invalid = CheckMarginLimits(m, {});
  ASSERT_EQ(invalid.size(), 1u);
  EXPECT_EQ(invalid[0].quantity, "valid");
}

TEST(MarginLimitsTest, ViolationIsTheLargestRelativeShortfall) {
  LoopMargins m;
  m.valid = true;
  m.gain_margin_db = 4.5;          // (6 − 4.5)/6 = 0.25
  m.phase_margin_deg = 36.0;       // (45 − 36)/45 = 0.2
  m.peak_sensitivity_db = 3.0;     // met: (3 − 6)/6 = −0.5
  EXPECT_DOUBLE_EQ(MarginViolationOf(m, {}), 0.25);
  m.gain_margin_db = kNoMargin;    // none: met by any amount
  EXPECT_DOUBLE_EQ(MarginViolationOf(m, {}), 0.2);
  m.phase_margin_deg = 50.0;
  EXPECT_DOUBLE_EQ(MarginViolationOf(m, {}), (45.0 - 50.0) / 45.0);  // all met: the closest, negative
  EXPECT_EQ(MarginViolationOf(m, MarginLimits::None()), -1.0);  // no limit on: met
  EXPECT_FALSE(MarginLimits::None().Any());
  EXPECT_TRUE(MarginLimits{}.Any());
  m.valid = false;
  EXPECT_EQ(MarginViolationOf(m, {}), kInvalidMarginViolation);
  // Tightened: GM and PM raised, Ms lowered; a limit that is off stays off.
  const MarginLimits t = MarginLimits{.min_gain_margin_db = 6.0, .min_phase_margin_deg = -kNoMargin}.Tightened(
      {.min_gain_margin_db = 0.5, .min_phase_margin_deg = 1.5, .max_peak_sensitivity_db = 0.5});
  EXPECT_EQ(t.min_gain_margin_db, 6.5);
  EXPECT_EQ(t.min_phase_margin_deg, -kNoMargin);
  EXPECT_EQ(t.max_peak_sensitivity_db, 5.5);
}

TEST(MarginOptionsTest, BadOptionsAreRejectedWithTheField) {
  MarginOptions o;
  o.rate.points = 1;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = {};
  o.position.max_rad_s = o.position.min_rad_s;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = RateSweep(1.0, 4000.0);  // above π·1 kHz
  try {
    (void)MeasureRateLoopMargins(test::PaperAirframe(), CascadeParams{}, 0, o);
    ADD_FAILURE() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Nyquist"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)MeasureRateLoopMargins(test::PaperAirframe(), CascadeParams{}, 3, {}), std::invalid_argument);
}

// ----- Measured on the simulator ----------------------------------------------------------------------

TEST(MarginsTest, RateProportionalLoopIsAnIntegrator) {
  // Ideal motors, rate P only: L(e^{jωh}) = Kp·h/(z − 1) = (Kp/jω)·e^{−jωh/2}·(ωh/2)/sin(ωh/2).
  // |L| = 1 at ω_c = Kp (the sinc factor moves it by (Kp h)²/24 ≈ 2e-5); PM = 90° − Kp·h/2 = 89.43°;
  // ∠L = −180° only at the Nyquist frequency π/h: GM none. |1 + L|² = 1 − 2(Kp/ω)sin(ωh/2) + (Kp/ω)²
  // has no interior minimum: |S| rises towards 1/√(1 − Kp h) at high ω, so Ms is at the range's edge.
  const double kp = 20.0;
  const Airframe airframe = test::PaperAirframe();
  const LoopMargins m = MeasureRateLoopMargins(airframe, RateLoopAlone(kp), 0, RateSweep(5.0, 300.0));
  ASSERT_TRUE(m.valid) << m.note;
  const Model L = [&](double w) {
    const Complex z = Z(w);
    return kp * kH / (z - 1.0);
  };
  // Nothing is neglected here (Ω = Ω_cmd, torque ∝ Ω_cmd², no cross-coupling on one axis): L agrees to
  // rounding. The crossover and PM are then as exact as the interpolation between refined dwells.
  EXPECT_LT(WorstRelativeError(m, L), 1e-9);
  ASSERT_TRUE(m.gain_crossover_rad_s);
  EXPECT_NEAR(*m.gain_crossover_rad_s, kp, 1e-4 * kp);
  EXPECT_NEAR(m.phase_margin_deg, 90.0 - Deg(kp * kH / 2.0), 1e-3);
  EXPECT_EQ(m.gain_margin_db, kNoMargin);
  EXPECT_FALSE(m.phase_crossover_rad_s);
  const double w_end = m.response.back().frequency_rad_s;
  EXPECT_NEAR(m.peak_sensitivity, 1.0 / std::abs(1.0 + L(w_end)), 1e-3);
  EXPECT_TRUE(HasWarning(m, "peak sensitivity at the edge"));
}

TEST(MarginsTest, RateProportionalLoopWithMotorLagAndDelayMatchesClosedForm) {
  // L = Kp·e^{−jω(τ + h/2)}/(jω(1 + jωT_m)), T_m = 0.02 s, τ = 4 ms, Kp = 20:
  //   |L| = 1 ⇔ T_m²ω⁴ + ω² − Kp² = 0 ⇒ ω_c² = (√(1 + 4T_m²Kp²) − 1)/(2T_m²) ⇒ ω_c = 18.73 rad/s;
  //   PM = 90° − atan(ω_c T_m) − ω_c(τ + h/2) = 90 − 20.53 − 4.83 = 64.64°;
  //   ∠L = −180° ⇔ atan(ωT_m) + ω(τ + h/2) = π/2 ⇒ ω_pc ≈ 101.6 rad/s, GM = −20·log10|L(ω_pc)| ≈ 21.2 dB,
  //   with the hold's sinc(ω_pc h/2) = 1 − 4e-4 in |L| (0.004 dB).
  // The lag acts on Ω, the torque on Ω²: with A = 2 rad/s² the rotor speeds move by ≈ 0.4 %, so the
  // neglected square term is 0.2 % of the signal and goes mostly into the second harmonic.
  const double kp = 20.0, tm = 0.02, tau = 0.004, lag = tau + 0.5 * kH;
  const Airframe airframe = test::PaperAirframe(tm, tau);
  const LoopMargins m = MeasureRateLoopMargins(airframe, RateLoopAlone(kp), 0, RateSweep(5.0, 300.0));
  ASSERT_TRUE(m.valid) << m.note;
  const double wc = std::sqrt((std::sqrt(1.0 + 4.0 * tm * tm * kp * kp) - 1.0) / (2.0 * tm * tm));
  const double pm = 90.0 - Deg(std::atan(wc * tm) + wc * lag);
  const double wpc = Bisect([&](double w) { return std::atan(w * tm) + w * lag - kPi / 2.0; }, 50.0, 200.0);
  const double gm =
      -Db(kp * std::sin(0.5 * wpc * kH) / (0.5 * wpc * kH) / (wpc * std::sqrt(1.0 + wpc * wpc * tm * tm)));
  ASSERT_TRUE(m.gain_crossover_rad_s && m.phase_crossover_rad_s);
  EXPECT_NEAR(wc, 18.73, 0.01);  // the numbers of the comment
  EXPECT_NEAR(pm, 64.64, 0.01);
  // Tolerances: the aliasing the closed form neglects (< 1e-4 of |L| near ω_pc) and the square term,
  // i.e. ≈ 1e-3 dB and 0.01°, with the ω tolerances their equivalents on the slopes of |L| and ∠L.
  EXPECT_NEAR(*m.gain_crossover_rad_s, wc, 1e-4 * wc);
  EXPECT_NEAR(m.phase_margin_deg, pm, 0.01);
  EXPECT_NEAR(*m.phase_crossover_rad_s, wpc, 1e-3 * wpc);
  EXPECT_NEAR(m.gain_margin_db, gm, 0.01);
}

TEST(MarginsTest, CascadeRateLoopMatchesItsLinearModel) {
  // The whole default cascade (attitude P, velocity PI, position P closed behind the rate loop) with a
  // rate D term and its 100 rad/s filter, motor lag and delay: L = −u_c/u of CascadeRateRollModel.
  CascadeParams p;
  p.rate_roll.kd = 0.05;
  const Airframe airframe = test::PaperAirframe(0.02, 0.004);
  const LoopMargins m = MeasureRateLoopMargins(airframe, p, 0);
  ASSERT_TRUE(m.valid) << m.note;
  const Model L = [&](double w) { return CascadeRateRollModel(p, airframe, w); };
  // Tolerances: the model's aliasing (< 4e-4 of |L| at 300 rad/s) and small-angle terms, i.e. ≲ 0.005 dB
  // and 0.03° at the crossovers, doubled.
  EXPECT_LT(WorstRelativeError(m, L), 1e-3);
  for (const FrequencyPoint& point : m.response) {  // a linear loop at 2 rad/s²: a clean sine back
    EXPECT_LT(point.harmonic_distortion, 0.01) << point.frequency_rad_s;
    EXPECT_LT(point.residual, 0.01) << point.frequency_rad_s;
  }
  EXPECT_TRUE(m.warnings.empty()) << ::testing::PrintToString(m.warnings);
  ASSERT_TRUE(m.gain_crossover_rad_s && m.phase_crossover_rad_s && m.lower_phase_crossover_rad_s);
  const double wc = ModelGainCrossover(L, *m.gain_crossover_rad_s);
  const double wpc = ModelPhaseCrossover(L, *m.phase_crossover_rad_s);
  const double wlow = ModelPhaseCrossover(L, *m.lower_phase_crossover_rad_s);
  EXPECT_NEAR(*m.gain_crossover_rad_s, wc, 1e-4 * wc);
  EXPECT_NEAR(m.phase_margin_deg, ModelPhaseMargin(L, wc), 0.01);
  EXPECT_NEAR(*m.phase_crossover_rad_s, wpc, 1e-3 * wpc);
  EXPECT_NEAR(m.gain_margin_db, -Db(std::abs(L(wpc))), 0.01);
  EXPECT_NEAR(*m.lower_phase_crossover_rad_s, wlow, 1e-3 * wlow);
  EXPECT_NEAR(m.lower_gain_margin_db, -Db(std::abs(L(wlow))), 0.01);
}

TEST(MarginsTest, PositionLoopZIsTheSampledDoubleIntegratorLoop) {
  // z̈ = u exactly (ideal motors, no tilt): L = C_v(z)·(K_pos/s² + 1/s)·e^{−sh/2} with the default
  // velocity PI (3, 1) and K_pos = 1; see ConditionallyStableLoopHasALowerGainMargin for the numbers
  // without sampling (ω_c ≈ 3.15 rad/s, PM ≈ 66.4°, lower GM −21.6 dB at 0.577 rad/s).
  const CascadeParams p;
  const Airframe airframe = test::PaperAirframe();
  MarginOptions o;
  o.position.min_rad_s = 0.2;
  const LoopMargins m = MeasurePositionLoopMargins(airframe, p, 2, o);
  ASSERT_TRUE(m.valid) << m.note;
  const Model L = [&](double w) { return CascadePositionZModel(p, airframe, w); };
  // The model is off by (ωh)²/24 ≤ 2e-5 over the sweep (see the top of the file); tolerances 5×.
  EXPECT_LT(WorstRelativeError(m, L), 1e-4);
  ASSERT_TRUE(m.gain_crossover_rad_s && m.lower_phase_crossover_rad_s);
  const double wc = ModelGainCrossover(L, *m.gain_crossover_rad_s);
  const double wlow = ModelPhaseCrossover(L, *m.lower_phase_crossover_rad_s);
  EXPECT_NEAR(*m.gain_crossover_rad_s, wc, 1e-4 * wc);
  EXPECT_NEAR(m.phase_margin_deg, ModelPhaseMargin(L, wc), 0.005);
  EXPECT_NEAR(*m.lower_phase_crossover_rad_s, wlow, 1e-4 * wlow);
  EXPECT_NEAR(m.lower_gain_margin_db, -Db(std::abs(L(wlow))), 0.001);
  EXPECT_EQ(m.gain_margin_db, kNoMargin);
}

TEST(MarginsTest, PositionLoopXMatchesTheCascadeModel) {
  // ẍ = g·θ with θ/θ_sp the closed pitch attitude loop (rate PI 20/2, attitude P 6): its lag gives the
  // position loop an upper phase crossover near 10 rad/s. The model neglects the sampling of the
  // attitude loop's integrators ((ωh)²/24) and the second-order terms of the tilt.
  const CascadeParams p;
  const Airframe airframe = test::PaperAirframe();
  MarginOptions o;
  o.position.min_rad_s = 0.2;
  const LoopMargins m = MeasurePositionLoopMargins(airframe, p, 0, o);
  ASSERT_TRUE(m.valid) << m.note;
  const Model L = [&](double w) { return CascadePositionXModel(p, airframe, w); };
  EXPECT_LT(WorstRelativeError(m, L), 1e-3);
  ASSERT_TRUE(m.gain_crossover_rad_s && m.phase_crossover_rad_s);
  const double wc = ModelGainCrossover(L, *m.gain_crossover_rad_s);
  const double wpc = ModelPhaseCrossover(L, *m.phase_crossover_rad_s);
  EXPECT_NEAR(*m.gain_crossover_rad_s, wc, 1e-4 * wc);
  EXPECT_NEAR(m.phase_margin_deg, ModelPhaseMargin(L, wc), 0.01);
  EXPECT_NEAR(*m.phase_crossover_rad_s, wpc, 1e-4 * wpc);
  EXPECT_NEAR(m.gain_margin_db, -Db(std::abs(L(wpc))), 0.005);
}

TEST(MarginsTest, SensitivityPeakIsConsistentWithTheMargins) {
  // For any loop, |1 + L| ≥ 1/Ms everywhere. At the phase crossover |1 + L| = 1 − |L| = 1 − 1/GM, so
  // GM ≥ Ms/(Ms − 1); at the gain crossover |1 + L| = 2 sin(PM/2), so PM ≥ 2·asin(1/(2Ms))
  // (Skogestad & Postlethwaite Eq. 2.40–2.41). Ms here is the largest of the measured dwells, which
  // include refined dwells at both crossovers, so the bounds hold on the measured numbers.
  const Airframe airframe = test::PaperAirframe(0.02, 0.004);
  const LoopMargins m = MeasureRateLoopMargins(airframe, CascadeParams{}, 0);
  ASSERT_TRUE(m.valid) << m.note;
  ASSERT_TRUE(m.phase_crossover_rad_s && m.gain_crossover_rad_s);
  const double gm = std::pow(10.0, m.gain_margin_db / 20.0);
  EXPECT_GE(gm, m.peak_sensitivity / (m.peak_sensitivity - 1.0) * (1.0 - 1e-3));
  EXPECT_GE(m.phase_margin_deg, Deg(2.0 * std::asin(1.0 / (2.0 * m.peak_sensitivity))) - 0.1);
  double min_return = INFINITY;
  for (const FrequencyPoint& p : m.response) min_return = std::min(min_return, std::abs(1.0 + p.open_loop));
  EXPECT_DOUBLE_EQ(m.peak_sensitivity, 1.0 / min_return);
  EXPECT_GT(m.peak_sensitivity, 1.0);
}

TEST(MarginsTest, ScalingTheControllerScalesTheLoop) {
  // L is linear in the rate PID (L = C_r·(…)), so doubling Kp and Ki lowers GM by 20·log10 2 = 6.02 dB
  // at the same phase crossover; the lower (gain-reduction) margin grows by the same amount.
  const Airframe airframe = test::PaperAirframe(0.02, 0.004);
  CascadeParams doubled;
  doubled.rate_roll = {.kp = 40.0, .ki = 4.0, .kd = 0.0};
  const LoopMargins base = MeasureRateLoopMargins(airframe, CascadeParams{}, 0);
  const LoopMargins twice = MeasureRateLoopMargins(airframe, doubled, 0);
  ASSERT_TRUE(base.valid && twice.valid) << base.note << twice.note;
  ASSERT_TRUE(base.phase_crossover_rad_s && twice.phase_crossover_rad_s);
  // Only the motor's square term (twice the amplitude at the rotors) breaks the scaling: ≈ 1e-3 dB.
  EXPECT_NEAR(twice.gain_margin_db, base.gain_margin_db - Db(2.0), 0.01);
  EXPECT_NEAR(*twice.phase_crossover_rad_s, *base.phase_crossover_rad_s, 1e-4 * *base.phase_crossover_rad_s);
  EXPECT_NEAR(twice.lower_gain_margin_db, base.lower_gain_margin_db - Db(2.0), 0.01);
}

TEST(MarginsTest, UnstableLoopIsFlagged) {
  // Rate gains × 16 take 20·log10 16 = 24 dB from a GM of ≈ 20 dB: the closed loop is unstable. It is
  // bounded by the output clamps into a limit cycle or it diverges; either way no margin is reported.
  const Airframe airframe = test::PaperAirframe(0.02, 0.004);
  CascadeParams p;
  p.rate_roll = {.kp = 320.0, .ki = 32.0, .kd = 0.0};
  const LoopMargins m = MeasureRateLoopMargins(airframe, p, 0);
  EXPECT_FALSE(m.valid);
  EXPECT_FALSE(m.note.empty());
  const std::vector<MarginViolation> v = CheckMarginLimits(m);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].quantity, "valid");
  EXPECT_NE(m.BriefReport().find("not measured"), std::string::npos) << m.BriefReport();
}

TEST(MarginsTest, DclipidAtSmallAmplitudeIsItsLinearisation) {
  // Below M_min the HSIC rate law is λ1 → γ2, the incremental PI Kp·Δe + Ki·dt·e, i.e. the positional PI
  // of the cascade's rate PID with Kd = 0; the tanh laws have slope K at small errors. So at a small
  // amplitude DCLIPID's describing function equals the cascade's L with those slopes as P gains.
  const Airframe airframe = test::PaperAirframe();
  const DclipidParams d;
  CascadeParams c;
  c.position_p_1_s = d.position_gain_1_s;
  c.attitude_p_1_s = d.attitude_gain_1_s;
  MarginOptions o = RateSweep(2.0, 300.0);
  o.rate.amplitude = 0.5;
  const LoopMargins md = MeasureRateLoopMargins(airframe, d, 0, o);
  const LoopMargins mc = MeasureRateLoopMargins(airframe, c, 0, o);
  ASSERT_TRUE(md.valid && mc.valid) << md.note << mc.note;
  EXPECT_TRUE(md.describing_function);
  EXPECT_FALSE(mc.describing_function);
  EXPECT_NE(md.BriefReport().find("describing-function estimate"), std::string::npos);
  ASSERT_TRUE(md.gain_crossover_rad_s && mc.gain_crossover_rad_s);
  // Left over: the tanh's cubic term, (K·e/V)²/3 of the slope, ≈ 1e-5 at these errors.
  EXPECT_NEAR(*md.gain_crossover_rad_s, *mc.gain_crossover_rad_s, 1e-4 * *mc.gain_crossover_rad_s);
  EXPECT_NEAR(md.phase_margin_deg, mc.phase_margin_deg, 0.01);
}

TEST(MarginsTest, SameInputsGiveTheSameNumbers) {
  const Airframe airframe = test::PaperAirframe(0.02, 0.004);
  const MarginOptions o = RateSweep(5.0, 200.0);
  const LoopMargins a = MeasureRateLoopMargins(airframe, CascadeParams{}, 1, o);
  const LoopMargins b = MeasureRateLoopMargins(airframe, CascadeParams{}, 1, o);
  ASSERT_TRUE(a.valid);
  ASSERT_EQ(a.response.size(), b.response.size());
  for (std::size_t i = 0; i < a.response.size(); ++i) {
    EXPECT_EQ(a.response[i].frequency_rad_s, b.response[i].frequency_rad_s);
    EXPECT_EQ(a.response[i].open_loop, b.response[i].open_loop);
  }
  EXPECT_EQ(a.gain_margin_db, b.gain_margin_db);
  EXPECT_EQ(a.phase_margin_deg, b.phase_margin_deg);
  EXPECT_EQ(a.peak_sensitivity, b.peak_sensitivity);
  EXPECT_EQ(a.BriefReport(), b.BriefReport());
}

TEST(MarginsTest, CoarseEstimateAgreesWithTheFullSweep) {
  // The objective's coarse estimate (CoarseMarginOptions) against the full sweep on the cascade rate
  // roll loop with the motor lag, bundled gains and rate gain doubled: well inside the guard
  // HardLimits::margin_guard (0.5 dB, 1.5°, 0.5 dB), at a fraction of the dwells.
  const Airframe airframe = test::PaperAirframe(0.02, 0.004);
  CascadeParams doubled;
  doubled.rate_roll.kp = 40.0;
  for (const CascadeParams& p : {CascadeParams{}, doubled}) {
    const LoopMargins full = MeasureRateLoopMargins(airframe, p, 0, FullMarginOptions(p, 1000.0));
    const LoopMargins coarse = MeasureRateLoopMargins(airframe, p, 0, CoarseMarginOptions(p, 1000.0));
    ASSERT_TRUE(full.valid && coarse.valid) << full.note << coarse.note;
    EXPECT_NEAR(coarse.gain_margin_db, full.gain_margin_db, 0.1);
    EXPECT_NEAR(coarse.phase_margin_deg, full.phase_margin_deg, 0.2);
    EXPECT_NEAR(coarse.peak_sensitivity_db, full.peak_sensitivity_db, 0.1);
    EXPECT_LE(coarse.response.size(), 16u);
    EXPECT_GE(full.response.size(), 30u);
  }
}

TEST(MarginsTest, ANarrowSweepReachesOutForACrossoverBelowIt) {
  // The rate roll gain crossover sits at 19 rad/s: a sweep from 40 rad/s sees none (PM "none"); with
  // reach_min_rad_s it adds a dwell below and refines onto the crossover.
  const Airframe airframe = test::PaperAirframe(0.02, 0.004);
  MarginOptions o = CoarseMarginOptions(CascadeParams{}, 1000.0);
  o.rate.min_rad_s = 40.0;
  o.rate.reach_min_rad_s = 0.0;
  const LoopMargins narrow = MeasureRateLoopMargins(airframe, CascadeParams{}, 0, o);
  ASSERT_TRUE(narrow.valid) << narrow.note;
  EXPECT_FALSE(narrow.gain_crossover_rad_s);
  EXPECT_EQ(narrow.phase_margin_deg, kNoMargin);
  o.rate.reach_min_rad_s = 5.0;
  const LoopMargins reached = MeasureRateLoopMargins(airframe, CascadeParams{}, 0, o);
  ASSERT_TRUE(reached.valid && reached.gain_crossover_rad_s) << reached.note;
  EXPECT_NEAR(*reached.gain_crossover_rad_s, 19.0, 1.0);
  EXPECT_NEAR(reached.phase_margin_deg, 46.0, 1.0);
  o.rate.reach_min_rad_s = 50.0;  // not below min_rad_s
  EXPECT_THROW(o.Validate(), std::invalid_argument);
}

// The objective's coarse margin estimate against the full sweep (what CoarseMarginOptions promises):
// on the paper airframe with the 20 ms / 4 ms motor, for the bundled gains of the three families and
// the cascade's rate gains doubled, on every loop whose full-sweep phase margin is in 28-66 deg the
// coarse figures are within 0.1 dB (GM), 0.15 deg (PM) and 0.06 dB (Ms) of the full sweep's.
TEST(CoarseMargins, AgreeWithTheFullSweepOnUsuallyDampedLoops) {
  const Airframe airframe = test::PaperAirframe(0.02, 0.004);
  std::vector<std::pair<std::string, ControllerParams>> sets;
  for (const char* family : {"cascade", "dclipid", "pid"}) sets.emplace_back(family, DefaultParams(family));
  CascadeParams faster_rate;
  faster_rate.rate_roll.kp *= 2.0;
  faster_rate.rate_roll.ki *= 2.0;
  sets.emplace_back("cascade rate x2", faster_rate);
  int compared = 0;
  for (const auto& [name, params] : sets) {
    for (const LoopId loop : {LoopId{LoopId::Kind::kRate, 0}, LoopId{LoopId::Kind::kPosition, 0}}) {
      const LoopMargins full = MeasureLoopMargins(airframe, params, loop, FullMarginOptions(params, 1000.0));
      const LoopMargins coarse = MeasureLoopMargins(airframe, params, loop, CoarseMarginOptions(params, 1000.0));
      if (!full.valid || full.phase_margin_deg < 28.0 || full.phase_margin_deg > 66.0) continue;
      ASSERT_TRUE(coarse.valid) << name << " " << full.loop << ": " << coarse.note;
      ++compared;
      const auto difference = [](double a, double b) { return std::isinf(a) && a == b ? 0.0 : a - b; };
      EXPECT_LE(std::fabs(difference(coarse.gain_margin_db, full.gain_margin_db)), 0.1) << name << " " << full.loop;
      EXPECT_LE(std::fabs(difference(coarse.phase_margin_deg, full.phase_margin_deg)), 0.15) << name << " " << full.loop;
      EXPECT_LE(std::fabs(difference(coarse.peak_sensitivity_db, full.peak_sensitivity_db)), 0.06)
          << name << " " << full.loop;
    }
  }
  EXPECT_GE(compared, 5);  // the comparison is not vacuous
}

}  // namespace
}  // namespace quadtune
