// The firmware-form controllers (core/px4_form_controller, core/ardupilot_form_controller): allocation
// scaling against the closed forms of docs/firmware.md, the zero case, the PX4 and ArduPilot laws in
// isolation, PX4's default gains flying the x500 they were made for, and the velocity loop's thrust forms
// (core/velocity_loop: paper_eq20, px4, ardupilot) against the firmware-form controllers' own formulas.
#include <cmath>

#include <gtest/gtest.h>

#include "core/ardupilot_form_controller.hpp"
#include "core/mixer.hpp"
#include "core/px4_form_controller.hpp"
#include "core/simulator.hpp"
#include "core/velocity_loop.hpp"
#include "tests/core/paper_airframe.hpp"

namespace quadtune {
namespace {

Airframe X500() {  // configs/airframes/px4_x500.yaml, built in code
  Airframe a;
  a.name = "x500";
  a.mass_kg = 2.0;
  a.gravity_m_s2 = 9.80665;
  a.inertia_kg_m2 = Eigen::Vector3d(0.02166666666666667, 0.02166666666666667, 0.04000000000000001);
  a.thrust_coefficient_N_per_rad2_s2 = 8.54858e-06;
  a.torque_coefficient_Nm_per_rad2_s2 = 1.3677728e-07;
  a.rotor_inertia_kg_m2 = 2.649858234714004e-05;
  const double d = 0.174;
  a.rotors[0] = {.position_B_m = Eigen::Vector3d(d, -d, 0.06), .spin_direction = 1};
  a.rotors[1] = {.position_B_m = Eigen::Vector3d(-d, d, 0.06), .spin_direction = 1};
  a.rotors[2] = {.position_B_m = Eigen::Vector3d(d, d, 0.06), .spin_direction = -1};
  a.rotors[3] = {.position_B_m = Eigen::Vector3d(-d, -d, 0.06), .spin_direction = -1};
  a.motor.time_constant_s = 0.0125;
  a.motor.time_constant_fall_s = 0.025;
  a.motor.delay_s = 0.004;
  a.motor.speed_min_rad_s = 150;
  a.motor.speed_max_rad_s = 1000;
  return a;
}

TEST(Px4Allocation, SquareXScalingMatchesTheClosedForm) {
  const Airframe a = test::PaperAirframe();
  const Px4Allocation alloc(a);
  const double t_max = a.thrust_coefficient_N_per_rad2_s2 * 800.0 * 800.0;  // 20.032 N
  // docs/firmware.md §1.3: roll/pitch torque per unit = 2·d·T_max (d = 0.2 m arm); yaw = 4·c_Q·Ω_max².
  EXPECT_NEAR(alloc.torque_per_unit_Nm().x(), 2.0 * 0.2 * t_max, 1e-9);
  EXPECT_NEAR(alloc.torque_per_unit_Nm().y(), 2.0 * 0.2 * t_max, 1e-9);
  EXPECT_NEAR(alloc.torque_per_unit_Nm().z(), 4.0 * a.torque_coefficient_Nm_per_rad2_s2 * 800.0 * 800.0, 1e-12);
  EXPECT_NEAR(alloc.thrust_per_unit_N(), 4.0 * t_max, 1e-9);
  // A unit roll torque moves each motor by ±1/√2, a unit yaw torque by ±1, a unit collective sets all to 1.
  const Eigen::Vector4d roll = alloc.Mix({1, 0, 0}, 0.0), yaw = alloc.Mix({0, 0, 1}, 0.0);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(std::abs(roll[i]), 1.0 / std::sqrt(2.0), 1e-12);
    EXPECT_NEAR(std::abs(yaw[i]), 1.0, 1e-12);
    EXPECT_NEAR(alloc.Mix({0, 0, 0}, 1.0)[i], 1.0, 1e-12);
  }
}

TEST(Px4Allocation, NormalisedTorqueIsThePhysicalTorqueOverTheScale) {
  for (const Airframe& a : {test::PaperAirframe(), X500()}) {
    const Px4Allocation alloc(a);
    const Mixer mixer(a);
    const Eigen::Vector3d tau(0.03, -0.02, 0.05);
    const Eigen::Vector4d u = alloc.Mix(tau, 0.4);
    const Eigen::Vector4d thrust = u * alloc.max_rotor_thrust_N();
    const Wrench w = mixer.Forward(thrust / a.thrust_coefficient_N_per_rad2_s2);
    EXPECT_NEAR(w.thrust_N, 0.4 * alloc.thrust_per_unit_N(), 1e-9) << a.name;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(w.torque_B_Nm[i], tau[i] * alloc.torque_per_unit_Nm()[i], 1e-9) << a.name;
  }
}

TEST(ArduPilotMotors, FactorsScaledToHalf) {
  const Airframe a = test::PaperAirframe();
  const ArduPilotMotors motors(a);
  const double t_max = a.thrust_coefficient_N_per_rad2_s2 * 800.0 * 800.0;
  // ±0.5 per motor at lever d/√2: 4 · 0.5 · T_max · d/√2 = √2·d·T_max; yaw 4 · 0.5 · c_Q Ω_max².
  EXPECT_NEAR(motors.torque_per_unit_Nm().x(), std::sqrt(2.0) * 0.2 * t_max, 1e-9);
  EXPECT_NEAR(motors.torque_per_unit_Nm().z(), 2.0 * a.torque_coefficient_Nm_per_rad2_s2 * 800.0 * 800.0, 1e-12);
  const Eigen::Vector4d hover = motors.RotorSpeeds(0.25, Eigen::Vector3d::Zero());
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(hover[i], 800.0 * std::sqrt(0.25), 1e-12);
  const Eigen::Vector4d roll = motors.RotorSpeeds(0.25, {0.1, 0, 0});
  for (int i = 0; i < 4; ++i) {  // thrust_i = 0.25 ± 0.05
    EXPECT_NEAR(roll[i] * roll[i] / (800.0 * 800.0), 0.25 + 0.05 * (a.rotors[i].position_B_m.y() > 0 ? 1 : -1), 1e-12);
  }
}

TEST(SqrtController, LinearInsideTheLinearDistanceSquareRootOutside) {
  const double p = 6.0, limit = 9.6, dist = limit / (p * p);
  EXPECT_DOUBLE_EQ(SqrtController(0.5 * dist, p, limit, 0.0), 0.5 * dist * p);
  EXPECT_DOUBLE_EQ(SqrtController(2.0 * dist, p, limit, 0.0), std::sqrt(2.0 * limit * (2.0 * dist - dist / 2.0)));
  EXPECT_DOUBLE_EQ(SqrtController(-2.0 * dist, p, limit, 0.0), -std::sqrt(2.0 * limit * (1.5 * dist)));
  EXPECT_DOUBLE_EQ(SqrtController(0.3, p, 0.0, 0.0), 1.8);  // no limit: plain P
  EXPECT_DOUBLE_EQ(SqrtController(0.3, p, 0.0, 0.01), 1.8);
  EXPECT_DOUBLE_EQ(SqrtController(1e-4, 1e4, 0.0, 1e-3), 0.1);  // never overshoots the error in one step
  // Continuous at the linear distance.
  EXPECT_NEAR(SqrtController(dist * (1 + 1e-9), p, limit, 0.0), dist * p, 1e-6);
}

// AC_AttitudeControl::thrust_heading_rotation_angles: tilt error about the body axes, the heading left over.
TEST(ArduPilotAttitude, ThrustVectorThenHeadingErrors) {
  const Eigen::Vector4d level(1, 0, 0, 0);
  const Eigen::Vector4d roll(std::cos(0.15), std::sin(0.15), 0, 0);  // 0.3 rad about x
  Eigen::Vector3d e = ArduPilotAttitudeError(level, roll, 4.0);
  EXPECT_NEAR(e.x(), 0.3, 1e-12);
  EXPECT_NEAR(e.y(), 0.0, 1e-12);
  EXPECT_NEAR(e.z(), 0.0, 1e-12);
  const Eigen::Vector4d yaw(std::cos(0.05), 0, 0, std::sin(0.05));  // 0.1 rad about z
  e = ArduPilotAttitudeError(level, yaw, 4.0);
  EXPECT_NEAR(e.head<2>().norm(), 0.0, 1e-12);
  EXPECT_NEAR(e.z(), 0.1, 1e-12);
  // The heading error is limited to AC_ATTITUDE_ACCEL_Y_CONTROLLER_MAX_RADSS / ATC_ANG_YAW_P.
  EXPECT_NEAR(ArduPilotAttitudeError(level, yaw, 30.0).z(), (120.0 * M_PI / 180.0) / 30.0, 1e-12);
  // Tilted in roll, a pitch target: the tilt axis is in the body frame, both x and y.
  e = ArduPilotAttitudeError(roll, Eigen::Vector4d(std::cos(0.1), 0, std::sin(0.1), 0), 4.0);
  EXPECT_LT(e.x(), -0.25);
  EXPECT_GT(e.y(), 0.15);
}

// attitude_controller_run_quat: above 30 deg of thrust error the yaw target fades to the gyro, fully at 60.
TEST(ArduPilotAttitude, YawTargetFadesToTheGyroOnLargeThrustErrors) {
  const Eigen::Vector4d level(1, 0, 0, 0);
  const Eigen::Vector3d p(6, 6, 4), gyro(0, 0, 0.7), none = Eigen::Vector3d::Zero();
  const double yaw = 0.1;
  EXPECT_NEAR(ArduPilotAttitudeRateTarget(level, gyro, 0.2, 0.0, yaw, p, none, 1e-3).z(), 0.4, 1e-9);
  EXPECT_NEAR(ArduPilotAttitudeRateTarget(level, gyro, 1.2, 0.0, yaw, p, none, 1e-3).z(), 0.7, 1e-12);
  const double at45 = ArduPilotAttitudeRateTarget(level, gyro, 45.0 * M_PI / 180.0, 0.0, yaw, p, none, 1e-3).z();
  EXPECT_GT(at45, 0.4);
  EXPECT_LT(at45, 0.7);
  EXPECT_NEAR(ArduPilotAttitudeRateTarget(level, gyro, 0.2, 0.0, 0.0, p, none, 1e-3).x(), 6.0 * 0.2, 1e-9);
}

TEST(AcPid, UnfilteredIsAPositionalPidWithDOnTheError) {
  AcPid pid(AcPidGains{.p = 2.0, .i = 10.0, .d = 0.5, .ff = 0.3, .imax = 0.05});
  const double dt = 0.01;
  EXPECT_DOUBLE_EQ(pid.Update(1.0, 0.0, dt), 2.0 + 0.05);  // first call: no D; I = 0.1 clamped to IMAX
  EXPECT_DOUBLE_EQ(pid.FeedForward(), 0.3);
  // Error 1 → 0.5: D = 0.5 · (−0.5/dt); the integrator is clamped at IMAX = 0.05.
  EXPECT_NEAR(pid.Update(1.0, 0.5, dt), 2.0 * 0.5 + 0.05 + 0.5 * (-0.5 / dt), 1e-12);
}

TEST(AcPid, FirstOrderFiltersUseArduPilotsAlpha) {
  const double dt = 0.0025, hz = 20.0, alpha = dt / (dt + 1.0 / (2.0 * M_PI * hz));
  AcPid pid(AcPidGains{.p = 1.0, .error_filter_hz = hz});
  EXPECT_DOUBLE_EQ(pid.Update(0.0, 0.0, dt), 0.0);
  EXPECT_NEAR(pid.Update(1.0, 0.0, dt), alpha, 1e-15);
}

TEST(Px4FormController, ZeroErrorInHoverCommandsHover) {
  const Airframe a = test::PaperAirframe();
  Px4Parameters p;
  p.hover_thrust = a.mass_kg * a.gravity_m_s2 / Px4Allocation(a).thrust_per_unit_N();
  Px4FormController c(a, p, LoopRates{});
  PlantState s;
  s.rotor_speed_rad_s.setConstant(a.HoverSpeed());
  for (int k = 0; k < 5; ++k) {
    const Eigen::Vector4d cmd = c.Update(s, Setpoint{});
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(cmd[i], a.HoverSpeed(), 1e-9);
  }
}

TEST(ArduPilotFormController, ZeroErrorInHoverCommandsHover) {
  const Airframe a = test::PaperAirframe();
  ArduPilotParameters p;
  p.hover_throttle = a.mass_kg * a.gravity_m_s2 / ArduPilotMotors(a).thrust_per_unit_N();
  ArduPilotFormController c(a, p, LoopRates{});
  PlantState s;
  for (int k = 0; k < 5; ++k) {
    const Eigen::Vector4d cmd = c.Update(s, Setpoint{});
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(cmd[i], a.HoverSpeed(), 1e-9);
  }
}

TEST(Px4FormController, RateIntegratorGainFallsWithLargeErrors) {
  // Held off the ground with a constant rate error e: the roll integrator grows by
  // max(0, 1 − (e/400°/s)²)·K·I·e·dt per step (PX4 RateControl::updateIntegral).
  const Airframe a = test::PaperAirframe();
  Px4Parameters p;
  p.attitude_p_1_s.setZero();  // rate setpoint 0; the measured rate is the (negative) error
  p.roll_rate = {.p = 0.0, .i = 0.2, .d = 0.0, .ff = 0.0, .k = 1.0, .integrator_limit = 10.0};
  p.hover_thrust = 0.25;
  const Px4Allocation alloc(a);
  for (double e : {1.0, 5.0, 7.0}) {
    Px4FormController c(a, p, LoopRates{});
    PlantState s;
    s.rate_B_rad_s = {-e, 0.0, 0.0};
    for (int k = 0; k < 101; ++k) c.Update(s, Setpoint{});
    const double torque = c.telemetry().angular_acceleration_sp_B_rad_s2.x() * a.inertia_kg_m2.x() /
                          alloc.torque_per_unit_Nm().x();
    const double factor = std::max(0.0, 1.0 - std::pow(e / (400.0 * M_PI / 180.0), 2));
    EXPECT_NEAR(torque, 100 * factor * 0.2 * e * 1e-3, 1e-9) << e;
  }
}

// PX4's default rate gains (0.15/0.2/0.003, yaw 0.2/0.1) and position gains fly the x500 they were made
// for, with its 12.5/25 ms motors and 4 ms delay, at Pixhawk loop rates.
TEST(Px4FormController, Px4DefaultsFlyTheX500) {
  const Airframe a = X500();
  Px4Parameters p;
  p.hover_thrust = a.mass_kg * a.gravity_m_s2 / Px4Allocation(a).thrust_per_unit_N();
  Px4FormController c(a, p, LoopRates{.position_hz = 50, .attitude_hz = 250, .rate_hz = 500});
  Plant plant(a, 1e-3);
  plant.ResetToHover(Eigen::Vector3d::Zero());
  SimulationOptions o;
  o.duration_s = 10.0;
  Setpoint sp;
  sp.position_W_m = {1, 1, 1};
  Eigen::Vector3d last = Eigen::Vector3d::Zero();
  const SimulationResult r = Simulate(plant, c, [&](double) { return sp; }, o,
                                      [&](const Sample& s) { last = s.state.position_W_m; });
  ASSERT_FALSE(r.diverged()) << ToString(r.status);
  EXPECT_LT((last - sp.position_W_m).norm(), 0.05);
}

TEST(Px4FormController, DecouplingTiltsByTheHorizontalAccelerationOnly) {
  const Eigen::Vector4d q = AttitudeFromBodyZ(Eigen::Vector3d(0.2, 0.0, 1.0).normalized(), 0.0);
  const Eigen::Matrix3d R = RotationFromQuaternion(q);
  EXPECT_NEAR(R(0, 2), 0.2 / std::sqrt(1.04), 1e-12);  // body z tilted towards +x (pitch nose down)
  EXPECT_NEAR(R(1, 0), 0.0, 1e-12);                    // heading kept: body x in the x-z plane
  EXPECT_GT(R(0, 0), 0.0);
}

// ---- the velocity loop's thrust forms ----

EulerAngles Level(double yaw_rad = 0.0) {
  EulerAngles e;
  e.yaw_rad = yaw_rad;
  e.sin_yaw = std::sin(yaw_rad);
  e.cos_yaw = std::cos(yaw_rad);
  return e;
}

EulerAngles Tilted(double roll_rad, double pitch_rad) {
  EulerAngles e = Level();
  e.roll_rad = roll_rad;
  e.pitch_rad = pitch_rad;
  e.sin_roll = std::sin(roll_rad);
  e.cos_roll = std::cos(roll_rad);
  e.sin_pitch = std::sin(pitch_rad);
  e.cos_pitch = std::cos(pitch_rad);
  return e;
}

TEST(ThrustForm, NamesRoundTripAndOthersAreRefused) {
  for (ThrustForm f : {ThrustForm::kPaperEq20, ThrustForm::kPx4, ThrustForm::kArduPilot}) {
    EXPECT_EQ(ThrustFormFromName(ThrustFormName(f)), f);
  }
  EXPECT_FALSE(ThrustFormFromName("PX4").has_value());
  EXPECT_FALSE(ThrustFormFromName("").has_value());
  EXPECT_EQ(VelocityLoopParams{}.thrust_form, ThrustForm::kPaperEq20);
}

TEST(ThrustForm, AllFormsHoverAlike) {
  const Airframe a = test::PaperAirframe();
  for (ThrustForm f : {ThrustForm::kPaperEq20, ThrustForm::kPx4, ThrustForm::kArduPilot}) {
    const ThrustAndTilt t = ThrustAndTiltInForm(f, Eigen::Vector3d::Zero(), Level(0.7), a, 0.6);
    EXPECT_NEAR(t.thrust_N, a.mass_kg * a.gravity_m_s2, 1e-12) << ThrustFormName(f);
    EXPECT_NEAR(t.roll_sp_rad, 0.0, 1e-15);
    EXPECT_NEAR(t.pitch_sp_rad, 0.0, 1e-15);
  }
}

TEST(ThrustForm, PaperEq20IsControlCommonsExtraction) {
  const Airframe a = test::PaperAirframe();
  const Eigen::Vector3d u(1.5, -0.8, 2.0);
  const ThrustAndTilt expected = ThrustAndTiltFromAcceleration(u, Tilted(0.1, -0.05), a, 0.6);
  const ThrustAndTilt t = ThrustAndTiltInForm(ThrustForm::kPaperEq20, u, Tilted(0.1, -0.05), a, 0.6);
  EXPECT_EQ(t.thrust_N, expected.thrust_N);
  EXPECT_EQ(t.roll_sp_rad, expected.roll_sp_rad);
  EXPECT_EQ(t.pitch_sp_rad, expected.pitch_sp_rad);
}

// PX4 projects the collective on the DESIRED tilt: m·|(u_x, u_y, g + u_z)| whatever the measured
// attitude; the tilt direction is paper_eq20's; the limit is on the total tilt.
TEST(ThrustForm, Px4ProjectsOnTheDesiredTilt) {
  const Airframe a = test::PaperAirframe();
  const double g = a.gravity_m_s2;
  const Eigen::Vector3d u(2.0, 1.0, 3.0);
  const ThrustAndTilt paper = ThrustAndTiltInForm(ThrustForm::kPaperEq20, u, Level(), a, 0.6);
  for (const EulerAngles& measured : {Level(), Tilted(0.1, 0.2)}) {
    const ThrustAndTilt t = ThrustAndTiltInForm(ThrustForm::kPx4, u, measured, a, 0.6);
    EXPECT_NEAR(t.thrust_N, a.mass_kg * Eigen::Vector3d(u.x(), u.y(), g + u.z()).norm(), 1e-9);
    EXPECT_NEAR(t.roll_sp_rad, paper.roll_sp_rad, 1e-12);
    EXPECT_NEAR(t.pitch_sp_rad, paper.pitch_sp_rad, 1e-12);
  }
  // The same setpoint as PX4's bodyzToAttitude at a yaw.
  const double yaw = 0.8;
  const ThrustAndTilt t = ThrustAndTiltInForm(ThrustForm::kPx4, u, Level(yaw), a, 0.6);
  const Eigen::Vector3d body_z = Eigen::Vector3d(u.x(), u.y(), g + u.z()).normalized();
  const EulerAngles px4 = EulerFromQuaternion(AttitudeFromBodyZ(body_z, yaw));
  EXPECT_NEAR(t.roll_sp_rad, px4.roll_rad, 1e-12);
  EXPECT_NEAR(t.pitch_sp_rad, px4.pitch_rad, 1e-12);
  // Total tilt limited to 0.3 rad (each angle alone would pass), vertical thrust kept.
  const Eigen::Vector3d steep(4.0, 4.0, 0.0);
  const ThrustAndTilt limited = ThrustAndTiltInForm(ThrustForm::kPx4, steep, Level(), a, 0.3);
  EXPECT_NEAR(std::cos(limited.roll_sp_rad) * std::cos(limited.pitch_sp_rad), std::cos(0.3), 1e-12);
  EXPECT_NEAR(limited.thrust_N * std::cos(0.3), a.mass_kg * g, 1e-9);
}

// ArduPilot's lean angles leave the vertical acceleration out (AC_PosControl::accel_to_lean_angles);
// its thrust is boosted by the MEASURED tilt, as paper_eq20's.
TEST(ThrustForm, ArduPilotLeansByAOverGAndBoostsByTheMeasuredTilt) {
  const Airframe a = test::PaperAirframe();
  const double g = a.gravity_m_s2;
  for (double u_z : {-2.0, 0.0, 3.0}) {
    const Eigen::Vector3d u(1.0, -0.5, u_z);
    const ThrustAndTilt t = ThrustAndTiltInForm(ThrustForm::kArduPilot, u, Tilted(0.1, 0.2), a, 0.6);
    EXPECT_NEAR(t.pitch_sp_rad, std::atan(1.0 / g), 1e-12);
    EXPECT_NEAR(t.roll_sp_rad, std::atan(0.5 * std::cos(t.pitch_sp_rad) / g), 1e-12);
    EXPECT_NEAR(t.thrust_N, ThrustAndTiltFromAcceleration(u, Tilted(0.1, 0.2), a, 0.6).thrust_N, 1e-9);
  }
  // The horizontal acceleration is limited to g tan(limit): the lean angle, not roll and pitch each.
  const ThrustAndTilt limited = ThrustAndTiltInForm(ThrustForm::kArduPilot, {30.0, 0.0, 0.0}, Level(), a, 0.5);
  EXPECT_NEAR(limited.pitch_sp_rad, 0.5, 1e-12);
}

TEST(ThrustForm, TheVelocityLoopUsesItsForm) {
  const Airframe a = test::PaperAirframe();
  VelocityLoopParams p;
  p.thrust_form = ThrustForm::kPx4;
  VelocityLoop loop(p, 1e-3);
  const Eigen::Vector3d v_sp(0.5, 0.0, 0.5);
  const ThrustAndTilt t = loop.Update(v_sp, Eigen::Vector3d::Zero(), Tilted(0.0, 0.3), a, Eigen::Vector3d::Zero());
  const ThrustAndTilt expected =
      ThrustAndTiltInForm(ThrustForm::kPx4, loop.acceleration_sp_W_m_s2(), Tilted(0.0, 0.3), a, p.tilt_limit_rad);
  EXPECT_EQ(t.thrust_N, expected.thrust_N);
  EXPECT_NE(t.thrust_N, ThrustAndTiltFromAcceleration(loop.acceleration_sp_W_m_s2(), Tilted(0.0, 0.3), a,
                                                      p.tilt_limit_rad).thrust_N);
}

// thrust_form ardupilot runs PSC_ACCZ (AC_PosControl::update_z_controller) on the measured vertical
// acceleration: on the first update nothing has accelerated yet, so P (= hover) and one step of I (2 hover)
// act on the whole target on top of the feed-forward m (g + u_z).
TEST(ThrustForm, ArduPilotRunsTheVerticalAccelerationLoop) {
  const Airframe a = test::PaperAirframe();
  VelocityLoopParams p;
  p.thrust_form = ThrustForm::kArduPilot;
  const double dt = 1e-3;
  VelocityLoop loop(p, dt);
  const ThrustAndTilt t = loop.Update({0.0, 0.0, 0.5}, Eigen::Vector3d::Zero(), Level(), a, Eigen::Vector3d::Zero());
  const double u = loop.acceleration_sp_W_m_s2().z(), g = a.gravity_m_s2, m = a.mass_kg;
  EXPECT_NEAR(u, p.z.kp * 0.5 + p.z.ki * 0.5 * dt, 1e-12);
  EXPECT_NEAR(t.thrust_N, m * (g + u) + m * g * u * (0.1 + 0.2 * dt), 1e-9);
  // Once the measured acceleration is the target, only the integrator's memory is left.
  const double v_z = u * dt;
  const ThrustAndTilt next = loop.Update({0.0, 0.0, 0.5}, {0.0, 0.0, v_z}, Level(), a, Eigen::Vector3d::Zero());
  EXPECT_LT(next.thrust_N, t.thrust_N);
}

// thrust_form ardupilot's velocity PIDs are AC_PIDs: D on the (filtered) error, so a velocity setpoint step
// kicks it, where the Pid of the other forms differentiates the measured velocity only.
TEST(ThrustForm, ArduPilotVelocityDerivativeActsOnTheError) {
  const Airframe a = test::PaperAirframe();
  VelocityLoopParams p;
  p.x = {.kp = 0.0, .ki = 0.0, .kd = 0.5};
  const double dt = 1e-3, alpha = dt * p.limits.derivative_cutoff_rad_s / (1.0 + dt * p.limits.derivative_cutoff_rad_s);
  for (ThrustForm form : {ThrustForm::kArduPilot, ThrustForm::kPaperEq20}) {
    p.thrust_form = form;
    VelocityLoop loop(p, dt);
    loop.Update(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Level(), a, Eigen::Vector3d::Zero());
    loop.Update({0.2, 0.0, 0.0}, Eigen::Vector3d::Zero(), Level(), a, Eigen::Vector3d::Zero());
    const double expected = form == ThrustForm::kArduPilot ? 0.5 * alpha * 0.2 / dt : 0.0;
    EXPECT_NEAR(loop.acceleration_sp_W_m_s2().x(), expected, 1e-9) << ThrustFormName(form);
  }
}

// PX4's ControlAllocationSequentialDesaturation (MC_AIRMODE 0): at full collective a roll torque is kept
// by lowering the thrust; at low collective the thrust is never raised, roll is reduced instead.
TEST(Px4Allocation, DesaturatesByLoweringThrustThenRollPitch) {
  const Airframe a = test::PaperAirframe();
  const Px4Allocation alloc(a);
  const Eigen::Vector3d roll(0.2, 0.0, 0.0);
  const Eigen::Vector4d unclipped = alloc.Mix(roll, 1.0);
  const Eigen::Vector4d high = alloc.Allocate(roll, 1.0);
  EXPECT_LE(high.maxCoeff(), 1.0);
  EXPECT_LT(high.sum(), unclipped.sum());                                   // thrust lowered
  EXPECT_NEAR((high - unclipped).maxCoeff(), (high - unclipped).minCoeff(), 1e-12);  // by the collective only
  const Eigen::Vector4d low = alloc.Allocate(roll, 0.05);
  EXPECT_GE(low.minCoeff(), 0.0);
  EXPECT_LE(low.sum(), alloc.Mix(Eigen::Vector3d::Zero(), 0.05).sum() + 1e-12);  // never raised
  EXPECT_GT(low.maxCoeff() - low.minCoeff(), 0.0);                              // some roll kept
  const Eigen::Vector4d fits = alloc.Allocate(Eigen::Vector3d(0.05, -0.03, 0.02), 0.5);
  EXPECT_LT((fits - alloc.Mix(Eigen::Vector3d(0.05, -0.03, 0.02), 0.5)).norm(), 1e-12);  // untouched inside
}

// thrust_form px4 at more than full thrust: PX4's vertical priority keeps MPC_THR_XY_MARG (0.3 of the
// full collective) for the horizontal instead of the tilt limit at the clamped thrust.
TEST(ThrustForm, Px4GivesTheVerticalPriorityWithAHorizontalMargin) {
  const Airframe a = test::PaperAirframe();
  const double full = 4.0 * a.thrust_coefficient_N_per_rad2_s2 * a.motor.speed_max_rad_s * a.motor.speed_max_rad_s;
  const Eigen::Vector3d u(30.0, 0.0, 60.0);  // far beyond full thrust, 26 deg from vertical
  const ThrustAndTilt t = ThrustAndTiltInForm(ThrustForm::kPx4, u, Level(), a, 0.6);
  EXPECT_NEAR(t.thrust_N, full, 1e-9 * full);
  EXPECT_NEAR(std::sin(t.pitch_sp_rad), 0.3, 1e-9);  // horizontal share = the margin
}

}  // namespace
}  // namespace quadtune
