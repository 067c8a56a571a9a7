// Airframe: the immutable physical model of one quadrotor (docs/model.md §1.2–§1.4).
// Frames: world W is ENU (z up), body B is FLU (x nose, y left, z up).
#pragma once

#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>

namespace quadtune {

/// One rotor: where it sits and which way it spins.
struct Rotor {
  Eigen::Vector3d position_B_m = Eigen::Vector3d::Zero();  ///< hub position in FLU body axes [m]
  /// +1: rotor angular velocity along +z_B (counter-clockwise seen from above);
  /// -1: along -z_B (clockwise seen from above). A CW rotor exerts +c_Q·Ω² on the body about +z_B.
  int spin_direction = 1;
};

/// A 95 % confidence interval [lo, hi], e.g. from `quadtune identify`.
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
};

/// First-order motor/ESC model with pure delay (paper Eq. 2, corrected: e^(−τs)/(T_m s + 1)).
struct MotorModel {
  double time_constant_s = 0.0;       ///< T_m for rising speed [s]; 0 = ideal motor (Ω = Ω_cmd)
  double time_constant_fall_s = 0.0;  ///< T_m for falling speed [s]; 0 = same as time_constant_s
  double delay_s = 0.0;               ///< pure delay τ [s], any value ≥ 0 (not tied to the step)
  double speed_min_rad_s = 0.0;       ///< Ω_min [rad/s]
  double speed_max_rad_s = 800.0;     ///< Ω_max [rad/s]
  /// Throttle map Ω = k·Γ + p of paper Eq. 3 (Γ in [0, 1]); used by throttle-commanded airframes
  /// and log replays. k = 0 means "no throttle map".
  double throttle_slope_rad_s = 0.0;   ///< k [rad/s per unit throttle]
  double throttle_offset_rad_s = 0.0;  ///< p [rad/s]
  /// Identified 95 % intervals (optional); robustness spreads can draw T_m and τ from them.
  std::optional<Interval> time_constant_ci95_s;
  std::optional<Interval> delay_ci95_s;

  [[nodiscard]] bool HasThrottleMap() const { return throttle_slope_rad_s != 0.0; }
  [[nodiscard]] double SpeedFromThrottle(double throttle) const {
    return throttle_slope_rad_s * throttle + throttle_offset_rad_s;
  }
  [[nodiscard]] double ThrottleFromSpeed(double speed_rad_s) const {
    return (speed_rad_s - throttle_offset_rad_s) / throttle_slope_rad_s;
  }
  [[nodiscard]] double FallTimeConstant() const {
    return time_constant_fall_s > 0.0 ? time_constant_fall_s : time_constant_s;
  }
};

/// Aerodynamic drag on the air-relative velocity v_air = v − v_wind (docs/environment.md §5.3, docs/model.md §1.5):
///   rotor (linear) drag   F_B = −m·diag(d_xy, d_xy, d_z)·R_BW·v_air · ΣΩ/(4 Ω_hover)
///   body (quadratic) drag F_W = −k_q·|v_air|·v_air, acting at `centre_offset_m` above the CG on z_B.
/// All zero (the default and the paper's model) means no drag.
struct AeroModel {
  double linear_drag_xy_1_s = 0.0;           ///< d_xy, lumped per unit mass at hover speed [1/s]
  double linear_drag_z_1_s = 0.0;            ///< d_z [1/s]
  double quadratic_drag_N_per_m2_s2 = 0.0;   ///< k_q = ½ρ·C_d·A [N/(m/s)²] (RflySim C_d = 0.055)
  double centre_offset_m = 0.0;              ///< aerodynamic centre on +z_B [m] (RflySim 0.12)
  [[nodiscard]] bool HasDrag() const {
    return linear_drag_xy_1_s != 0.0 || linear_drag_z_1_s != 0.0 || quadratic_drag_N_per_m2_s2 != 0.0;
  }
};

struct Airframe {
  std::string name = "unnamed";
  double mass_kg = 1.0;
  double gravity_m_s2 = 9.80;
  Eigen::Vector3d inertia_kg_m2 = Eigen::Vector3d::Ones();  ///< principal inertia (Jx, Jy, Jz) [kg·m²]
  double thrust_coefficient_N_per_rad2_s2 = 1e-5;           ///< c_T: f_i = c_T·Ω_i² [N/(rad/s)²]
  double torque_coefficient_Nm_per_rad2_s2 = 1e-7;          ///< c_Q: |τ_i| = c_Q·Ω_i² [N·m/(rad/s)²]
  double rotor_inertia_kg_m2 = 0.0;                         ///< J_r of one rotor (gyroscopic term) [kg·m²]
  std::array<Rotor, 4> rotors{};
  MotorModel motor{};
  AeroModel aero{};
  /// Identified 95 % intervals (optional, `quadtune identify --vehicle`); robustness spreads can draw
  /// the inertia, c_T and c_Q from them.
  std::optional<std::array<Interval, 3>> inertia_ci95_kg_m2;       ///< Jx, Jy, Jz [kg·m²]
  std::optional<Interval> thrust_coefficient_ci95_N_per_rad2_s2;   ///< c_T [N/(rad/s)²]
  std::optional<Interval> torque_coefficient_ci95_Nm_per_rad2_s2;  ///< c_Q [N·m/(rad/s)²]

  /// Throws std::invalid_argument naming the field, what was expected and what was found.
  void Validate() const;

  /// Rotor speed at which the four equal rotors hold the weight: sqrt(m g / (4 c_T)) [rad/s].
  [[nodiscard]] double HoverSpeed() const;
  /// The largest collective thrust 4·c_T·Ω_max² [N] (all rotors at full speed), in that operation order
  /// (the scalar, lane and exported C forms give the same bits).
  [[nodiscard]] double MaxTotalThrust_N() const {
    return 4.0 * thrust_coefficient_N_per_rad2_s2 * motor.speed_max_rad_s * motor.speed_max_rad_s;
  }
};

/// The paper's square X (docs/model.md §1.4): M1 rear-right CW, M2 front-left CW, M3 rear-left CCW,
/// M4 front-right CCW, each at distance `arm_length_m` from the centre on the diagonals.
std::array<Rotor, 4> SquareXRotors(double arm_length_m);

}  // namespace quadtune
