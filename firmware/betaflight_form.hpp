// The conversion from the simulator's cascade rate gains to Betaflight's CLI gains (`quadtune export
// --format betaflight`), by the source-level scaling of docs/firmware.md §3 (betaflight src/main/flight/pid.h,
// pid_init.c, pid.c, mixer.c):
//   Kp = 0.032029·P, Ki = 0.244381·I (yaw ×2.5), Kd = 0.000529·D, Kf = 0.013754·F/100, on errors in deg/s,
//   D on the (filtered) gyro; the PID sum /1000 is a fraction of the motor output range added to each
//   motor with mixer rows of magnitude 1 (quad X).
// Betaflight mixes motor COMMANDS, not thrust: with the throttle map Ω = k·Γ + p (the airframe's, or
// Γ ∈ [0, 1] spanning [Ω_min, Ω_max] when it has none) a command fraction δΓ changes a rotor's thrust by
// 2·c_T·Ω_hover·k·δΓ about hover, so one unit of PID sum/1000 is a torque G = Σ|lever_i|·2·c_T·Ω_hover·k
// and an angular acceleration A = G/J. Then P = K_p,sim/A · 1000 / (0.032029·180/π), and so on, rounded
// to Betaflight's integers (P, I, D ≤ 250, F ≤ 1000). Only the rate loop is exported, with its D-term
// low-pass (dterm_lpf1 as a static PT1, the simulator's first-order D filter).
#pragma once

#include <filesystem>

#include "firmware/parameters.hpp"
#include "core/airframe.hpp"
#include "core/cascade_controller.hpp"

namespace quadtune {

/// Betaflight's scale factors (src/main/flight/pid.h).
inline constexpr double kBetaflightPTermScale = 0.032029;
inline constexpr double kBetaflightITermScale = 0.244381;
inline constexpr double kBetaflightDTermScale = 0.000529;
inline constexpr double kBetaflightYawIScale = 2.5;
inline constexpr double kBetaflightMixerScaling = 1000.0;

struct BetaflightConversion {
  ExportPlan plan;                      ///< p_roll … f_yaw and the dterm_lpf cut-offs, rounded
  Eigen::Vector3d angular_acceleration_per_unit;  ///< A (roll, pitch, yaw) [rad/s² per unit PID sum/1000]
};

BetaflightConversion ConvertToBetaflight(const CascadeParams& gains, const Airframe& airframe);

}  // namespace quadtune
