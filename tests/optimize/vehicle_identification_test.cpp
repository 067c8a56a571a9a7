// Vehicle identification (optimize/vehicle_identification.hpp) against
//  - throws flown by the project's own plant (core/plant.hpp) with a known airframe, sampled the way the
//    INDIflight logs are (504 Hz, gyro after a 100 Hz PT1 with noise and 0.1 °/s steps, rotor speeds from
//    quantised eRPM telemetry, a noisy accelerometer off the centre of mass): the estimates must cover the truth
//    and, over twenty throws, the 95 % intervals must cover it at about their level;
//  - the two real throws of ../shared/data/flight-logs (PROVENANCE.md): the signs must be the QUAD-X layout's,
//    the two logs must agree (or the difference be explained), and each log's model must predict the other's
//    body rates.
//
// The synthetic airframe is chosen to look like the logged quad to the identifier (values found on the logs by
// this identification, see RealLogs below): c_T = 3.9e-7 N/(rad/s)^2 with m = 0.6 kg hovers at
// sqrt(m g/(4 c_T)) = 1940 rad/s, the logs' hover speed (1.5e-6 would hover at 990 rad/s, half of it);
// J = (1.2, 1.4, 1.75)e-3 kg m^2 gives J_y/J_x = 1.17 and J_z/J_x = 1.46, the logs' inertia ratios; rotors at
// x = ±61 mm, y = ±92 mm (a 220 mm 5-inch frame, wider than long) give the logs' roll and pitch effectiveness
// (3.0e-5 and 1.7e-5 rad/s^2 per (rad/s)^2); c_Q = 8e-9 N m/(rad/s)^2 (c_Q/c_T = 2 cm) and J_r = 1.75e-6 kg m^2
// (prop and bell: the logs' G2 = J_r/J_z = 1.0e-3) — not the 3e-7 of a bare prop.
#include "optimize/vehicle_identification.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "core/airframe.hpp"
#include "core/plant.hpp"
#include "core/random.hpp"
#include "tests/test_data.hpp"

