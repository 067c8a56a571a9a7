// DCLIPID (Zhang et al. 2024, Sec. 4; docs/controllers.md §3.1–§3.5): the cascade of §2 with
//   position P → (K/β)·tanh(β·e) = V·tanh(K·e/V)            (paper Sec. 4.2, A18)
//   attitude P → W·tanh(K·e/W)
//   rate PID   → HSIC-PID per body axis (paper Eqs. 16–18)
// The velocity PID, attitude extraction, Eq. 20 and the mixer are those of the cascade.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "core/airframe.hpp"
#include "core/control_common.hpp"
#include "core/controller_params.hpp"
#include "core/hsic.hpp"
#include "core/mixer.hpp"
#include "core/velocity_loop.hpp"

namespace quadtune {

struct DclipidParams {
  LoopRates loop_rates_hz{};
  Eigen::Vector3d position_gain_1_s{5.0, 5.0, 5.0};     ///< K_pos (x, y, z): small-error slope [1/s]
  Eigen::Vector3d position_speed_limit_m_s{1.3, 1.3, 1.0};  ///< V = K/β: saturation level [m/s]
  VelocityLoopParams velocity{};
  Eigen::Vector3d attitude_gain_1_s{10.0, 10.0, 6.0};   ///< K_att (roll, pitch, yaw) [1/s]
  Eigen::Vector3d attitude_rate_limit_rad_s{4.0, 4.0, 3.0};  ///< W = K/β [rad/s]
  PidGains rate_roll{.kp = 20.0, .ki = 2.0, .kd = 0.0};
  PidGains rate_pitch{.kp = 20.0, .ki = 2.0, .kd = 0.0};
  PidGains rate_yaw{.kp = 20.0, .ki = 2.0, .kd = 0.0};
  double k1 = 2.0;
  double k2 = 0.5;
  double error_small_rad_s = 0.5;   ///< M_min
  double error_large_rad_s = 5.0;   ///< M_max
  double output_limit_rad_s2 = 200.0;
  HsicPreset preset = HsicPreset::kCanonical;  ///< not numeric: handled by the file reader

  template <class Self, class V>
  static void VisitFields(Self& s, V&& visit) {
    LoopRates::VisitFields(s.loop_rates_hz, visit, "loop_rates_hz.");
    const char* axes[] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      visit(std::string("position_tanh.") + axes[i] + ".gain_1_s", s.position_gain_1_s[i],
            FieldInfo{.unit = "1/s", .valid_min = 1e-6, .search_lower = 0.5, .search_upper = 15.0, .log_scale = true});
      visit(std::string("position_tanh.") + axes[i] + ".limit_m_s", s.position_speed_limit_m_s[i],
            FieldInfo{.unit = "m/s", .valid_min = 1e-6, .search_lower = 0.3, .search_upper = 4.0, .log_scale = true});
    }
    VelocityLoopParams::VisitFields(s.velocity, visit, "velocity_pid.");
    const char* angles[] = {"roll", "pitch", "yaw"};
    for (int i = 0; i < 3; ++i) {
      visit(std::string("attitude_tanh.") + angles[i] + ".gain_1_s", s.attitude_gain_1_s[i],
            FieldInfo{.unit = "1/s", .valid_min = 1e-6, .search_lower = 2.0, .search_upper = 30.0, .log_scale = true});
      visit(std::string("attitude_tanh.") + angles[i] + ".limit_rad_s", s.attitude_rate_limit_rad_s[i],
            FieldInfo{.unit = "rad/s", .valid_min = 1e-6, .search_lower = 0.5, .search_upper = 10.0, .log_scale = true});
    }
    const PidRanges ranges{.kp_lower = 2.0, .kp_upper = 80.0, .ki_upper = 50.0, .kd_upper = 0.5};
    VisitPidGains(s.rate_roll, visit, "hsic.roll.", kRateLoopUnits, ranges);
    VisitPidGains(s.rate_pitch, visit, "hsic.pitch.", kRateLoopUnits, ranges);
    VisitPidGains(s.rate_yaw, visit, "hsic.yaw.", kRateLoopUnits, ranges);
    visit("hsic.k1", s.k1, FieldInfo{.valid_min = 1.0, .search_lower = 1.0, .search_upper = 3.0});
    visit("hsic.k2", s.k2, FieldInfo{.valid_min = 0.0, .valid_max = 1.0, .search_lower = 0.05, .search_upper = 0.95});
    visit("hsic.error_small_rad_s", s.error_small_rad_s,
          FieldInfo{.unit = "rad/s", .search_lower = 0.005, .search_upper = 2.0, .log_scale = true});
    visit("hsic.error_large_rad_s", s.error_large_rad_s,
          FieldInfo{.unit = "rad/s", .search_lower = 0.1, .search_upper = 50.0, .log_scale = true});
    visit("hsic.output_limit_rad_s2", s.output_limit_rad_s2,
          FieldInfo{.unit = "rad/s^2", .valid_min = 1e-9, .tunable = false});
  }

  /// Field ranges plus M_min < M_max.
  void Validate() const;
  [[nodiscard]] HsicParams Hsic(int axis) const;
};

/// Saturated proportional law y = V·tanh(K·e/V) per component (= (K/β)·tanh(β·e), β = K/V).
Eigen::Vector3d TanhLaw(const Eigen::Vector3d& error, const Eigen::Vector3d& gain,
                        const Eigen::Vector3d& limit);

class DclipidController {
 public:
  static constexpr const char* kFamily = "dclipid";

  DclipidController(const Airframe& airframe, const DclipidParams& params);

  Eigen::Vector4d Update(const PlantState& state, const Setpoint& setpoint, const LoopInjection& injection = {});
  void Reset();

  [[nodiscard]] double update_rate_hz() const { return params_.loop_rates_hz.rate_hz; }
  [[nodiscard]] const ControllerTelemetry& telemetry() const { return telemetry_; }
  /// The HSIC instance of body axis 0 (roll), 1 (pitch), 2 (yaw): its λ counters and last state.
  [[nodiscard]] const quadtune::Hsic& hsic(int axis) const { return hsic_[axis]; }

 private:
  const Airframe& airframe_;
  DclipidParams params_;
  CascadeSchedule schedule_;
  Actuation actuation_;
  VelocityLoop velocity_loop_;
  quadtune::Hsic hsic_[3];
  long tick_ = 0;
  ThrustAndTilt thrust_and_tilt_{};
  ControllerTelemetry telemetry_{};
};

}  // namespace quadtune
