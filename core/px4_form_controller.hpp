// A simulator controller that computes PX4's own multicopter control laws from PX4 parameters, for
// checking that exported parameter files mean on the vehicle what the gains meant in the simulator
// (`quadtune export --format px4`, docs/firmware.md §1.3–§1.5). Sources, PX4/PX4-Autopilot:
//   src/lib/rate_control/rate_control.cpp      τ = K·P·e + I − K·D·ω̇ + FF·ω_sp (normalised torque),
//                                              I += φ(e)·K·I·e·dt, |I| ≤ INT_LIM, φ = max(0, 1 − (e/400°/s)²)
//   mc_att_control/AttitudeControl.cpp         quaternion P with MC_YAW_WEIGHT, rate limits MC_*RATE_MAX
//   mc_pos_control/PositionControl.cpp         pos P → vel PID (D on measured v̇) → acceleration → body z
//                                              and collective via MPC_THR_HOVER; MPC_ACC_DECOUPLE
//   control_allocator/ControlAllocationPseudoInverse.cpp   normalised pseudo-inverse of the rotor geometry
// Frames: the simulator's ENU world and FLU body (PX4 runs in NED/FRD; every gain is a ratio of two
// quantities that change sign together, so the numbers are the same). Simplifications, all inactive in
// an unsaturated flight: no allocator desaturation or saturation-flag anti-windup of the rate integrator,
// no velocity or acceleration limits beyond MPC_XY_VEL_MAX / MPC_Z_VEL_MAX_*, no setpoint smoothing
// (a position setpoint reaches PositionControl directly, as in Offboard mode).
#pragma once

#include <array>

#include <Eigen/Core>

#include "core/airframe.hpp"
#include "core/control_common.hpp"
#include "core/controller_params.hpp"
#include "core/low_pass.hpp"

namespace quadtune {

/// One axis of mc_rate_control (normalised torque per rad/s etc.).
struct Px4RateAxis {
  double p = 0.15;                 ///< MC_*RATE_P [1/(rad/s)]
  double i = 0.2;                  ///< MC_*RATE_I [1/rad]
  double d = 0.003;                ///< MC_*RATE_D [1/(rad/s²)]
  double ff = 0.0;                 ///< MC_*RATE_FF [1/(rad/s)]
  double k = 1.0;                  ///< MC_*RATE_K (scales P, I, D, not FF nor the limit)
  double integrator_limit = 0.3;   ///< MC_RR/PR/YR_INT_LIM [normalised torque]
};

/// PX4's rate law (mc_rate_control RateControl::update and updateIntegral) for the three body axes, with
/// D on the measured angular acceleration through IMU_DGYRO_CUTOFF's 2nd-order Butterworth
/// (math::LowPassFilter2p): τ = K·(P e + I − D ω̇) + FF ω_sp, I += φ(e)·K·I·e·dt with
/// φ = max(0, 1 − (e / 400 deg/s)²), |I| ≤ INT_LIM. The units are the gains' (normalised torque in PX4;
/// rad/s² in the cascade's velocity_pid.thrust_form px4, whose rate loop is this law).
class Px4RateLaw {
 public:
  Px4RateLaw() = default;
  Px4RateLaw(const std::array<Px4RateAxis, 3>& axes, double rate_hz, double accel_cutoff_hz);
  void Reset();
  Eigen::Vector3d Update(const Eigen::Vector3d& rate_sp, const Eigen::Vector3d& rate);