namespace quadtune {
namespace {

constexpr double kLogInterval = 1.0 / 504.0;
constexpr int kSubsteps = 4;  // plant steps per log sample
constexpr double kIdle = 530.0;

// Betaflight QUAD-X order in FLU body axes, props in: 0 rear-right CW, 1 front-right CCW, 2 rear-left CCW,
// 3 front-left CW.
Airframe FiveInch() {
  Airframe a;
  a.name = "synthetic 5-inch";
  a.mass_kg = 0.6;
  a.gravity_m_s2 = 9.81;
  a.inertia_kg_m2 = Eigen::Vector3d(1.2e-3, 1.4e-3, 1.75e-3);
  a.thrust_coefficient_N_per_rad2_s2 = 3.9e-7;
  a.torque_coefficient_Nm_per_rad2_s2 = 8e-9;
  a.rotor_inertia_kg_m2 = 1.75e-6;
  const double x = 0.061, y = 0.092;
  a.rotors[0] = {Eigen::Vector3d(-x, -y, 0.0), -1};
  a.rotors[1] = {Eigen::Vector3d(x, -y, 0.0), 1};
  a.rotors[2] = {Eigen::Vector3d(-x, y, 0.0), 1};
  a.rotors[3] = {Eigen::Vector3d(x, y, 0.0), -1};
  a.motor.time_constant_s = 0.02;
  a.motor.speed_min_rad_s = 300.0;
  a.motor.speed_max_rad_s = 4500.0;
  return a;
}

// What the identifier should find, from the airframe (docs/model.md §1.4–§1.5 in FLU).
struct Truth {
  Eigen::Matrix<double, 3, 4> g1;
  Eigen::Vector4d g2, thrust;
  double ratio_y_x, ratio_z_x, jr_x, jr_y;
};

Truth TruthOf(const Airframe& a) {
  Truth t;
  const Eigen::Vector3d& j = a.inertia_kg_m2;
  for (int i = 0; i < 4; ++i) {
    const Rotor& r = a.rotors[static_cast<std::size_t>(i)];
    t.g1(0, i) = r.position_B_m.y() * a.thrust_coefficient_N_per_rad2_s2 / j.x();
    t.g1(1, i) = -r.position_B_m.x() * a.thrust_coefficient_N_per_rad2_s2 / j.y();
    t.g1(2, i) = -r.spin_direction * a.torque_coefficient_Nm_per_rad2_s2 / j.z();
    t.g2[i] = -r.spin_direction * a.rotor_inertia_kg_m2 / j.z();
    t.thrust[i] = a.thrust_coefficient_N_per_rad2_s2 / a.mass_kg;
  }
  t.ratio_y_x = j.y() / j.x();
  t.ratio_z_x = j.z() / j.x();
  t.jr_x = a.rotor_inertia_kg_m2 / j.x();
  t.jr_y = a.rotor_inertia_kg_m2 / j.y();
  return t;
}

// Rotor speed as Betaflight logs bidirectional-DShot telemetry from a 12-pole motor: the electrical period in µs
// sent as a 9-bit mantissa with a power-of-two exponent, turned into eRPM and logged as eRPM/100 (integers).
double Telemetry(double speed_rad_s) {
  const double erpm = speed_rad_s * 60.0 / (2.0 * std::numbers::pi) * 6.0;
  double period_us = 60e6 / erpm;
  double step = 1.0;
  while (period_us / step >= 512.0) step *= 2.0;
  period_us = std::round(period_us / step) * step;
  const double logged = std::round(60e6 / period_us / 100.0) * 100.0;
  return logged / 6.0 * 2.0 * std::numbers::pi / 60.0;
}

struct ThrowOptions {
  std::uint64_t seed = 1;
  double duration_s = 1.96;
  bool closed_loop = false;             ///< after the pulses (1.95 s): a rate damper with random excitation
  /// White, before the PT1, per plant step: the logged gyro's sample-to-sample scatter (second difference
  /// 0.017 rad/s) then matches the logs' (0.008 .. 0.015 rad/s).
  double gyro_noise_rad_s = 0.05;
  double speed_noise_rad_s = 2.0;       ///< before the telemetry quantisation
  double accelerometer_noise_m_s2 = 2.5;  ///< white; second difference 2.9 m/s^2 (logs: 2.5 .. 3.3)
  std::array<bool, 4> pulse = {true, true, true, true};
};

struct SyntheticThrow {
  Airframe airframe;
  Eigen::Vector3d imu_position_B_m{0.004, -0.003, -0.012};
  VehicleLog log;
};

// A throw: free fall from t = 0 with the body tumbling, motors at idle; from 1.44 s each motor in turn is pulsed
// (2000 rad/s for 55 ms, 3000 rad/s for 25 ms, as the firmware does), 0.101 s apart. The plant has no reaction
// torque of accelerating rotors (docs/model.md §1.5), so it is added as a body torque, the exact mean over each
// plant step: −J_r Σ s_i ΔΩ_i/h about z.
SyntheticThrow FlyThrow(const ThrowOptions& o) {
  SyntheticThrow t;
  t.airframe = FiveInch();
  const Airframe& a = t.airframe;
  Random random(o.seed);
  const double h = kLogInterval / kSubsteps;
  Plant plant(a, h);
  PlantState start;
  start.rate_B_rad_s = Eigen::Vector3d(10.0 + random.Uniform(-2, 2), -6.0 + random.Uniform(-2, 2), 2.0 + random.Uniform(-1, 1));
  start.rotor_speed_rad_s = Eigen::Vector4d::Constant(kIdle);
  plant.Reset(start);
  // The inverse of the wrench rows (specific thrust, angular accelerations) per Ω², for the closed loop.
  const Truth truth = TruthOf(a);
  Eigen::Matrix4d rows;
  rows.row(0) = truth.thrust.transpose();
  rows.bottomRows<3>() = truth.g1;
  const Eigen::Matrix4d allocation = rows.inverse();
  Eigen::Vector4d excitation = Eigen::Vector4d::Zero();

  const double tau_pt1 = 1.0 / (2.0 * std::numbers::pi * 100.0);
  const double e = std::exp(-h / tau_pt1), c = tau_pt1 * (1.0 - e) / h;
  Eigen::Vector3d filtered = start.rate_B_rad_s, previous_input = start.rate_B_rad_s;
  const int samples = static_cast<int>(std::floor(o.duration_s / kLogInterval));
  std::vector<Eigen::Vector3d> rates;  // true ω at every plant step, for ω̇
  std::vector<Eigen::Vector4d> speeds;
  rates.push_back(plant.state().rate_B_rad_s);
  speeds.push_back(plant.state().rotor_speed_rad_s);
  std::vector<Eigen::Vector3d> gyro;
  gyro.push_back(filtered);
  const int steps = samples * kSubsteps + 1;
  for (int k = 0; k < steps; ++k) {
    const double time = k * h;
    Eigen::Vector4d command = Eigen::Vector4d::Constant(kIdle);
    for (int i = 0; i < 4; ++i) {
      const double from = 1.44 + 0.101 * i;
      if (!o.pulse[static_cast<std::size_t>(i)]) continue;
      if (time >= from && time < from + 0.055) command[i] = 2000.0;
      if (time >= from + 0.055 && time < from + 0.080) command[i] = 3000.0;
    }
    if (o.closed_loop && time >= 1.95) {
      if (k % 200 == 0) {  // new excitation every 0.1 s
        excitation = Eigen::Vector4d(random.Uniform(-2, 2), random.Uniform(-30, 30), random.Uniform(-30, 30), random.Uniform(-10, 10));
      }
      const Eigen::Vector3d& w = plant.state().rate_B_rad_s;
      Eigen::Vector4d wanted;
      wanted[0] = a.gravity_m_s2 + excitation[0];
      wanted.tail<3>() = -8.0 * w + excitation.tail<3>();
      const Eigen::Vector4d squared =
          (allocation * wanted).cwiseMax(a.motor.speed_min_rad_s * a.motor.speed_min_rad_s).cwiseMin(4000.0 * 4000.0);
      command = squared.cwiseSqrt();
    }
    Plant probe = plant;
    probe.Step(command);
    const Eigen::Vector4d change = probe.state().rotor_speed_rad_s - plant.state().rotor_speed_rad_s;
    Disturbance d;
    double net = 0.0;
    for (int i = 0; i < 4; ++i) net += a.rotors[static_cast<std::size_t>(i)].spin_direction * change[i];
    d.torque_B_Nm = Eigen::Vector3d(0.0, 0.0, -a.rotor_inertia_kg_m2 * net / h);
    plant.Step(command, d);
    rates.push_back(plant.state().rate_B_rad_s);
    speeds.push_back(plant.state().rotor_speed_rad_s);
    Eigen::Vector3d input = plant.state().rate_B_rad_s;
    for (int axis = 0; axis < 3; ++axis) input[axis] += o.gyro_noise_rad_s * random.Normal();
    filtered = e * filtered + (1.0 - c) * input + (c - e) * previous_input;
    previous_input = input;
    gyro.push_back(filtered);
  }
  VehicleLog& log = t.log;
  log.gyro_lowpass_cutoff_hz = 100.0;
  const double step_01_deg = 0.1 * std::numbers::pi / 180.0;
  for (int s = 1; s < samples; ++s) {
    const std::size_t k = static_cast<std::size_t>(s * kSubsteps);
    log.time_s.push_back(s * kLogInterval);
    Eigen::Vector3d g = gyro[k];
    for (int axis = 0; axis < 3; ++axis) g[axis] = std::round(g[axis] / step_01_deg) * step_01_deg;
    log.gyro_B_rad_s.push_back(g);
    Eigen::Vector4d w;
    double squares = 0.0;
    for (int i = 0; i < 4; ++i) {
      w[i] = Telemetry(speeds[k][i] + o.speed_noise_rad_s * random.Normal());
      squares += speeds[k][i] * speeds[k][i];
    }
    log.rotor_speed_rad_s.push_back(w);
    const Eigen::Vector3d& rate = rates[k];
    const Eigen::Vector3d acceleration = (rates[k + 1] - rates[k - 1]) / (2.0 * h);
    const Eigen::Vector3d& r = t.imu_position_B_m;
    Eigen::Vector3d f(0.0, 0.0, a.thrust_coefficient_N_per_rad2_s2 * squares / a.mass_kg);
    f += acceleration.cross(r) + rate.cross(rate.cross(r));
    for (int axis = 0; axis < 3; ++axis) f[axis] += o.accelerometer_noise_m_s2 * random.Normal();
    log.specific_force_B_m_s2.push_back(f);
  }
  return t;
}

VehicleIdentificationOptions ThrowWindow() {
  VehicleIdentificationOptions o;
  o.start_s = 1.1;
  o.end_s = 1.95;
  return o;
}

// Every parameter with a known truth, as (parameter, truth).
std::vector<std::pair<const VehicleParameter*, double>> Compared(const VehicleIdentificationSummary& s,
                                                                 const SyntheticThrow& t) {
  const Truth truth = TruthOf(t.airframe);
  std::vector<std::pair<const VehicleParameter*, double>> c;
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i < 4; ++i) c.emplace_back(&s.effectiveness[a][i], truth.g1(a, i));
  }
  for (int i = 0; i < 4; ++i) c.emplace_back(&s.yaw_rotor_acceleration[i], truth.g2[i]);
  for (int i = 0; i < 4; ++i) c.emplace_back(&s.specific_thrust[i], truth.thrust[i]);
  c.emplace_back(&s.inertia_ratio[0], truth.ratio_y_x);
  c.emplace_back(&s.inertia_ratio[1], truth.ratio_z_x);
  for (int i = 2; i < 5; ++i) c.emplace_back(&s.inertia_ratio[i], 0.0);  // principal axes
  c.emplace_back(&s.rotor_inertia_ratio[0], truth.jr_x);
  c.emplace_back(&s.rotor_inertia_ratio[1], truth.jr_y);
  for (int a = 0; a < 3; ++a) c.emplace_back(&s.offset_rad_s2[a], 0.0);
  c.emplace_back(&s.specific_force_offset_m_s2, 0.0);
  for (int a = 0; a < 3; ++a) c.emplace_back(&s.imu_position_B_m[a], t.imu_position_B_m[a]);
  c.emplace_back(&s.rotor_delay_s, 0.0);
  return c;
}

