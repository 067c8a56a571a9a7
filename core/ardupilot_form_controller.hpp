// A simulator controller that computes ArduPilot Copter's own control laws from ArduPilot parameters
// (`quadtune export --format ardupilot`, docs/firmware.md §2). Sources, ArduPilot/ardupilot libraries/:
//   AC_PID/AC_PID.cpp            out = P·e_f + I + D·ė_f, FF·target added by the caller; target, error and
//                                derivative first-order filters FLTT / FLTE / FLTD; D on the filtered ERROR
//   AC_AttitudeControl           attitude error split into thrust vector and heading, angle P through
//                                sqrt_controller (ATC_ACCEL_*_MAX / 2), rate PIDs per body axis, angle boost
//                                1/cos(tilt); ATC_RATE_FF_ENAB = 0 (no input shaping)
//   AC_PosControl                pos P → vel PID → acceleration target; lean angles atan(a/g) (vertical
//                                acceleration NOT included: decoupled); vertical accel PID on the measured
//                                acceleration → throttle (×0.001) + MOT_THST_HOVER, plus PSC_ACCZ_FF·target
//   AP_Motors/AP_MotorsMatrix    roll/pitch/yaw factors scaled to ±0.5, thrust_i = throttle + Σ factor·input
// Frames: the simulator's ENU/FLU (ArduPilot runs NED/FRD; the gains are the same numbers). Not modelled:
// kinematic shaping of position targets (PSC_JERK_*, WPNAV), the sqrt_controller of the position P (linear
// below accel/P², 2.5 m at the defaults), notch filters, SMAX, the ATC_THR_MIX slew and motor-loss handling.
// The motors desaturate as AP_MotorsMatrix::output_armed_stabilizing (ArduPilotMotors::Mix).
#pragma once

#include <Eigen/Core>

#include "core/airframe.hpp"
#include "core/control_common.hpp"
#include "core/controller_params.hpp"

namespace quadtune {

/// One AC_PID's parameters (in the units of its input and output).
struct AcPidGains {
  double p = 0.0, i = 0.0, d = 0.0, ff = 0.0;
  double imax = 0.0;  ///< |integrator| ≤ imax (output units)
  double target_filter_hz = 0.0, error_filter_hz = 0.0, derivative_filter_hz = 0.0;  ///< FLTT, FLTE, FLTD (0 = off)
};

/// AC_PID (scalar) as in libraries/AC_PID/AC_PID.cpp.
class AcPid {
 public:
  AcPid() = default;
  explicit AcPid(const AcPidGains& gains) : g_(gains) {}
  /// P + I + D of the filtered error (the integrator updated first, as AC_PID does).
  /// `limit` (the motors' limit flag of this axis): as AC_PID::update_i, the integrator then only moves
  /// towards zero.
  double Update(double target, double measurement, double dt_s, bool limit = false);
  /// FF · the filtered target.
  [[nodiscard]] double FeedForward() const { return target_ * g_.ff; }
  void Reset() {
    reset_ = true;
    integrator_ = 0.0;
  }