 private:
  std::array<Px4RateAxis, 3> axes_{};
  double dt_s_ = 0.0, rate_hz_ = 0.0, accel_cutoff_hz_ = 0.0;
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d previous_rate_ = Eigen::Vector3d::Zero();
  bool first_ = true;
  LowPass2 accel_filter_[3];
};

/// The PX4 parameters the form controller reads, in SI units; defaults are PX4's (current main).
struct Px4Parameters {
  Px4RateAxis roll_rate{};
  Px4RateAxis pitch_rate{};
  Px4RateAxis yaw_rate{.p = 0.2, .i = 0.1, .d = 0.0};
  double yaw_torque_cutoff_hz = 2.0;        ///< MC_YAW_TQ_CUTOFF (0 = off)
  double angular_accel_cutoff_hz = 20.0;    ///< IMU_DGYRO_CUTOFF, 2nd-order Butterworth (0 = off)
  Eigen::Vector3d attitude_p_1_s{4.0, 4.0, 2.8};  ///< MC_ROLL_P, MC_PITCH_P, MC_YAW_P
  double yaw_weight = 0.4;                  ///< MC_YAW_WEIGHT
  Eigen::Vector3d rate_max_rad_s{220.0 * M_PI / 180.0, 220.0 * M_PI / 180.0, 200.0 * M_PI / 180.0};
  double xy_p_1_s = 0.95;                   ///< MPC_XY_P
  double z_p_1_s = 1.0;                     ///< MPC_Z_P
  double xy_vel_p = 1.8, xy_vel_i = 0.4, xy_vel_d = 0.2;  ///< MPC_XY_VEL_{P,I,D}_ACC
  double z_vel_p = 4.0, z_vel_i = 2.0, z_vel_d = 0.0;     ///< MPC_Z_VEL_{P,I,D}_ACC
  double velocity_derivative_cutoff_hz = 5.0;  ///< MPC_VELD_LP (first order, 0 = off)
  double hover_thrust = 0.5;                ///< MPC_THR_HOVER [normalised collective]
  bool decouple_acceleration = true;        ///< MPC_ACC_DECOUPLE
  double tilt_max_rad = 45.0 * M_PI / 180.0;  ///< MPC_TILTMAX_AIR
  double thrust_min = 0.12, thrust_max = 1.0, thrust_xy_margin = 0.3;  ///< MPC_THR_MIN/MAX/XY_MARG
  double xy_vel_max_m_s = 12.0, z_vel_max_up_m_s = 3.0, z_vel_max_down_m_s = 1.5;
};

/// PX4's control allocation for a multirotor with the airframe's rotor geometry: the pseudo-inverse of
/// the effectiveness matrix, its roll/pitch columns divided by sqrt(max(|c0|², |c1|²)/(N/2)), the yaw
/// column by its largest element (in FRD), the thrust column by its mean magnitude. Motor commands are
/// normalised thrusts u_i ∈ [0, 1] with thrust_i = T_max·u_i, T_max = c_T·Ω_max² (THR_MDL_FAC set for the
/// real thrust curve).
class Px4Allocation {
 public:
  explicit Px4Allocation(const Airframe& airframe);
  /// Physical torque [N·m] per unit of normalised torque on each body axis (roll, pitch, yaw).
  [[nodiscard]] const Eigen::Vector3d& torque_per_unit_Nm() const { return torque_per_unit_; }
  /// Physical collective thrust [N] per unit of normalised collective.
  [[nodiscard]] double thrust_per_unit_N() const { return thrust_per_unit_; }
  [[nodiscard]] double max_rotor_thrust_N() const { return max_rotor_thrust_; }
  /// Normalised motor thrusts (unclipped) for a normalised torque (FLU) and collective.
  [[nodiscard]] Eigen::Vector4d Mix(const Eigen::Vector3d& torque_norm, double collective) const;
  /// Normalised motor thrusts in [0, 1] as PX4's default multirotor allocator makes them
  /// (ControlAllocationSequentialDesaturation, MC_AIRMODE = 0): thrust lowered (never raised) and then
  /// roll and pitch reduced to fit, yaw added last (desaturated with 15 % headroom), then clipped.
  [[nodiscard]] Eigen::Vector4d Allocate(const Eigen::Vector3d& torque_norm, double collective) const;
  /// Rotor speed commands for clipped normalised thrusts.
  [[nodiscard]] Eigen::Vector4d RotorSpeeds(const Eigen::Vector4d& motor_thrust_norm) const;

