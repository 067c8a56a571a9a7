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
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "core/airframe.hpp"
#include "core/plant.hpp"
#include "core/random.hpp"
#include "io/log_vehicle.hpp"
#include "optimize/vehicle_airframe.hpp"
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
  std::printf("[ synthetic ] %d of %d parameters inside their 95 %% intervals\n%s\n", inside, total, s.BriefReport().c_str());
}

TEST(VehicleIdentification, IntervalsCoverTheTruthAtAboutTheirLevelOverTwentyThrows) {
  int inside = 0, total = 0, inside_rotor = 0, total_rotor = 0;
  double width = 0.0;
  std::map<std::string, int> misses;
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
  std::string missed;
  for (const auto& [name, count] : misses) missed += " " + name + " " + std::to_string(count) + ",";
  std::printf("[ coverage ] misses of 20:%s\n", missed.c_str());
  EXPECT_GE(coverage, 0.80);
  EXPECT_GE(rotor, 0.80);
  EXPECT_LE(coverage, 0.995);  // not so wide that they say nothing
}

TEST(VehicleIdentification, SaysWhatAWindowDoesNotDetermineAndGivesItNoInterval) {
  // Rotor 3 is never pulsed: it idles at 530 rad/s, so its Ω² is a constant and its Ω̇ telemetry noise.
  ThrowOptions o;
  o.pulse = {true, true, true, false};
  const SyntheticThrow t = FlyThrow(o);
  const VehicleIdentificationSummary s = IdentifyVehicle(t.log, ThrowWindow());
  ASSERT_TRUE(s.usable());
  for (const VehicleParameter* p : {&s.effectiveness[0][3], &s.effectiveness[1][3], &s.effectiveness[2][3],
                                    &s.yaw_rotor_acceleration[3], &s.specific_thrust[3]}) {
    EXPECT_FALSE(p->determined) << p->name;
    EXPECT_FALSE(p->estimate.has_interval) << p->name;
    EXPECT_NE(p->why_not.find("not excited"), std::string::npos) << p->name << ": " << p->why_not;
  }
  const Truth truth = TruthOf(t.airframe);
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(s.effectiveness[a][i].determined) << s.effectiveness[a][i].name;
      EXPECT_NEAR(s.effectiveness[a][i].estimate.value, truth.g1(a, i), 0.1 * std::fabs(truth.g1(a, i)));
    }
  }
  EXPECT_NE(s.effectiveness[0][3].why_not.find("rotor 3's speed varies by only"), std::string::npos)
      << s.effectiveness[0][3].why_not;
  // The spin of the idle rotor follows from the other three (two spin each way), so the rotors' gyroscopic
  // term stays in the model.
  EXPECT_EQ(s.spin_directions, (std::array<int, 4>{-1, 1, 1, -1}));
  // With the speed check off, the collinearity check still finds Ω_3² to be the offset over again.
  VehicleIdentificationOptions collinear = ThrowWindow();
  collinear.min_rotor_speed_variation = 0.0;
  const VehicleIdentificationSummary c = IdentifyVehicle(t.log, collinear);
  for (int a = 0; a < 3; ++a) {
    EXPECT_FALSE(c.effectiveness[a][3].determined);
    EXPECT_NE(c.effectiveness[a][3].why_not.find("offset"), std::string::npos) << c.effectiveness[a][3].why_not;
  }
  std::printf("[ undetermined ] %s: %s\n", s.effectiveness[0][3].name.c_str(), s.effectiveness[0][3].why_not.c_str());
  // Options the fit was not asked for say so too.
  VehicleIdentificationOptions no_thrust = ThrowWindow();
  no_thrust.axes[3] = false;
  const VehicleIdentificationSummary u = IdentifyVehicle(t.log, no_thrust);
  EXPECT_FALSE(u.specific_thrust[0].determined);
  EXPECT_NE(u.specific_thrust[0].why_not.find("not fitted"), std::string::npos);
}