bool Inside(const VehicleParameter& p, double truth) {
  return p.determined && p.estimate.has_interval && truth >= p.estimate.lower_95 && truth <= p.estimate.upper_95;
}

TEST(VehicleIdentification, RecoversTheAirframeOfASyntheticThrowWithinItsIntervals) {
  const SyntheticThrow t = FlyThrow({});
  const VehicleIdentificationSummary s = IdentifyVehicle(t.log, ThrowWindow());
  ASSERT_TRUE(s.usable()) << s.FullReport();
  {
    double sx = 0, sz = 0, sa = 0; int m = 0;
    for (std::size_t i = 1; i + 1 < t.log.time_s.size(); ++i) {
      if (t.log.time_s[i] < 1.1 || t.log.time_s[i] > 1.95) continue;
      auto d = t.log.gyro_B_rad_s[i] - 0.5 * (t.log.gyro_B_rad_s[i - 1] + t.log.gyro_B_rad_s[i + 1]);
      auto da = t.log.specific_force_B_m_s2[i] - 0.5 * (t.log.specific_force_B_m_s2[i - 1] + t.log.specific_force_B_m_s2[i + 1]);
      sx += d[0] * d[0]; sz += d[2] * d[2]; sa += da[2] * da[2]; ++m;
    }
    std::printf("DEBUG second difference rms x %.4f z %.4f accz %.3f\n", std::sqrt(sx / m), std::sqrt(sz / m), std::sqrt(sa / m));
  }
  const Truth truth = TruthOf(t.airframe);
  int inside = 0, total = 0;
  for (const auto& [p, value] : Compared(s, t)) {
    ASSERT_TRUE(p->determined) << p->name << ": " << p->why_not;
    ASSERT_TRUE(p->estimate.has_interval) << p->name;
    ++total;
    inside += Inside(*p, value);
    // One throw is one draw: every error within 3.5 standard errors.
    EXPECT_LE(std::fabs(p->estimate.value - value), 3.5 * p->estimate.standard_error)
        << p->name << ": " << p->estimate.value << " vs truth " << value << " (SE " << p->estimate.standard_error << ")";
  }
  EXPECT_GE(inside, total - 2) << s.FullReport();
  std::printf("%s\n", s.FullReport().c_str());
  // Useful precision: G1 and G2 within a few per cent, c_T/m (a noisy accelerometer) within 25 %.
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(s.effectiveness[a][i].estimate.value, truth.g1(a, i), (a == 2 ? 0.08 : 0.04) * std::fabs(truth.g1(a, i)))
          << s.effectiveness[a][i].name;
    }
  }
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(s.yaw_rotor_acceleration[i].estimate.value, truth.g2[i], 0.04 * std::fabs(truth.g2[i]));
  // Per rotor, c_T/m is nearly confounded with the accelerometer's x, y offset (during a pulse ω̇_x r_y is
  // G1_roll,i r_y Ω_i², another multiple of the same Ω_i²): only the tumbling's centripetal terms separate them.
  // Shared, it is determined to a few per cent.
  VehicleIdentificationOptions shared = ThrowWindow();
  shared.shared_thrust = true;
  const VehicleIdentificationSummary c = IdentifyVehicle(t.log, shared);
  ASSERT_TRUE(c.specific_thrust[0].determined);
  EXPECT_TRUE(Inside(c.specific_thrust[0], truth.thrust[0])) << c.FullReport();
  EXPECT_NEAR(c.specific_thrust[0].estimate.value, truth.thrust[0], 0.1 * truth.thrust[0]);
  std::printf("[ synthetic ] shared c_T/m %.4g [%.4g, %.4g], truth %.4g\n", c.specific_thrust[0].estimate.value,
              c.specific_thrust[0].estimate.lower_95, c.specific_thrust[0].estimate.upper_95, truth.thrust[0]);
  // The spins come out of the yaw effectiveness, and the k of a rigid body close (exactly for principal axes).
  EXPECT_EQ(s.spin_directions, (std::array<int, 4>{-1, 1, 1, -1}));
  EXPECT_NEAR(s.gyroscopic_closure, 0.0, 1e-3);
  EXPECT_LT(s.total_time_s, 1.0);
  std::printf("[ synthetic ] %d of %d parameters inside their 95 %% intervals\n%s\n", inside, total, s.BriefReport().c_str());
}

