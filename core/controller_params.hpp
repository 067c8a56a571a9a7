// Parameter blocks shared by the controllers, with their field lists (see parameter_space.hpp).
#pragma once

#include <cmath>
#include <string>

#include "core/parameter_space.hpp"
#include "core/pid.hpp"

namespace quadtune {

/// Rates of the loops [Hz]. The innermost loop rate must divide the physics rate, and each outer loop
/// rate must divide the loop inside it; all 1 kHz in the paper (docs/ambiguities.md A33).
struct LoopRates {
  double position_hz = 1000.0;
  double attitude_hz = 1000.0;
  double rate_hz = 1000.0;

  template <class Self, class V>
  static void VisitFields(Self& s, V&& visit, const std::string& prefix) {
    const FieldInfo info{.unit = "Hz", .valid_min = 1.0, .valid_max = 1e5, .tunable = false};
    visit(prefix + "position", s.position_hz, info);
    visit(prefix + "attitude", s.attitude_hz, info);
    visit(prefix + "rate", s.rate_hz, info);
  }
};

/// Search ranges of one PID's gains.
struct PidRanges {
  double kp_lower, kp_upper, ki_upper, kd_upper;
};

/// Units of a PID's gains: for output/input = 1/s (a rate loop: rad/s² per rad/s) they are
/// kp 1/s, ki 1/s², kd 1; for output/input = 1/s² (position → acceleration) kp 1/s², ki 1/s³, kd 1/s.
struct PidUnits {
  const char* kp;
  const char* ki;
  const char* kd;
};
inline constexpr PidUnits kRateLoopUnits{"1/s", "1/s^2", "1"};
inline constexpr PidUnits kPositionLoopUnits{"1/s^2", "1/s^3", "1/s"};

template <class Self, class V>
void VisitPidGains(Self& gains, V&& visit, const std::string& prefix, const PidUnits& units,
                   const PidRanges& r) {
  visit(prefix + "kp", gains.kp,
        FieldInfo{.unit = units.kp, .search_lower = r.kp_lower, .search_upper = r.kp_upper, .log_scale = true});
  visit(prefix + "ki", gains.ki, FieldInfo{.unit = units.ki, .search_upper = r.ki_upper});
  visit(prefix + "kd", gains.kd, FieldInfo{.unit = units.kd, .search_upper = r.kd_upper});
}

template <class Self, class V>
void VisitPidLimits(Self& limits, V&& visit, const std::string& prefix, const char* output_key,
                    const char* output_unit) {
  visit(prefix + "derivative_cutoff_rad_s", limits.derivative_cutoff_rad_s,
        FieldInfo{.unit = "rad/s", .valid_min = 1e-3, .tunable = false});
  visit(prefix + "integrator_limit_" + output_key, limits.integrator_limit,
        FieldInfo{.unit = output_unit, .tunable = false});
  visit(prefix + "output_limit_" + output_key, limits.output_limit,
        FieldInfo{.unit = output_unit, .valid_min = 1e-9, .tunable = false});
}

/// How the velocity loop turns its acceleration setpoint u = (u_x, u_y, u_z) into collective thrust and
/// roll/pitch setpoints (formulas and sources in core/velocity_loop.hpp). Gains files:
/// velocity_pid.thrust_form: paper_eq20 | px4 | ardupilot (optional, default paper_eq20). Gains meant for
/// a firmware should be tuned with that firmware's form: the forms differ while the attitude lags a new
/// tilt setpoint (PX4) or while climbing and sinking (ArduPilot).
enum class ThrustForm {
  kPaperEq20,  ///< docs/controllers.md §2.4: F = m (g + u_z) / (cos φ cos θ), MEASURED angles; tilt along (u_x, u_y, g + u_z)
  kPx4,        ///< PX4 PositionControl, MPC_ACC_DECOUPLE = 0: F = m (g + u_z) / cos(DESIRED tilt), total tilt limit
  kArduPilot,  ///< ArduPilot AC_PosControl: lean angles atan(a/g) without u_z; F over the measured tilt (angle boost)
};

/// Velocity PID per world axis → desired acceleration, then thrust and tilt (docs/controllers.md §2.3–§2.4).
/// Shared by the cascade and DCLIPID controllers (the paper keeps this loop a PID in both).
struct VelocityLoopParams {
  PidGains x{.kp = 2.0, .ki = 0.5, .kd = 0.0};
  PidGains y{.kp = 2.0, .ki = 0.5, .kd = 0.0};
  PidGains z{.kp = 3.0, .ki = 1.0, .kd = 0.0};
  PidLimits limits{.derivative_cutoff_rad_s = 50.0, .integrator_limit = 5.0, .output_limit = 20.0};
  /// Roll and pitch each (paper_eq20), the total tilt (px4), the lean angle of the horizontal
  /// acceleration (ardupilot).
  double tilt_limit_rad = 35.0 * M_PI / 180.0;
  ThrustForm thrust_form = ThrustForm::kPaperEq20;  ///< not numeric: handled by the file reader

  template <class Self, class V>
  static void VisitFields(Self& s, V&& visit, const std::string& prefix) {
    const PidRanges ranges{.kp_lower = 0.5, .kp_upper = 15.0, .ki_upper = 10.0, .kd_upper = 2.0};
    VisitPidGains(s.x, visit, prefix + "x.", kRateLoopUnits, ranges);  // m/s² per m/s
    VisitPidGains(s.y, visit, prefix + "y.", kRateLoopUnits, ranges);
    VisitPidGains(s.z, visit, prefix + "z.", kRateLoopUnits, ranges);
    VisitPidLimits(s.limits, visit, prefix, "m_s2", "m/s^2");
    visit(prefix + "tilt_limit_deg", s.tilt_limit_rad,
          FieldInfo{.unit = "deg", .valid_min = 1e-3, .valid_max = 89.0 * M_PI / 180.0, .tunable = false,
                    .file_scale = 180.0 / M_PI});
  }
};

}  // namespace quadtune