TEST(VehicleIdentification, TheGyroscopicTermMattersOnATumblingThrow) {
  const SyntheticThrow t = FlyThrow({});
  const VehicleIdentificationSummary with = IdentifyVehicle(t.log, ThrowWindow());
  VehicleIdentificationOptions o = ThrowWindow();
  o.fit_gyroscopic = false;
  const VehicleIdentificationSummary without = IdentifyVehicle(t.log, o);
  const Truth truth = TruthOf(t.airframe);
  double worst_with = 0.0, worst_without = 0.0;
  for (int a = 0; a < 3; ++a) {
    // ω × Jω is many times the noise on every axis of this throw ...
    EXPECT_GT(with.axes[a].gyroscopic_rms, 2.0 * with.axes[a].noise) << a;
    // ... and left out, the residual grows and the effectiveness absorbs it.
    EXPECT_GT(without.axes[a].rmse, 1.5 * with.axes[a].rmse) << a;
    for (int i = 0; i < 4; ++i) {
      worst_with = std::max(worst_with, std::fabs(with.effectiveness[a][i].estimate.value / truth.g1(a, i) - 1.0));
      worst_without = std::max(worst_without, std::fabs(without.effectiveness[a][i].estimate.value / truth.g1(a, i) - 1.0));
    }
  }
  EXPECT_GT(worst_without, 2.0 * worst_with);
  std::printf("[ gyroscopic ] RMS of the term / residual noise: roll %.1f / %.2f, pitch %.1f / %.2f, yaw %.1f / %.2f rad/s^2; "
              "residual RMS without it %.2f, %.2f, %.2f; worst G1 error %.1f %% with, %.1f %% without\n",
              with.axes[0].gyroscopic_rms, with.axes[0].noise, with.axes[1].gyroscopic_rms, with.axes[1].noise,
              with.axes[2].gyroscopic_rms, with.axes[2].noise, without.axes[0].rmse, without.axes[1].rmse, without.axes[2].rmse,
              100.0 * worst_with, 100.0 * worst_without);
}

TEST(VehicleIdentification, ReplayOfTheIdentifiedModelFollowsTheSyntheticRates) {
  ThrowOptions o;
  o.duration_s = 4.0;
  o.closed_loop = true;
  const SyntheticThrow t = FlyThrow(o);
  const VehicleIdentificationSummary s = IdentifyVehicle(t.log, ThrowWindow());
  ReplayOptions r;
  r.start_s = 1.1;
  r.end_s = 3.9;
  const ReplaySummary own = ReplayFit(s.Model(), t.log, r);
  EXPECT_GE(own.horizons, 54);  // 2.8 s of 50 ms horizons
  for (int a = 0; a < 3; ++a) {
    EXPECT_GT(own.fit_percent[static_cast<std::size_t>(a)], 90.0) << own.BriefReport();
    EXPECT_GT(own.fit_percent[static_cast<std::size_t>(a)], own.hold_fit_percent[static_cast<std::size_t>(a)] + 20.0);
  }
  // A model with the wrong layout (roll effectiveness of the wrong sign) does not.
  VehicleModel wrong = s.Model();
  wrong.effectiveness_rad_s2_per_rad2_s2.row(0) *= -1.0;
  EXPECT_LT(ReplayFit(wrong, t.log, r).fit_percent[0], own.hold_fit_percent[0]);
  std::printf("[ replay ] synthetic, fitted on the throw, replayed 1.1-3.9 s: %s\n", own.BriefReport().c_str());
}

// Eight seconds with the closed loop after the throw (its speed: bench BM_IdentifyVehicle_Log00258).
TEST(VehicleIdentification, TheClosedLoopAfterTheThrowDoesNotBiasTheEffectiveness) {
  ThrowOptions o;
  o.duration_s = 8.0;
  o.closed_loop = true;
  const SyntheticThrow t = FlyThrow(o);
  ASSERT_GE(t.log.time_s.size(), 4000u);
  VehicleIdentificationOptions all;
  all.start_s = 1.1;
  const VehicleIdentificationSummary s = IdentifyVehicle(t.log, all);
  ASSERT_TRUE(s.usable());
  // The commands come from the rates, but the regression is on the measured speeds: no bias.
  const Truth truth = TruthOf(t.airframe);
  int inside = 0;
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i < 4; ++i) inside += Inside(s.effectiveness[a][i], truth.g1(a, i));
  }
  EXPECT_GE(inside, 10);
  std::printf("[ closed loop ] %zu samples (%.1f s at 504 Hz), %d Ceres iterations; %d of 12 G1 inside\n",
              t.log.time_s.size(), t.log.time_s.back(), s.iterations, inside);
}

