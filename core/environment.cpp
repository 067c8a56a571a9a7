#include "core/environment.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace quadtune {

void SensorParams::Validate(double physics_rate_hz) const {
  auto require = [](bool ok, const char* field, const char* expected) {
    if (!ok) throw std::invalid_argument(std::string("sensors.") + field + ": expected " + expected);
  };
  require(position_noise_m >= 0.0 && std::isfinite(position_noise_m), "position_noise_m", "a value >= 0");
  require(velocity_noise_m_s >= 0.0 && std::isfinite(velocity_noise_m_s), "velocity_noise_m_s", "a value >= 0");
  require(gyro_noise_rad_s >= 0.0 && std::isfinite(gyro_noise_rad_s), "gyro_noise_rad_s", "a value >= 0");
  require(latency_s >= 0.0 && latency_s <= 1.0, "latency_s", "a value in [0, 1] s");
  require(gyro_cutoff_hz == 0.0 || (gyro_cutoff_hz > 0.0 && gyro_cutoff_hz < 0.5 * physics_rate_hz),
          "gyro_cutoff_hz", "0 (off) or a cutoff below half the physics rate");
}

Environment::Environment(const EnvironmentParams& params, double step_s)
    : params_(params),
      wind_(params.wind, step_s, Random::Derive(params.seed, 0)),
      noise_(Random::Derive(params.seed, 1)),
      calm_(params.wind.IsCalm()),
      ideal_sensors_(params.sensors.IsIdeal()) {
  params.wind.Validate();
  params.sensors.Validate(1.0 / step_s);
  const long latency_steps = std::lround(params.sensors.latency_s / step_s);
  history_.resize(static_cast<std::size_t>(latency_steps) + 1);
  if (params.sensors.gyro_cutoff_hz > 0.0) {
    for (auto& f : gyro_) f = LowPass2(1.0 / step_s, params.sensors.gyro_cutoff_hz);
  }
}

Disturbance Environment::Disturb(double time_s) {
  Disturbance d;
  if (!calm_) d.wind_velocity_W_m_s = wind_.Sample(time_s);
  return d;
}

const PlantState& Environment::Measure(const PlantState& truth) {
  if (ideal_sensors_) return truth;
  if (!primed_) {  // before t = 0 the vehicle was where it starts
    std::fill(history_.begin(), history_.end(), truth);
    for (int i = 0; i < 3; ++i) gyro_[i].Reset(truth.rate_B_rad_s[i]);
    primed_ = true;
  }
  head_ = head_ + 1 == history_.size() ? 0 : head_ + 1;
  history_[head_] = truth;
  const std::size_t oldest = head_ + 1 == history_.size() ? 0 : head_ + 1;
  measured_ = history_[oldest];  // latency_steps ago (the newest when there is no latency)
  const SensorParams& s = params_.sensors;
  for (int i = 0; i < 3; ++i) {
    if (s.position_noise_m > 0.0) measured_.position_W_m[i] += s.position_noise_m * noise_.Normal();
    if (s.velocity_noise_m_s > 0.0) measured_.velocity_W_m_s[i] += s.velocity_noise_m_s * noise_.Normal();
    double rate = measured_.rate_B_rad_s[i];
    if (s.gyro_noise_rad_s > 0.0) rate += s.gyro_noise_rad_s * noise_.Normal();
    if (s.gyro_cutoff_hz > 0.0) rate = gyro_[i].Apply(rate);
    measured_.rate_B_rad_s[i] = rate;
  }
  return measured_;
}

}  // namespace quadtune
