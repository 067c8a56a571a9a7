// Wind, drag and sensors against known answers: Dryden intensities (MIL-F-8785C), the 1 − cos gust
// shape, closed-form drag transients, exact sensor latency, the Butterworth gain at its cutoff.
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "core/environment.hpp"
#include "core/plant.hpp"
#include "core/random.hpp"
#include "core/wind.hpp"
#include "tests/core/paper_airframe.hpp"
#include "tests/core/report.hpp"

namespace quadtune {
namespace {

TEST(Random, SameSeedSameSequenceAndSaneMoments) {
  Random a(42), b(42), c(43);
  double sum = 0.0, sum_squared = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = a.Normal();
    EXPECT_EQ(x, b.Normal());
    sum += x;
    sum_squared += x * x;
  }
  EXPECT_NE(Random(42).Next(), c.Next());
  // Sample mean and variance of n standard normals: standard errors 1/√n and √(2/n) ≈ 0.0022, 0.0032.
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum_squared / n, 1.0, 0.015);
}

// Realised standard deviation of each Dryden channel against MIL-F-8785C's σ. The longitudinal
// correlation time is L_u/V ≈ 5 s here, so 20 000 s hold ≈ 2000 independent samples: a 1.6 %
// standard error of the std; the bilinear discretisation adds ≈ 1 % (docs/environment.md §5.1). Allow 6 %.
TEST(Wind, DrydenIntensitiesMatchMilF8785C) {
  WindParams params;
  params.mean = {{0.0, Eigen::Vector3d(3.0, 0.0, 0.0)}};
  params.turbulence = {.enabled = true, .intensity_scale = 1.0, .altitude_m = 2.0, .min_airspeed_m_s = 1.0};
  const double dt = 0.01;
  WindField field(params, dt, 7);
  const long n = std::lround(20000.0 / dt);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum_squared = Eigen::Vector3d::Zero();
  for (long k = 0; k < n; ++k) {
    const Eigen::Vector3d gust = field.Sample(static_cast<double>(k) * dt) - Eigen::Vector3d(3.0, 0.0, 0.0);
    sum += gust;
    sum_squared += gust.cwiseProduct(gust);
  }
  const double count = static_cast<double>(n);
  const Eigen::Vector3d mean = sum / count;
  const Eigen::Vector3d sigma = (sum_squared / count - mean.cwiseProduct(mean)).cwiseSqrt();
  const double h_ft = 2.0 / 0.3048;
  const double sigma_w = 0.1 * 3.0, sigma_uv = sigma_w / std::pow(0.177 + 0.000823 * h_ft, 0.4);
  EXPECT_NEAR(sigma.x() / sigma_uv, 1.0, 0.06);
  EXPECT_NEAR(sigma.y() / sigma_uv, 1.0, 0.06);
  EXPECT_NEAR(sigma.z() / sigma_w, 1.0, 0.06);
  EXPECT_NEAR(mean.x(), 0.0, 0.1 * sigma_uv);
  test::Report("sigma_u_over_mil", sigma.x() / sigma_uv, 1.06);
  test::Report("sigma_w_over_mil", sigma.z() / sigma_w, 1.06);
}

TEST(Wind, OneMinusCosineGustAndMeanSegments) {
  WindParams params;
  params.mean = {{0.0, Eigen::Vector3d(1.0, 0.0, 0.0)}, {40.0, Eigen::Vector3d(2.5, 0.0, 0.0)}};
  params.gusts = {{.start_s = 10.0, .duration_s = 2.0, .amplitude_W_m_s = Eigen::Vector3d(0.0, 3.0, 0.0)}};
  WindField field(params, 1e-3, 1);
  EXPECT_EQ(field.Sample(9.0), Eigen::Vector3d(1.0, 0.0, 0.0));
  EXPECT_NEAR(field.Sample(10.5).y(), 1.5, 1e-12);  // ½A(1 − cos(π/2))
  EXPECT_NEAR(field.Sample(11.0).y(), 3.0, 1e-12);  // peak A at mid-gust
  EXPECT_NEAR(field.Sample(12.0).y(), 0.0, 1e-12);
  EXPECT_EQ(field.Mean(39.999), Eigen::Vector3d(1.0, 0.0, 0.0));
  EXPECT_EQ(field.Mean(40.0), Eigen::Vector3d(2.5, 0.0, 0.0));
}