TEST(VehicleIdentification, RefusesBadOptionsAndLogs) {
  const SyntheticThrow t = FlyThrow({});
  VehicleIdentificationOptions o = ThrowWindow();
  o.derivative_cutoff_hz = 300.0;  // above the log's Nyquist frequency
  EXPECT_THROW(IdentifyVehicle(t.log, o), std::invalid_argument);
  o = ThrowWindow();
  o.end_s = o.start_s;
  EXPECT_THROW(IdentifyVehicle(t.log, o), std::invalid_argument);
  o = ThrowWindow();
  o.spin_directions = {1, 2, 1, 1};
  EXPECT_THROW(IdentifyVehicle(t.log, o), std::invalid_argument);
  VehicleLog gap = t.log;
  for (std::size_t k = 500; k < gap.time_s.size(); ++k) gap.time_s[k] += 0.01;  // a 10 ms hole
  EXPECT_THROW(IdentifyVehicle(gap, ThrowWindow()), std::invalid_argument);
  VehicleLog short_rotors = t.log;
  short_rotors.rotor_speed_rad_s.pop_back();
  EXPECT_THROW(IdentifyVehicle(short_rotors, ThrowWindow()), std::invalid_argument);
  VehicleLog nan = t.log;
  nan.gyro_B_rad_s[700].x() = std::nan("");
  EXPECT_THROW(IdentifyVehicle(nan, ThrowWindow()), std::invalid_argument);
  o = ThrowWindow();
  o.start_s = 1.90;  // 25 samples left after the filters settle
  EXPECT_THROW(IdentifyVehicle(t.log, o), std::invalid_argument);
  ReplayOptions r;
  r.start_s = 1.9;
  r.end_s = 1.92;
  EXPECT_THROW(ReplayFit(VehicleModel{}, t.log, r), std::invalid_argument);
}

