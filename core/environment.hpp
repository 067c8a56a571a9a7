// The world around a closed-loop run: the wind (which acts through the airframe's drag model) and what
// the controller's sensors report instead of the true state (noise, latency, gyro low-pass). Both are
// switched off by default: the paper's idealised simulation.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/low_pass.hpp"
#include "core/plant.hpp"
#include "core/random.hpp"
#include "core/wind.hpp"

namespace quadtune {

struct SensorParams {
  double position_noise_m = 0.0;      ///< σ of white noise on each position axis, per sample [m]
  double velocity_noise_m_s = 0.0;    ///< σ on each velocity axis [m/s]
  double gyro_noise_rad_s = 0.0;      ///< σ on each body rate [rad/s]
  double latency_s = 0.0;             ///< the controller sees the state this long ago (whole physics steps)
  double gyro_cutoff_hz = 0.0;        ///< 2nd-order Butterworth gyro low-pass (PX4 IMU_GYRO_CUTOFF); 0 = off
  [[nodiscard]] bool IsIdeal() const {
    return position_noise_m == 0.0 && velocity_noise_m_s == 0.0 && gyro_noise_rad_s == 0.0 &&
           latency_s == 0.0 && gyro_cutoff_hz == 0.0;
  }
  /// Throws std::invalid_argument naming the field.
  void Validate(double physics_rate_hz) const;
};

struct EnvironmentParams {
  WindParams wind;
  SensorParams sensors;
  std::uint64_t seed = 1;  ///< drives turbulence and sensor noise; same seed → same run
};

class Environment {
 public:
  Environment(const EnvironmentParams& params, double step_s);

  /// The disturbance of the step that starts at `time_s` (call once per step, times increasing).
  Disturbance Disturb(double time_s);
  /// The state the controller sees, given the true state at this step (call once per step).
  const PlantState& Measure(const PlantState& truth);

 private:
  EnvironmentParams params_;
  WindField wind_;
  Random noise_;
  bool calm_, ideal_sensors_;
  std::vector<PlantState> history_;  // ring buffer for the latency
  std::size_t head_ = 0;
  bool primed_ = false;
  LowPass2 gyro_[3];
  PlantState measured_;
};

}  // namespace quadtune