 private:
  Eigen::Matrix4d mix_;  // columns: roll, pitch, yaw, thrust (normalised)
  Eigen::Vector3d torque_per_unit_;
  double thrust_per_unit_ = 0.0;
  double max_rotor_thrust_ = 0.0;
  double speed_max_ = 0.0;
};

class Px4FormController {
 public:
  static constexpr const char* kFamily = "px4";

  /// `airframe` must outlive this. Throws std::invalid_argument for bad loop-rate ratios.
  Px4FormController(const Airframe& airframe, const Px4Parameters& params, const LoopRates& loop_rates_hz);

  Eigen::Vector4d Update(const PlantState& state, const Setpoint& setpoint, const LoopInjection& injection = {});
  void Reset();

  [[nodiscard]] double update_rate_hz() const { return rates_.rate_hz; }
  [[nodiscard]] const ControllerTelemetry& telemetry() const { return telemetry_; }
  [[nodiscard]] const Px4Allocation& allocation() const { return allocation_; }

  /// Diagnostic, not PX4: divide the vertical thrust by the MEASURED tilt cosine (as the simulator's
  /// corrected Eq. 20 u1 = m (g + u_z) / (cos φ cos θ) does) instead of PX4's desired-tilt cosine, to
  /// measure what PX4's projection changes.
  void set_measured_tilt_thrust(bool on) { measured_tilt_thrust_ = on; }

 private:
  void PositionControl(const PlantState& state, const Setpoint& setpoint, const Eigen::Vector3d& injection);
  void AttitudeControl(const PlantState& state, const LoopInjection& injection);
  Eigen::Vector3d RateControl(const PlantState& state);

  const Airframe& airframe_;
  Px4Parameters p_;
  LoopRates rates_;
  CascadeSchedule schedule_;
  Px4Allocation allocation_;
  // Position-loop memory.
  Eigen::Vector3d velocity_integral_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_derivative_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d previous_velocity_ = Eigen::Vector3d::Zero();
  bool first_position_ = true;
  Eigen::Vector4d attitude_sp_ = Eigen::Vector4d(1, 0, 0, 0);  // q_WB setpoint
  double collective_ = 0.0;
  // Rate-loop memory.
  Eigen::Vector3d rate_sp_ = Eigen::Vector3d::Zero();
  Px4RateLaw rate_law_;
  double yaw_torque_filtered_ = 0.0;
  bool measured_tilt_thrust_ = false;
  long tick_ = 0;
  ControllerTelemetry telemetry_{};
};

/// Hamilton product and helpers on (w, x, y, z) quaternions, shared by the firmware-form controllers.
Eigen::Vector4d QuatMultiply(const Eigen::Vector4d& a, const Eigen::Vector4d& b);
Eigen::Vector4d QuatConjugate(const Eigen::Vector4d& q);
/// PX4 AttitudeControl::update (mc_att_control/AttitudeControl/AttitudeControl.cpp, docs/firmware.md §1.4): the
/// body-rate setpoint for attitude q_WB and setpoint (quaternion P on the reduced tilt-first error, yaw
/// weighted by MC_YAW_WEIGHT, MC_YAW_P divided by it, limited to MC_*RATE_MAX). Also used by the
/// simulator's cascade in velocity_pid.thrust_form px4.
Eigen::Vector3d Px4AttitudeRateSetpoint(const Eigen::Vector4d& q_WB, const Eigen::Vector4d& attitude_sp_WB,
                                        const Eigen::Vector3d& attitude_p_1_s, double yaw_weight,
                                        const Eigen::Vector3d& rate_max_rad_s);
/// The attitude with body z along `body_z_W` (unit) and heading `yaw_rad` (PX4 ControlMath::bodyzToAttitude).
Eigen::Vector4d AttitudeFromBodyZ(const Eigen::Vector3d& body_z_W, double yaw_rad);
/// The attitude of ZYX Euler angles (roll, pitch, yaw) [rad] as PX4 builds an attitude setpoint:
/// AttitudeFromBodyZ of that attitude's body z at that yaw, the same rotation for |roll| < 90°.
Eigen::Vector4d AttitudeFromEuler(const Eigen::Vector3d& roll_pitch_yaw_rad);

}  // namespace quadtune
