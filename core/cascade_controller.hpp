// PX4-structured cascade PID (docs/controllers.md §2.1–§2.7, the paper's "cascade PID" baseline):
//   position P → velocity PID → acceleration → thrust + (φ_sp, θ_sp) → attitude P → Euler→body
//   → body-rate PID (derivative on measurement) → corrected Eq. 20 → mixer⁻¹ → Ω_cmd.
#pragma once

#include <string>

#include <Eigen/Core>

#include "core/airframe.hpp"
#include "core/ardupilot_form_controller.hpp"
#include "core/control_common.hpp"
#include "core/controller_params.hpp"
#include "core/mixer.hpp"
#include "core/pid.hpp"
#include "core/px4_form_controller.hpp"
#include "core/velocity_loop.hpp"

namespace quadtune {

struct CascadeParams {
  LoopRates loop_rates_hz{};
  Eigen::Vector3d position_p_1_s{1.0, 1.0, 1.0};  ///< (x, y, z) [1/s]
  VelocityLoopParams velocity{};
  Eigen::Vector3d attitude_p_1_s{6.0, 6.0, 4.0};  ///< (roll, pitch, yaw) [1/s]
  PidGains rate_roll{.kp = 20.0, .ki = 2.0, .kd = 0.0};
  PidGains rate_pitch{.kp = 20.0, .ki = 2.0, .kd = 0.0};
  PidGains rate_yaw{.kp = 20.0, .ki = 2.0, .kd = 0.0};
  PidLimits rate_limits{.derivative_cutoff_rad_s = 100.0, .integrator_limit = 10.0, .output_limit = 200.0};

  template <class Self, class V>
  static void VisitFields(Self& s, V&& visit) {
    LoopRates::VisitFields(s.loop_rates_hz, visit, "loop_rates_hz.");
    const char* axes[] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      visit(std::string("position_p.") + axes[i], s.position_p_1_s[i],
            FieldInfo{.unit = "1/s", .search_lower = 0.2, .search_upper = 5.0, .log_scale = true});
    }
    VelocityLoopParams::VisitFields(s.velocity, visit, "velocity_pid.");
    const char* angles[] = {"roll", "pitch", "yaw"};
    for (int i = 0; i < 3; ++i) {
      visit(std::string("attitude_p.") + angles[i], s.attitude_p_1_s[i],
            FieldInfo{.unit = "1/s", .search_lower = 1.0, .search_upper = 30.0, .log_scale = true});
    }
    const PidRanges ranges{.kp_lower = 2.0, .kp_upper = 80.0, .ki_upper = 50.0, .kd_upper = 0.5};
    VisitPidGains(s.rate_roll, visit, "rate_pid.roll.", kRateLoopUnits, ranges);
    VisitPidGains(s.rate_pitch, visit, "rate_pid.pitch.", kRateLoopUnits, ranges);
    VisitPidGains(s.rate_yaw, visit, "rate_pid.yaw.", kRateLoopUnits, ranges);
    VisitPidLimits(s.rate_limits, visit, "rate_pid.", "rad_s2", "rad/s^2");
  }
};

class CascadeController {
 public:
  static constexpr const char* kFamily = "cascade";

  /// Throws std::invalid_argument if a parameter is out of range. `airframe` must outlive this.
  CascadeController(const Airframe& airframe, const CascadeParams& params);

  /// One update of the innermost (rate) loop; the outer loops run at their own rates.
  /// @return rotor speed commands Ω_cmd [rad/s]
  Eigen::Vector4d Update(const PlantState& state, const Setpoint& setpoint, const LoopInjection& injection = {});
  void Reset();

  [[nodiscard]] double update_rate_hz() const { return params_.loop_rates_hz.rate_hz; }
  [[nodiscard]] const ControllerTelemetry& telemetry() const { return telemetry_; }

 private:
  const Airframe& airframe_;
  CascadeParams params_;
  CascadeSchedule schedule_;
  Actuation actuation_;
  Px4Allocation px4_allocation_;  // velocity_pid.thrust_form px4: PX4's allocator instead of the Mixer's
  Eigen::Vector4d px4_command_ = Eigen::Vector4d::Zero();
  Px4RateLaw px4_rate_law_;  // ... and PX4's rate law (D through IMU_DGYRO_CUTOFF's Butterworth) instead of rate_pid_
  ArduPilotMotors ardupilot_motors_;  // velocity_pid.thrust_form ardupilot: AP_MotorsMatrix instead of the Mixer
  AcPid ardupilot_rate_pid_[3];        // ... and AC_PID rate loops (FLTT, limit freeze) instead of rate_pid_
  ArduPilotMotorLimits ardupilot_limits_{};  // ... the motors' limit flags of the last output
  VelocityLoop velocity_loop_;
  Pid rate_pid_[3];
  long tick_ = 0;
  ThrustAndTilt thrust_and_tilt_{};
  ControllerTelemetry telemetry_{};
};

}  // namespace quadtune