// The airframe made from the identified vehicle: with the true mass and rotor offsets its inertias, c_T and c_Q
// are the truth's within their intervals, and in any form (normalised too) it has exactly the identified
// effectiveness and specific thrust (docs/model.md §1.4–§1.5 applied to the airframe written).
TEST(VehicleAirframe, TheThrowsAirframeIsTheTruthsWithinItsIntervalsAndKeepsTheEffectiveness) {
  const SyntheticThrow t = FlyThrow({});
  VehicleIdentificationOptions o = ThrowWindow();
  o.shared_thrust = true;
  const VehicleIdentificationSummary s = IdentifyVehicle(t.log, o);
  ASSERT_TRUE(s.usable()) << s.FullReport();
  const Airframe& truth = t.airframe;
  VehicleAirframeOptions given;
  given.mass_kg = truth.mass_kg;
  given.rotor_offset_m = Eigen::Vector2d(0.061, 0.092);
  const VehicleAirframe a = AirframeFromVehicle(s, given);
  const Airframe& f = a.airframe;
  ASSERT_TRUE(f.inertia_ci95_kg_m2 && f.thrust_coefficient_ci95_N_per_rad2_s2 && f.torque_coefficient_ci95_Nm_per_rad2_s2);
  auto inside = [](const Interval& ci, double value) { return ci.lo <= value && value <= ci.hi; };
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_TRUE(inside((*f.inertia_ci95_kg_m2)[k], truth.inertia_kg_m2[static_cast<Eigen::Index>(k)]))
        << "J[" << k << "] " << f.inertia_kg_m2[static_cast<Eigen::Index>(k)] << " [" << (*f.inertia_ci95_kg_m2)[k].lo
        << ", " << (*f.inertia_ci95_kg_m2)[k].hi << "], truth " << truth.inertia_kg_m2[static_cast<Eigen::Index>(k)];
  }
  EXPECT_TRUE(inside(*f.thrust_coefficient_ci95_N_per_rad2_s2, truth.thrust_coefficient_N_per_rad2_s2));
  EXPECT_TRUE(inside(*f.torque_coefficient_ci95_Nm_per_rad2_s2, truth.torque_coefficient_Nm_per_rad2_s2));
  EXPECT_NEAR(f.rotor_inertia_kg_m2, truth.rotor_inertia_kg_m2, 0.3 * truth.rotor_inertia_kg_m2);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(f.rotors[i].spin_direction, truth.rotors[i].spin_direction);
    EXPECT_NEAR(f.rotors[i].position_B_m.x(), truth.rotors[i].position_B_m.x(), 0.1 * 0.061);
    EXPECT_NEAR(f.rotors[i].position_B_m.y(), truth.rotors[i].position_B_m.y(), 0.1 * 0.092);
  }
  EXPECT_EQ(a.rotor_names, (std::array<std::string, 4>{"rear-right", "front-right", "rear-left", "front-left"}));

  const VehicleAirframe normalised = AirframeFromVehicle(s, {});
  EXPECT_TRUE(normalised.normalised);
  EXPECT_EQ(normalised.airframe.mass_kg, 1.0);
  for (const VehicleAirframe* x : {&a, &normalised}) {
    const Truth back = TruthOf(x->airframe);
    for (int axis = 0; axis < 2; ++axis) {
      for (int i = 0; i < 4; ++i) {
        const double identified = s.effectiveness[static_cast<std::size_t>(axis)][static_cast<std::size_t>(i)].estimate.value;
        EXPECT_NEAR(back.g1(axis, i), identified, 1e-12 * std::abs(identified));
      }
    }
    EXPECT_NEAR(back.thrust[0], s.specific_thrust[0].estimate.value, 1e-12 * s.specific_thrust[0].estimate.value);
    x->airframe.Validate();
  }
  // A rotor the log does not determine: no airframe, and the message says which parameter and why.
  VehicleIdentificationSummary missing = s;
  missing.effectiveness[0][2].determined = false;
  missing.effectiveness[0][2].why_not = "rotor not excited";
  try {
    AirframeFromVehicle(missing, given);
    ADD_FAILURE() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(missing.effectiveness[0][2].name), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rotor not excited"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------------------------
// The real throws.

const char* kLog258 = "data/flight-logs/LOG00258_flight.csv";
const char* kLog262 = "data/flight-logs/LOG00262_flight.csv";

// The shared CSV through the one reader of flight logs (io/log_vehicle.hpp).
VehicleLog ReadFlightLog(const std::filesystem::path& path) {
  VehicleLogRequest request;
  request.gyro_lowpass_cutoff_hz = 100.0;  // PROVENANCE.md: gyro low-pass 1 = PT1 at 100 Hz, the logged gyro after it
  return ReadVehicleLog(path, request).log;
}

// The throw: released at ~1.04 s (the hand's last push), free fall with every motor pulsed in turn from
// 1.44 s, closed loop from ~1.9 s. The window starts after the release; the filters' settling takes its first
// 78 ms, so the free fall before the pulses (tumbling at ~10 rad/s, motors idle) is in it.
VehicleIdentificationOptions RealThrowWindow() {
  VehicleIdentificationOptions o;
  o.start_s = 1.1;
  o.end_s = 1.95;
  return o;
}

struct RealLogs {
  VehicleLog log[2];
  VehicleIdentificationSummary throw_fit[2];
};

const RealLogs& Real() {
  static const RealLogs logs = [] {
    RealLogs r;
    r.log[0] = ReadFlightLog(test::SharedPath(kLog258));
    r.log[1] = ReadFlightLog(test::SharedPath(kLog262));
    for (int i = 0; i < 2; ++i) r.throw_fit[i] = IdentifyVehicle(r.log[i], RealThrowWindow());
    return r;
  }();
  return logs;
}

#define REQUIRE_REAL_LOGS()                                \
  QUADTUNE_REQUIRE_SHARED_FILE(test::SharedPath(kLog258)); \
  QUADTUNE_REQUIRE_SHARED_FILE(test::SharedPath(kLog262))

std::string EffectivenessTable(const VehicleIdentificationSummary& s) {
  std::string text;
  char line[256];
  const char* axes[3] = {"roll ", "pitch", "yaw  "};
  for (int a = 0; a < 3; ++a) {
    std::snprintf(line, sizeof line, "    G1 %s [1e-6]:", axes[a]);
    text += line;
    for (int i = 0; i < 4; ++i) {
      const Estimate& e = s.effectiveness[a][i].estimate;
      std::snprintf(line, sizeof line, "  %+7.2f [%+7.2f, %+7.2f]", 1e6 * e.value, 1e6 * e.lower_95, 1e6 * e.upper_95);
      text += line;
    }
    text += "\n";
  }
  text += "    G2 yaw   [1e-3]:";
  for (int i = 0; i < 4; ++i) {
    const Estimate& e = s.yaw_rotor_acceleration[i].estimate;
    std::snprintf(line, sizeof line, "  %+7.3f [%+7.3f, %+7.3f]", 1e3 * e.value, 1e3 * e.lower_95, 1e3 * e.upper_95);
    text += line;
  }
  text += "\n    c_T/m    [1e-7]:";
  for (int i = 0; i < 4; ++i) {
    const VehicleParameter& p = s.specific_thrust[i];
    std::snprintf(line, sizeof line, "  %+7.2f [%+7.2f, %+7.2f]", 1e7 * p.estimate.value, 1e7 * p.estimate.lower_95,
                  1e7 * p.estimate.upper_95);
    text += p.determined ? line : "  (not determined)";
  }
  return text + "\n";
}

TEST(VehicleIdentificationRealLogs, SignsAreTheQuadXLayoutInBetaflightOrderAndTheGyroIsFlu) {
  REQUIRE_REAL_LOGS();
  // Betaflight QUAD-X: 0 rear-right, 1 front-right, 2 rear-left, 3 front-left. With the gyro in FLU axes
  // (x nose, y left, z up): the right rotors roll the body negative, the rear ones pitch it positive (nose
  // down about +y), and a rotor's drag yaws the body against its spin. The logs show exactly that, so the
  // logged gyro is FLU (in FRD the rear rotors would pitch it negative), and rotors 0 and 3 (yaw +) spin
  // clockwise seen from above: Betaflight's default "props in" directions.
  const int roll[4] = {-1, -1, 1, 1}, pitch[4] = {1, -1, 1, -1}, yaw[4] = {1, -1, -1, 1};
  for (int l = 0; l < 2; ++l) {
    const VehicleIdentificationSummary& s = Real().throw_fit[l];
    ASSERT_TRUE(s.usable()) << s.FullReport();
    for (int i = 0; i < 4; ++i) {
      const int expected[3] = {roll[i], pitch[i], yaw[i]};
      for (int a = 0; a < 3; ++a) {
        const VehicleParameter& p = s.effectiveness[a][i];
        ASSERT_TRUE(p.determined) << p.name << ": " << p.why_not;
        EXPECT_GT(expected[a] * p.estimate.lower_95, 0.0) << p.name;  // the whole interval on the right side
        EXPECT_GT(expected[a] * p.estimate.upper_95, 0.0) << p.name;
      }
      // The rotor's reaction when it speeds up has the sign of its drag torque (both −s_i).
      EXPECT_GT(yaw[i] * s.yaw_rotor_acceleration[i].estimate.lower_95, 0.0) << i;
    }
    EXPECT_EQ(s.spin_directions, (std::array<int, 4>{-1, 1, 1, -1}));
    // The accelerometer is z up too: +g standing still before the throw.
    double mean_z = 0.0;
    int count = 0;
    for (std::size_t k = 0; k < Real().log[l].time_s.size() && Real().log[l].time_s[k] < 0.5; ++k, ++count) {
      mean_z += Real().log[l].specific_force_B_m_s2[k].z();
    }
    EXPECT_NEAR(mean_z / count, 9.8, 0.5);
    std::printf("[ %s throw %.2f-%.2f s, %.0f ms ]\n%s", l == 0 ? "LOG00258" : "LOG00262", s.window_start_s, s.window_end_s,
                1e3 * s.total_time_s, EffectivenessTable(s).c_str());
    std::printf("    J_y/J_x %.3f +- %.3f, J_z/J_x %.3f +- %.3f, J_xz/J_x %.3f +- %.3f, J_r/J_x %.2g, J_r/J_y %.2g, "
                "accelerometer z %.1f mm, rotor delay %.2f ms +- %.2f\n",
                s.inertia_ratio[0].estimate.value, s.inertia_ratio[0].estimate.upper_95 - s.inertia_ratio[0].estimate.value,
                s.inertia_ratio[1].estimate.value, s.inertia_ratio[1].estimate.upper_95 - s.inertia_ratio[1].estimate.value,
                s.inertia_ratio[3].estimate.value, s.inertia_ratio[3].estimate.upper_95 - s.inertia_ratio[3].estimate.value,
                s.rotor_inertia_ratio[0].estimate.value, s.rotor_inertia_ratio[1].estimate.value,
                1e3 * s.imu_position_B_m[2].estimate.value, 1e3 * s.rotor_delay_s.estimate.value,
                1e3 * (s.rotor_delay_s.estimate.upper_95 - s.rotor_delay_s.estimate.value));
  }
}

TEST(VehicleIdentificationRealLogs, TheRearRotorsYawMoreBecauseTheGyroAxesAreNotPrincipal) {
  REQUIRE_REAL_LOGS();
  // In the gyro's axes the yaw effectiveness of the rear rotors is 2-4x the front ones'. The gyroscopic term
  // finds the inertia tensor's J_xz/J_x ≈ 0.1 (the axes are not principal), and with J_xz the body's response
  // to a roll torque has a yaw part: G1_yaw,i = (τ_z,i − (J_xz/J_x) τ_x,i)/(J_x (J_z/J_x − (J_xz/J_x)²)) while
  // G1_roll,i ≈ (J_z/J_x) τ_x,i/(…), so τ_z,i ∝ G1_yaw,i + (J_xz/J_z) G1_roll,i. Undone, the four rotors' drag
  // torques come out alike: the asymmetry is the coupling, not the rotors.
  for (int l = 0; l < 2; ++l) {
    const VehicleIdentificationSummary& s = Real().throw_fit[l];
    const double coupling = s.inertia_ratio[3].estimate.value / s.inertia_ratio[1].estimate.value;  // J_xz/J_z
    double raw_lo = INFINITY, raw_hi = 0.0, lo = INFINITY, hi = 0.0;
    char text[256];
    std::string line;
    for (int i = 0; i < 4; ++i) {
      const double raw = std::fabs(s.effectiveness[2][i].estimate.value);
      const double drag = std::fabs(s.effectiveness[2][i].estimate.value + coupling * s.effectiveness[0][i].estimate.value);
      raw_lo = std::min(raw_lo, raw), raw_hi = std::max(raw_hi, raw), lo = std::min(lo, drag), hi = std::max(hi, drag);
      std::snprintf(text, sizeof text, " %.2f -> %.2f", 1e6 * raw, 1e6 * drag);
      line += text;
    }
    EXPECT_GT(s.inertia_ratio[3].estimate.lower_95, 0.05);
    EXPECT_GT(raw_hi / raw_lo, 2.5);
    EXPECT_LT(hi / lo, 1.8);
    std::printf("[ %s ] J_xz/J_z %.3f; |G1 yaw| [1e-6] as identified -> with the coupling undone:%s (max/min %.1f -> %.1f)\n",
                l == 0 ? "LOG00258" : "LOG00262", coupling, line.c_str(), raw_hi / raw_lo, hi / lo);
  }
}

TEST(VehicleIdentificationRealLogs, TheTwoThrowsAgreeWhereTheVehicleIsTheSame) {
  REQUIRE_REAL_LOGS();
  const VehicleIdentificationSummary &a = Real().throw_fit[0], &b = Real().throw_fit[1];
  auto z = [](const VehicleParameter& p, const VehicleParameter& q) {
    return (p.estimate.value - q.estimate.value) / std::hypot(p.estimate.standard_error, q.estimate.standard_error);
  };
  std::string text;
  char line[160];
  for (int x = 0; x < 3; ++x) {
    for (int i = 0; i < 4; ++i) {
      std::snprintf(line, sizeof line, " %s %+.1f", a.effectiveness[x][i].name.c_str(), z(a.effectiveness[x][i], b.effectiveness[x][i]));
      text += line;
    }
  }
  for (int i = 0; i < 4; ++i) {
    std::snprintf(line, sizeof line, " G2 %d %+.1f", i, z(a.yaw_rotor_acceleration[i], b.yaw_rotor_acceleration[i]));
    text += line;
  }
  std::printf("[ 258 vs 262 ] difference / combined SE:%s\n", text.c_str());
  // Roll and yaw effectiveness and the rotors' reaction: the same within 2.5 combined standard errors (the
  // combined 99 % interval).
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT(std::fabs(z(a.effectiveness[0][i], b.effectiveness[0][i])), 2.5) << i;
    EXPECT_LT(std::fabs(z(a.effectiveness[2][i], b.effectiveness[2][i])), 2.5) << i;
    EXPECT_LT(std::fabs(z(a.yaw_rotor_acceleration[i], b.yaw_rotor_acceleration[i])), 2.5) << i;
  }
  // Pitch differs beyond the intervals on three rotors (12 % at most), and so does the inertia tensor's
  // J_xz/J_x (0.083 against 0.117): the mass distribution along x changed between the throws (a battery
  // that moved under its strap). Each log's intervals describe its own noise, not that change.
  for (int i = 0; i < 4; ++i) {
    const double p = a.effectiveness[1][i].estimate.value, q = b.effectiveness[1][i].estimate.value;
    EXPECT_LT(std::fabs(p - q), 0.15 * std::fabs(p + q) / 2.0) << i;
  }
  EXPECT_GT(std::fabs(z(a.inertia_ratio[3], b.inertia_ratio[3])), 3.0);
  // What the vehicle is, not how it was loaded: the inertia ratios J_y/J_x, J_z/J_x within 10 %, the
  // accelerometer 11-12 mm below the centre of mass in both, and one c_T/m. The throw's accelerometer
  // determines c_T/m poorly (258: 4.2e-7 [3.0, 5.4]e-7 shared; per rotor the offset of the accelerometer is
  // nearly confounded with it): the whole flight, whose hover holds the weight, determines it to 5 %.
  EXPECT_NEAR(a.inertia_ratio[0].estimate.value, b.inertia_ratio[0].estimate.value, 0.1);
  EXPECT_NEAR(a.inertia_ratio[1].estimate.value, b.inertia_ratio[1].estimate.value, 0.15);
  EXPECT_LT(std::fabs(z(a.imu_position_B_m[2], b.imu_position_B_m[2])), 2.0);
  VehicleIdentificationOptions shared;
  shared.start_s = 1.1;
  shared.end_s = 8.25;  // before the catches at 8.30 s (258) and 8.62 s (262)
  shared.shared_thrust = true;
  const VehicleIdentificationSummary ca = IdentifyVehicle(Real().log[0], shared), cb = IdentifyVehicle(Real().log[1], shared);
  EXPECT_LT(std::fabs(z(ca.specific_thrust[0], cb.specific_thrust[0])), 2.0);
  // ... which holds the vehicle at the logs' hover speed (1900-2000 rad/s): 4 (c_T/m) Ω² = g.
  for (const auto* c : {&ca, &cb}) {
    const double hover = std::sqrt(9.81 / (4.0 * c->specific_thrust[0].estimate.value));
    EXPECT_GT(hover, 1850.0);
    EXPECT_LT(hover, 2100.0);
  }
  std::printf("[ 258 vs 262 ] shared c_T/m (whole flights) %.3g [%.3g, %.3g] and %.3g [%.3g, %.3g] m/s^2 per (rad/s)^2\n",
              ca.specific_thrust[0].estimate.value, ca.specific_thrust[0].estimate.lower_95, ca.specific_thrust[0].estimate.upper_95,
              cb.specific_thrust[0].estimate.value, cb.specific_thrust[0].estimate.lower_95, cb.specific_thrust[0].estimate.upper_95);
}