 private:
  AcPidGains g_{};
  bool reset_ = true;
  double target_ = 0.0, error_ = 0.0, derivative_ = 0.0, integrator_ = 0.0;
};

/// ATC_RAT_RLL/PIT/YAW_FLTT [Hz] that `quadtune export` writes (the top of the documented ranges; FLTT = 0
/// is outside them) and that the simulator's velocity_pid.thrust_form ardupilot filters its rate targets with.
inline constexpr double kArduPilotRateTargetFilterHz[3] = {100.0, 100.0, 50.0};

/// PSC_ACCZ_* that `quadtune export` writes for hover throttle MOT_THST_HOVER (P = hover, I = 2 hover, the
/// ArduPilot tuning guide's values; FF = 10 hover / g so that throttle = hover (1 + a_z/g)) with ArduPilot's
/// defaults PSC_ACCZ_IMAX 800 and FLTE 20 Hz; the simulator's thrust_form ardupilot runs the same loop.
AcPidGains ArduPilotAccelZGains(double hover_throttle, double gravity_m_s2);

/// The ArduPilot parameters the form controller reads (defaults: Copter 4.x). Velocity gains act on
/// m/s → m/s² exactly as on cm/s → cm/s²; the vertical acceleration PID keeps ArduPilot's units
/// (input cm/s², output d% = 1/1000 throttle).
struct ArduPilotParameters {
  AcPidGains rate_roll{.p = 0.135, .i = 0.135, .d = 0.0036, .imax = 0.5, .target_filter_hz = 20,
                       .derivative_filter_hz = 20};
  AcPidGains rate_pitch = rate_roll;
  AcPidGains rate_yaw{.p = 0.18, .i = 0.018, .imax = 0.5, .target_filter_hz = 20, .error_filter_hz = 2.5};
  Eigen::Vector3d angle_p_1_s{4.5, 4.5, 4.5};  ///< ATC_ANG_RLL_P, _PIT_P, _YAW_P
  /// ATC_ACCEL_R/P/Y_MAX [rad/s²] (110000, 110000, 27000 cdeg/s²; 0 = no sqrt_controller)
  Eigen::Vector3d accel_max_rad_s2{1100.0 * M_PI / 180.0, 1100.0 * M_PI / 180.0, 270.0 * M_PI / 180.0};
  double pos_xy_p_1_s = 1.0;  ///< PSC_POSXY_P
  AcPidGains vel_xy{.p = 2.0, .i = 1.0, .d = 0.25, .imax = 10.0, .error_filter_hz = 5, .derivative_filter_hz = 5};
  double pos_z_p_1_s = 1.0;   ///< PSC_POSZ_P
  AcPidGains vel_z{.p = 5.0, .imax = 10.0, .error_filter_hz = 5, .derivative_filter_hz = 5};
  AcPidGains accel_z{.p = 0.5, .i = 1.0, .imax = 800.0, .error_filter_hz = 20};  ///< PSC_ACCZ_* (cm/s² → d%)
  double hover_throttle = 0.35;                 ///< MOT_THST_HOVER
  double lean_angle_max_rad = 30.0 * M_PI / 180.0;  ///< ANGLE_MAX
};

/// AP_Motors' limit flags (AP_Motors::limit) set by output_armed_stabilizing.
struct ArduPilotMotorLimits {
  bool roll = false, pitch = false, yaw = false, throttle_lower = false, throttle_upper = false;
};

/// AP_MotorsMatrix factors from the rotor geometry: roll ∝ y_i, pitch ∝ −x_i, yaw ∝ −spin_i (FLU), each
/// scaled so that its largest magnitude is 0.5; thrust_i = T_max·u_i with T_max = c_T·Ω_max²
/// (MOT_THST_EXPO, MOT_SPIN_MIN/MAX set for the real thrust curve).
class ArduPilotMotors {
 public:
  explicit ArduPilotMotors(const Airframe& airframe);
  /// Physical torque [N·m] per unit of roll, pitch, yaw input.
  [[nodiscard]] const Eigen::Vector3d& torque_per_unit_Nm() const { return torque_per_unit_; }
  /// Physical collective thrust [N] per unit of throttle.
  [[nodiscard]] double thrust_per_unit_N() const { return thrust_per_unit_; }
  /// thrust_i = throttle + Σ factor·input, each clipped to [0, 1] (no desaturation).
  [[nodiscard]] Eigen::Vector4d RotorSpeeds(double throttle, const Eigen::Vector3d& rpy_in) const;
  /// AP_MotorsMatrix::output_armed_stabilizing (libraries/AP_Motors/AP_MotorsMatrix.cpp): throttle in
  /// [0, 1]; roll and pitch kept whole unless their span exceeds the range (then scaled); yaw limited to
  /// the room left around throttle_thrust_best_rpy = min(0.5, throttle_avg_max), at least MOT_YAW_HEADROOM
  /// (yaw_headroom, 0.2 = 200); the throttle then lowered (never raised above the request) so the
  /// roll/pitch/yaw outputs fit. throttle_avg_max as AC_AttitudeControl_Multi::get_throttle_avg_max:
  /// max(throttle, throttle (1 − mix) + hover mix) with mix = ATC_THR_MIX_MAX (0.5; the slew and the
  /// throttle filter are not modelled). Returns the four thrust outputs in [0, 1].
  [[nodiscard]] Eigen::Vector4d Mix(double throttle, const Eigen::Vector3d& rpy_in, double hover_throttle,
                                    ArduPilotMotorLimits* limits = nullptr) const;
  /// The rotor speeds of four thrust outputs in [0, 1].
  [[nodiscard]] Eigen::Vector4d SpeedsOfThrust(const Eigen::Vector4d& thrust) const;
  static constexpr double kYawHeadroom = 0.2;     ///< MOT_YAW_HEADROOM 200 (default) × 0.001
  static constexpr double kThrottleMixMax = 0.5;  ///< ATC_THR_MIX_MAX (default)