// A level vehicle at hover thrust in a steady wind W: with linear drag only, the horizontal velocity
// obeys v̇ = d·(W − v) (ΣΩ = 4Ω_h), so v(t) = W(1 − e^(−d t)); with quadratic drag only,
// u = W − v obeys u̇ = −(k/m)·u², so u(t) = W/(1 + (k/m) W t). RK4 at 1 ms: errors ≪ 1e-9.
TEST(Drag, LinearAndQuadraticTransientsInSteadyWind) {
  const double W = 4.0, t_end = 3.0;
  Disturbance wind;
  wind.wind_velocity_W_m_s = Eigen::Vector3d(W, 0.0, 0.0);
  {
    Airframe a = test::PaperAirframe();
    a.aero.linear_drag_xy_1_s = 0.4;
    Plant plant(a, 1e-3);
    const Eigen::Vector4d hover = plant.state().rotor_speed_rad_s;
    while (plant.time_s() < t_end - 1e-9) plant.Step(hover, wind);
    EXPECT_NEAR(plant.state().velocity_W_m_s.x(), W * (1.0 - std::exp(-0.4 * t_end)), 1e-9);
    EXPECT_NEAR(plant.state().position_W_m.z(), 0.0, 1e-12);  // no vertical drag at zero vertical air speed
    EXPECT_EQ(plant.state().rate_B_rad_s, Eigen::Vector3d::Zero());  // drag at the CG: no torque
  }
  {
    Airframe a = test::PaperAirframe();
    a.aero.quadratic_drag_N_per_m2_s2 = 0.055;
    Plant plant(a, 1e-3);
    const Eigen::Vector4d hover = plant.state().rotor_speed_rad_s;
    while (plant.time_s() < t_end - 1e-9) plant.Step(hover, wind);
    const double c = 0.055 / a.mass_kg;
    EXPECT_NEAR(W - plant.state().velocity_W_m_s.x(), W / (1.0 + c * W * t_end), 1e-9);
  }
}

// Drag acting above the CG (aerodynamic centre on +z_B) in a wind along +x pushes the top forward:
// a positive (nose-down) pitch torque d·F.
TEST(Drag, CentreAboveTheCgPitchesNoseDownInHeadOnWind) {
  Airframe a = test::PaperAirframe();
  a.aero.quadratic_drag_N_per_m2_s2 = 0.055;
  a.aero.centre_offset_m = 0.12;
  Plant plant(a, 1e-3);
  Disturbance wind;
  wind.wind_velocity_W_m_s = Eigen::Vector3d(5.0, 0.0, 0.0);
  plant.Step(plant.state().rotor_speed_rad_s, wind);
  const double force = 0.055 * 25.0;  // k·|u|·u at rest
  // Over the 1 ms step the vehicle speeds up by (F/m)·dt = 0.7 mm/s, which lowers u² by ≈ 2.8e-4
  // relative at the end of the step (≈ 1.4e-4 on average): allow 3e-4 relative.
  const double expected = 0.12 * force / a.inertia_kg_m2.y() * 1e-3;
  EXPECT_NEAR(plant.state().rate_B_rad_s.y(), expected, 3e-4 * expected);
  EXPECT_GT(plant.state().rate_B_rad_s.y(), 0.0);
}

TEST(Sensors, LatencyIsExactAndIdealSensorsPassTheTruth) {
  EnvironmentParams params;
  params.sensors.latency_s = 0.005;
  Environment environment(params, 1e-3);
  PlantState truth;
  std::vector<double> seen;
  for (int k = 0; k < 20; ++k) {
    truth.position_W_m.x() = k;
    seen.push_back(environment.Measure(truth).position_W_m.x());
  }
  for (int k = 0; k < 20; ++k) EXPECT_EQ(seen[k], std::max(0, k - 5)) << k;

  Environment ideal(EnvironmentParams{}, 1e-3);
  EXPECT_EQ(&ideal.Measure(truth), &truth);
}

TEST(Sensors, GyroLowPassIsButterworthAndNoiseHasItsSigma) {
  const double rate_hz = 1000.0, cutoff_hz = 30.0;
  LowPass2 filter(rate_hz, cutoff_hz);
  // Steady-state amplitude of a sine at the cutoff: 1/√2 for a 2nd-order Butterworth (bilinear with
  // prewarping keeps the cutoff exact).
  double peak = 0.0;
  for (int k = 0; k < 4000; ++k) {
    const double y = filter.Apply(std::sin(2 * std::numbers::pi * cutoff_hz * k / rate_hz));
    if (k > 2000) peak = std::max(peak, std::fabs(y));
  }
  EXPECT_NEAR(peak, 1.0 / std::sqrt(2.0), 2e-3);  // 1 kHz sampling of the peak: cos(π·30/1000) ≈ 0.9956
  LowPass2 dc(rate_hz, cutoff_hz);
  dc.Reset(2.5);
  EXPECT_NEAR(dc.Apply(2.5), 2.5, 1e-12);

  EnvironmentParams params;
  params.sensors.gyro_noise_rad_s = 0.02;
  Environment environment(params, 1e-3);
  PlantState truth;
  double sum_squared = 0.0;
  const int n = 100000;
  for (int k = 0; k < n; ++k) sum_squared += std::pow(environment.Measure(truth).rate_B_rad_s.x(), 2);
  EXPECT_NEAR(std::sqrt(sum_squared / n), 0.02, 0.02 * 0.01);  // std error of σ̂: σ/√(2n) = 0.22 %
}

}  // namespace
}  // namespace quadtune