TEST(VehicleIdentificationRealLogs, EachThrowsModelPredictsTheOtherThrowsRates) {
  REQUIRE_REAL_LOGS();
  // Fit on one log's throw, replay 50 ms horizons of the other's. Floor: 90 % on every axis and 20 points above
  // "the rate holds". Both directions give 94-98 %; the fit peaks at the identified model (0.9x or 1.1x G1 and
  // G2 score lower), and a model 30 % off (0.7x or 1.3x), without its gyroscopic term or without G2 falls below
  // the floor on some axis (checked here): the floor tells a model that is right to about 20 % from one that
  // is not.
  ReplayOptions r;
  r.start_s = 1.1;
  r.end_s = 1.95;
  for (int from = 0; from < 2; ++from) {
    const int to = 1 - from;
    const VehicleModel model = Real().throw_fit[from].Model();
    const ReplaySummary own = ReplayFit(model, Real().log[from], r);
    const ReplaySummary cross = ReplayFit(model, Real().log[to], r);
    for (int a = 0; a < 3; ++a) {
      const auto x = static_cast<std::size_t>(a);
      EXPECT_GT(cross.fit_percent[x], 90.0) << cross.BriefReport();
      EXPECT_GT(cross.fit_percent[x], cross.hold_fit_percent[x] + 20.0) << cross.BriefReport();
    }
    auto worst = [&](const VehicleModel& m) {
      const ReplaySummary x = ReplayFit(m, Real().log[to], r);
      return *std::min_element(x.fit_percent.begin(), x.fit_percent.end());
    };
    std::string scan;
    for (double f : {0.7, 0.9, 1.1, 1.3}) {
      VehicleModel scaled = model;
      scaled.effectiveness_rad_s2_per_rad2_s2 *= f;
      scaled.yaw_rotor_acceleration *= f;
      const double w = worst(scaled);
      if (f == 0.7 || f == 1.3) {
        EXPECT_LT(w, 90.0) << f;
      }
      EXPECT_LT(w, *std::min_element(cross.fit_percent.begin(), cross.fit_percent.end())) << f;
      char text[64];
      std::snprintf(text, sizeof text, " x%.1f: %.1f %%", f, w);
      scan += text;
    }
    VehicleModel no_gyro = model, no_g2 = model;
    no_gyro.gyroscopic.setZero();
    no_g2.yaw_rotor_acceleration.setZero();
    EXPECT_LT(worst(no_gyro), 90.0);
    EXPECT_LT(worst(no_g2), 90.0);
    std::printf("[ replay ] fit on %s, throw window:\n    own   %s\n    cross %s\n    worst axis on the other log:%s; "
                "without the gyroscopic term %.1f %%, without G2 %.1f %%\n",
                from == 0 ? "258" : "262", own.BriefReport().c_str(), cross.BriefReport().c_str(), scan.c_str(), worst(no_gyro),
                worst(no_g2));
  }
}