 private:
  Eigen::Matrix<double, 4, 3> factors_;
  Eigen::Vector3d torque_per_unit_;
  double thrust_per_unit_ = 0.0;
  double speed_max_ = 0.0;
};

/// ArduPilot's sqrt_controller (AP_Math/control.cpp).
double SqrtController(double error, double p, double second_order_limit, double dt_s);

/// AC_AttitudeControl::thrust_heading_rotation_angles (AC_AttitudeControl.cpp, Copter 4.x): the body-frame
/// attitude error [rad] of attitude q_WB against target_WB, split as thrust_vector_rotation_angles does into
/// the rotation that tilts the measured thrust axis onto the target's (x, y) and the heading rotation left
/// after it (z, limited to AC_ATTITUDE_ACCEL_Y_CONTROLLER_MAX_RADSS / ATC_ANG_YAW_P).
/// `thrust_error_angle_rad`, if given: the angle between the two thrust axes.
Eigen::Vector3d ArduPilotAttitudeError(const Eigen::Vector4d& q_WB, const Eigen::Vector4d& target_WB, double yaw_p_1_s,
                                       double* thrust_error_angle_rad = nullptr);
/// AC_AttitudeControl::attitude_controller_run_quat with ATC_RATE_FF_ENAB = 0 (no rate feed-forward) for the
/// Euler target (roll, pitch, yaw) as input_euler_angle_roll_pitch_yaw sets it: the error above through
/// update_ang_vel_target_from_att_error (sqrt_controller per axis, the plain angle P where ATC_ACCEL_*_MAX
/// is 0); while the thrust error exceeds AC_ATTITUDE_THRUST_ERROR_ANGLE (30 deg) the yaw target fades to the
/// measured yaw rate, all of it above 60 deg. Also used by the simulator's cascade in velocity_pid.thrust_form
/// ardupilot. Returns the body-rate target [rad/s].
Eigen::Vector3d ArduPilotAttitudeRateTarget(const Eigen::Vector4d& q_WB, const Eigen::Vector3d& rate_B_rad_s,
                                            double roll_sp_rad, double pitch_sp_rad, double yaw_sp_rad,
                                            const Eigen::Vector3d& angle_p_1_s,
                                            const Eigen::Vector3d& accel_max_rad_s2, double dt_s);

class ArduPilotFormController {
 public:
  static constexpr const char* kFamily = "ardupilot";

  ArduPilotFormController(const Airframe& airframe, const ArduPilotParameters& params, const LoopRates& loop_rates_hz);

  Eigen::Vector4d Update(const PlantState& state, const Setpoint& setpoint, const LoopInjection& injection = {});
  void Reset();

  [[nodiscard]] double update_rate_hz() const { return rates_.rate_hz; }
  [[nodiscard]] const ControllerTelemetry& telemetry() const { return telemetry_; }
  [[nodiscard]] const ArduPilotMotors& motors() const { return motors_; }

  /// Diagnostic, not ArduPilot: include the vertical acceleration target in the lean angles (as the
  /// simulator's cascade does) to measure what the decoupling costs.
  void set_couple_vertical_acceleration(bool on) { couple_vertical_ = on; }

 private:
  void PositionControl(const PlantState& state, const Setpoint& setpoint, const EulerAngles& attitude,
                       const Eigen::Vector3d& injection);
  void AttitudeControl(const PlantState& state, const Setpoint& setpoint, const LoopInjection& injection);

  const Airframe& airframe_;
  ArduPilotParameters p_;
  LoopRates rates_;
  CascadeSchedule schedule_;
  ArduPilotMotors motors_;
  AcPid vel_x_, vel_y_, vel_z_, accel_z_, rate_[3];
  Eigen::Vector3d previous_velocity_ = Eigen::Vector3d::Zero();
  bool first_position_ = true;
  double roll_sp_ = 0.0, pitch_sp_ = 0.0, throttle_ = 0.0;
  ArduPilotMotorLimits limits_{};  // the last output's flags, read by the next PID updates
  Eigen::Vector3d rate_sp_ = Eigen::Vector3d::Zero();
  bool couple_vertical_ = false;
  long tick_ = 0;
  ControllerTelemetry telemetry_{};
};

}  // namespace quadtune
