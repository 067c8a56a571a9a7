// Discrete positional PID of paper Eq. 14 (docs/controllers.md §2.3) with the derivative taken on the
// measurement (no kick at setpoint steps, as PX4 does), a first-order derivative low-pass, a clamped
// integrator and a clamped output.
#pragma once

#include <algorithm>

namespace quadtune {

struct PidGains {
  double kp = 0.0;
  double ki = 0.0;
  double kd = 0.0;
};

struct PidLimits {
  double derivative_cutoff_rad_s = 50.0;  ///< N of the derivative low-pass [rad/s]
  double integrator_limit = 5.0;          ///< |I| ≤ this (output units)
  double output_limit = 1e3;              ///< |u| ≤ this (output units)
};

/// One step of the PID law with its memory passed in (shared by Pid and the lane controllers, so both do
/// the same operations): u = Kp·e + I − Kd·D(measurement), e = setpoint − measurement; `alpha` = dt·N/(1 + dt·N).
inline double PidStep(const PidGains& gains, const PidLimits& limits, double dt_s, double inverse_dt, double alpha,
                      double& integral, double& derivative, double& previous_measurement, double setpoint,
                      double measurement) {
  const double error = setpoint - measurement;
  integral = std::clamp(integral + gains.ki * error * dt_s, -limits.integrator_limit, limits.integrator_limit);
  const double raw_rate = (measurement - previous_measurement) * inverse_dt;
  derivative += alpha * (raw_rate - derivative);
  previous_measurement = measurement;
  const double u = gains.kp * error + integral - gains.kd * derivative;
  return std::clamp(u, -limits.output_limit, limits.output_limit);
}

class Pid {
 public:
  Pid() = default;
  Pid(const PidGains& gains, const PidLimits& limits, double dt_s);

  /// u = Kp·e + I − Kd·D(measurement), e = setpoint − measurement. Inline: six of these run in every
  /// closed-loop step of the cascade.
  double Update(double setpoint, double measurement) {
    if (first_) {  // no derivative kick on the first call
      previous_measurement_ = measurement;
      first_ = false;
    }
    return PidStep(gains_, limits_, dt_s_, inverse_dt_, alpha_, integral_, derivative_, previous_measurement_, setpoint,
                   measurement);
  }
  [[nodiscard]] const PidGains& gains() const { return gains_; }
  [[nodiscard]] const PidLimits& limits() const { return limits_; }
  [[nodiscard]] double dt_s() const { return dt_s_; }
  [[nodiscard]] double inverse_dt() const { return inverse_dt_; }
  [[nodiscard]] double alpha() const { return alpha_; }
  void Reset();

 private:
  PidGains gains_{};
  PidLimits limits_{};
  double dt_s_ = 1e-3;
  double inverse_dt_ = 1e3;
  double alpha_ = 0.0;  // dt·N / (1 + dt·N)
  double integral_ = 0.0;
  double derivative_ = 0.0;
  double previous_measurement_ = 0.0;
  bool first_ = true;
};

}  // namespace quadtune