TEST(VehicleIdentificationRealLogs, TheWholeFlightGivesAModelOfTheHoverToo) {
  REQUIRE_REAL_LOGS();
  // The throw's model predicts the throw but not the closed-loop hover: there the four rotors' G1 Ω² nearly
  // cancel, and errors of a few per cent in each leave a trim error of tens of rad/s^2. Fitted on the whole
  // flight (release to landing) the model predicts both, on the other log too.
  const double end[2] = {8.25, 8.55};  // before the catch (8.30 s, 8.62 s)
  ReplayOptions hover;
  hover.start_s = 1.95;
  hover.end_s = 8.2;
  VehicleIdentificationSummary whole[2];
  for (int l = 0; l < 2; ++l) {
    VehicleIdentificationOptions o;
    o.start_s = 1.1;
    o.end_s = end[l];
    whole[l] = IdentifyVehicle(Real().log[l], o);
    ASSERT_TRUE(whole[l].usable());
  }
  for (int from = 0; from < 2; ++from) {
    const ReplaySummary throw_model = ReplayFit(Real().throw_fit[from].Model(), Real().log[1 - from], hover);
    const ReplaySummary whole_model = ReplayFit(whole[from].Model(), Real().log[1 - from], hover);
    for (int a = 0; a < 3; ++a) {
      const auto x = static_cast<std::size_t>(a);
      EXPECT_GT(whole_model.fit_percent[x], 70.0) << whole_model.BriefReport();
      EXPECT_GT(whole_model.fit_percent[x], whole_model.hold_fit_percent[x]) << whole_model.BriefReport();
    }
    std::printf("[ replay ] hover 1.95-8.2 s of %s:\n    throw model of %s  %s\n    whole-flight model  %s\n",
                from == 0 ? "262" : "258", from == 0 ? "258" : "262", throw_model.BriefReport().c_str(),
                whole_model.BriefReport().c_str());
    std::printf("    whole-flight fit of %s (%.0f ms):\n%s", from == 0 ? "258" : "262", 1e3 * whole[from].total_time_s,
                EffectivenessTable(whole[from]).c_str());
  }
}