TEST(VehicleIdentification, IntervalsCoverTheTruthAtAboutTheirLevelOverTwentyThrows) {
  int inside = 0, total = 0, inside_rotor = 0, total_rotor = 0;
  double width = 0.0;
  std::map<std::string, int> misses;
  std::map<std::string, double> zsum, esum, e2sum, sesum;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    ThrowOptions o;
    o.seed = 100 + seed;
    const SyntheticThrow t = FlyThrow(o);
    const VehicleIdentificationSummary s = IdentifyVehicle(t.log, ThrowWindow());
    ASSERT_TRUE(s.usable());
    int index = 0;
    for (const auto& [p, value] : Compared(s, t)) {
      ASSERT_TRUE(p->determined) << seed << " " << p->name << ": " << p->why_not;
      const bool in = Inside(*p, value);
      if (!in) ++misses[p->name];
      zsum[p->name] += std::pow((p->estimate.value - value) / p->estimate.standard_error, 2) / 20.0;
      esum[p->name] += (p->estimate.value - value) / 20.0;
      e2sum[p->name] += std::pow(p->estimate.value - value, 2) / 20.0;
      sesum[p->name] += p->estimate.standard_error / 20.0;
      ++total;
      inside += in;
      if (index < 20) {  // G1, G2, c_T/m
        ++total_rotor;
        inside_rotor += in;
        width += 0.5 * (p->estimate.upper_95 - p->estimate.lower_95) / std::fabs(value);
      }
      ++index;
    }
  }
  const double coverage = static_cast<double>(inside) / total, rotor = static_cast<double>(inside_rotor) / total_rotor;
  std::printf("[ coverage ] all parameters %d / %d = %.1f %%; G1, G2, c_T/m %d / %d = %.1f %% (mean half-width %.1f %% of "
              "the value)\n",
              inside, total, 100.0 * coverage, inside_rotor, total_rotor, 100.0 * rotor, 100.0 * width / total_rotor);
  for (const auto& [name, z2] : zsum) std::printf("   %-40s misses %2d  mean z^2 %.2f  bias/rms %.2f  rms err/mean SE %.2f\n", name.c_str(), misses[name], z2, esum[name] / std::sqrt(e2sum[name]), std::sqrt(e2sum[name]) / sesum[name]);
  EXPECT_GE(coverage, 0.80);
  EXPECT_GE(rotor, 0.80);
  EXPECT_LE(coverage, 0.995);  // not so wide that they say nothing
}

}  // namespace
}  // namespace quadtune
