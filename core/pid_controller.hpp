// The paper's "conventional PID" (docs/experiments.md §4.1 item 5): two single loops, no velocity or rate loop.
//   position PID (derivative on measured position) → acceleration → thrust + (φ_sp, θ_sp)
//   angle PID (derivative on measured angle) → angular acceleration → corrected Eq. 20 → mixer⁻¹.
#pragma once

#include <string>

#include <Eigen/Core>

#include "core/airframe.hpp"
#include "core/control_common.hpp"
#include "core/controller_params.hpp"
#include "core/mixer.hpp"
#include "core/pid.hpp"

namespace quadtune {

struct PidControllerParams {
  LoopRates loop_rates_hz{};  ///< position and attitude used; `rate` = attitude (no rate loop)
  // Hand-tuned on the paper airframe (ideal motors): 1 m step t_r ≈ 1.0 s (z 1.3 s), overshoot ≈ 23 %,
  // settled (2 %) within 9 s; sine 0.1·sin(t) delay ≈ 1.2 s. Table 2 of the paper is missing.
  PidGains position_x{.kp = 3.0, .ki = 1.0, .kd = 3.5};
  PidGains position_y{.kp = 3.0, .ki = 1.0, .kd = 3.5};
  PidGains position_z{.kp = 3.0, .ki = 1.0, .kd = 3.5};
  PidLimits position_limits{.derivative_cutoff_rad_s = 50.0, .integrator_limit = 2.0, .output_limit = 20.0};
  double tilt_limit_rad = 35.0 * M_PI / 180.0;
  PidGains attitude_roll{.kp = 100.0, .ki = 0.0, .kd = 20.0};
  PidGains attitude_pitch{.kp = 100.0, .ki = 0.0, .kd = 20.0};
  PidGains attitude_yaw{.kp = 50.0, .ki = 0.0, .kd = 14.0};
  PidLimits attitude_limits{.derivative_cutoff_rad_s = 200.0, .integrator_limit = 10.0, .output_limit = 200.0};

  template <class Self, class V>
  static void VisitFields(Self& s, V&& visit) {
    LoopRates::VisitFields(s.loop_rates_hz, visit, "loop_rates_hz.");
    const PidRanges position{.kp_lower = 0.2, .kp_upper = 10.0, .ki_upper = 5.0, .kd_upper = 10.0};
    VisitPidGains(s.position_x, visit, "position_pid.x.", kPositionLoopUnits, position);
    VisitPidGains(s.position_y, visit, "position_pid.y.", kPositionLoopUnits, position);
    VisitPidGains(s.position_z, visit, "position_pid.z.", kPositionLoopUnits, position);
    VisitPidLimits(s.position_limits, visit, "position_pid.", "m_s2", "m/s^2");
    visit("position_pid.tilt_limit_deg", s.tilt_limit_rad,
          FieldInfo{.unit = "deg", .valid_min = 1e-3, .valid_max = 89.0 * M_PI / 180.0, .tunable = false,
                    .file_scale = 180.0 / M_PI});
    const PidRanges attitude{.kp_lower = 5.0, .kp_upper = 500.0, .ki_upper = 100.0, .kd_upper = 60.0};
    VisitPidGains(s.attitude_roll, visit, "attitude_pid.roll.", kPositionLoopUnits, attitude);
    VisitPidGains(s.attitude_pitch, visit, "attitude_pid.pitch.", kPositionLoopUnits, attitude);
    VisitPidGains(s.attitude_yaw, visit, "attitude_pid.yaw.", kPositionLoopUnits, attitude);
    VisitPidLimits(s.attitude_limits, visit, "attitude_pid.", "rad_s2", "rad/s^2");
  }
};

class PidController {
 public:
  static constexpr const char* kFamily = "pid";

  PidController(const Airframe& airframe, const PidControllerParams& params);

  Eigen::Vector4d Update(const PlantState& state, const Setpoint& setpoint, const LoopInjection& injection = {});
  void Reset();

  [[nodiscard]] double update_rate_hz() const { return params_.loop_rates_hz.attitude_hz; }
  [[nodiscard]] const ControllerTelemetry& telemetry() const { return telemetry_; }

 private:
  const Airframe& airframe_;
  PidControllerParams params_;
  LoopDivider position_divider_;
  Actuation actuation_;
  Pid position_pid_[3];
  Pid attitude_pid_[3];
  long tick_ = 0;
  ThrustAndTilt thrust_and_tilt_{};
  ControllerTelemetry telemetry_{};
};

}  // namespace quadtune