TEST(VehicleIdentificationRealLogs, TheGyroscopicTermMattersOnTheRealThrows) {
  REQUIRE_REAL_LOGS();
  for (int l = 0; l < 2; ++l) {
    const VehicleIdentificationSummary& with = Real().throw_fit[l];
    VehicleIdentificationOptions o = RealThrowWindow();
    o.fit_gyroscopic = false;
    const VehicleIdentificationSummary without = IdentifyVehicle(Real().log[l], o);
    // Pitch (the largest term: (J_z − J_x)/J_y r p with r p ~ 30-60 rad^2/s^2) and yaw: far above the noise.
    EXPECT_GT(with.axes[1].gyroscopic_rms, 3.0 * with.axes[1].noise);
    EXPECT_GT(with.axes[2].gyroscopic_rms, 2.0 * with.axes[2].noise);
    EXPECT_GT(without.axes[1].rmse, 2.0 * with.axes[1].rmse);
    ReplayOptions r;
    r.start_s = 1.1;
    r.end_s = 1.95;
    const ReplaySummary a = ReplayFit(with.Model(), Real().log[1 - l], r), b = ReplayFit(without.Model(), Real().log[1 - l], r);
    EXPECT_GT(a.fit_percent[1], b.fit_percent[1] + 5.0);
    std::printf("[ gyroscopic ] %s: term RMS / noise roll %.1f / %.1f, pitch %.1f / %.1f, yaw %.1f / %.1f rad/s^2; residual "
                "RMS with %.1f %.1f %.1f, without %.1f %.1f %.1f; cross replay pitch %.1f %% with, %.1f %% without\n",
                l == 0 ? "258" : "262", with.axes[0].gyroscopic_rms, with.axes[0].noise, with.axes[1].gyroscopic_rms,
                with.axes[1].noise, with.axes[2].gyroscopic_rms, with.axes[2].noise, with.axes[0].rmse, with.axes[1].rmse,
                with.axes[2].rmse, without.axes[0].rmse, without.axes[1].rmse, without.axes[2].rmse, a.fit_percent[1],
                b.fit_percent[1]);
  }
}

