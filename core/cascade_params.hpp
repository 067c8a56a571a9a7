// The cascade PID's parameters (docs/controllers.md §2.1–§2.7): one field list (VisitFields) for validation,
// the gains file and the search space.
#pragma once

#include <string>

#include <Eigen/Core>

#include "core/controller_params.hpp"
#include "core/parameter_space.hpp"
#include "core/pid.hpp"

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

}  // namespace quadtune