TEST(VehicleIdentificationRealLogs, AWindowWithoutMotorThreesPulseDoesNotDetermineIt) {
  REQUIRE_REAL_LOGS();
  // From 1.35 s (every motor idle after spinning down from the throw) to 1.74 s (motor 3 pulses from 1.7431 s).
  VehicleIdentificationOptions o = RealThrowWindow();
  o.start_s = 1.35;
  o.end_s = 1.74;
  const VehicleIdentificationSummary s = IdentifyVehicle(Real().log[0], o);
  for (int a = 0; a < 3; ++a) {
    EXPECT_FALSE(s.effectiveness[a][3].determined) << s.effectiveness[a][3].name;
    EXPECT_FALSE(s.effectiveness[a][3].estimate.has_interval);
    EXPECT_NE(s.effectiveness[a][3].why_not.find("rotor 3's speed varies by only"), std::string::npos);
    EXPECT_TRUE(s.effectiveness[a][0].determined);
  }
  EXPECT_FALSE(s.yaw_rotor_acceleration[3].determined);
  std::printf("[ undetermined ] 258 before motor 3's pulse: %s: %s\n", s.effectiveness[0][3].name.c_str(),
              s.effectiveness[0][3].why_not.c_str());
}

}  // namespace
}  // namespace quadtune
