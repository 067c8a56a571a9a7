#include "cost/run.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace quadtune {

ScenarioMeter::ScenarioMeter(const Scenario& scenario, const Airframe& flown)
    : scenario_(scenario),
      speed_min_(flown.motor.speed_min_rad_s),
      speed_max_(flown.motor.speed_max_rad_s),
      hover_speed_(flown.HoverSpeed()) {
  const Scenario& s = scenario;
  if (s.kind == ScenarioKind::kStep || s.kind == ScenarioKind::kWaypoint) {
    for (int i = 0; i < 3; ++i) step_.emplace_back(s.start_W_m[i], s.start_W_m[i] + s.amplitude_m[i]);
  }
  if (s.kind == ScenarioKind::kSine) {
    for (int i = 0; i < 3; ++i) {
      const Window w = WholePeriodWindow(s.angular_frequency_rad_s[i], s.duration_s);
      sine_.emplace_back(s.start_W_m[i], s.amplitude_m[i], s.angular_frequency_rad_s[i], w.start_s, w.end_s, 2.0);
    }
  }
  if (s.kind == ScenarioKind::kHover) {
    const auto& mean = s.environment.wind.mean;
    if (mean.empty()) levels_.push_back({0.0, s.duration_s});
    for (std::size_t i = 0; i < mean.size(); ++i) {
      if (mean[i].start_s >= s.duration_s) break;
      const double end = i + 1 < mean.size() ? std::min(mean[i + 1].start_s, s.duration_s) : s.duration_s;
      levels_.push_back({std::max(mean[i].start_s, 0.0), end});
    }
  }
  if (s.kind == ScenarioKind::kWaypoint) arrival_.emplace(s.arrival_radius_m);
}

void ScenarioMeter::Add(const Sample& sample) {
  const double t = sample.time_s;
  const Eigen::Vector3d& p = sample.state.position_W_m;
  for (std::size_t i = 0; i < step_.size(); ++i) step_[i].Add(t, p[static_cast<Eigen::Index>(i)]);
  // The axes' sines share sin ωt and cos ωt where their frequencies are the same (the same bits, fewer calls).
  double omega = std::numeric_limits<double>::quiet_NaN(), sin_omega_t = 0.0, cos_omega_t = 0.0;
  for (std::size_t i = 0; i < sine_.size(); ++i) {
    SineMeter& meter = sine_[i];
    if (!meter.InWindow(t)) continue;
    if (!(meter.angular_frequency_rad_s() == omega)) {
      omega = meter.angular_frequency_rad_s();
      sin_omega_t = std::sin(omega * t);
      cos_omega_t = std::cos(omega * t);
    }
    meter.AddInWindow(p[static_cast<Eigen::Index>(i)], sin_omega_t, cos_omega_t);
  }
  if (!levels_.empty()) {
    const Eigen::Vector3d e = (p - scenario_.start_W_m).cwiseAbs();
    for (LevelAccumulator& level : levels_) {
      const bool last = &level == &levels_.back();
      if (t < level.start_s || (t >= level.end_s && !last)) continue;
      for (int i = 0; i < 3; ++i) {
        level.max_error[i] = std::max(level.max_error[i], e[i]);
        level.sum_squared[i] += e[i] * e[i];
      }
      ++level.count;
      break;
    }
  }
  if (arrival_) arrival_->Add(t, (p - sample.setpoint.position_W_m).norm());
  const Eigen::Vector4d& c = sample.command_rad_s;
  if ((c.array() >= speed_max_).any() || (c.array() <= speed_min_).any()) ++saturated_;
  effort_sum_squared_ += (c.array() - hover_speed_).square().sum() / 4.0;
  ++samples_;
}

ScenarioFigures ScenarioMeter::Result(const SimulationResult& result) const {
  ScenarioFigures f;
  f.result = result;
  const double n = static_cast<double>(std::max<long>(samples_, 1));
  f.saturated_fraction = static_cast<double>(saturated_) / n;
  f.control_effort_rad_s = std::sqrt(effort_sum_squared_ / n);
  if (!step_.empty()) {
    std::array<StepMetrics, 3> m{};
    for (int i = 0; i < 3; ++i) {
      m[i] = scenario_.amplitude_m[i] == 0.0 ? StepMetrics{NAN, NAN, NAN, NAN, 0, 0, NAN, NAN, NAN, NAN}
                                             : step_[i].Result();
    }
    f.step = m;
  }
  if (!sine_.empty()) f.sine = std::array<SineMetrics, 3>{sine_[0].Result(), sine_[1].Result(), sine_[2].Result()};
  if (!levels_.empty()) {
    std::vector<HoverLevelMetrics> levels;
    for (const LevelAccumulator& l : levels_) {
      HoverLevelMetrics h{l.start_s, l.end_s, {}, {}};
      for (int i = 0; i < 3; ++i) {
        h.max_error_m[i] = l.count > 0 ? l.max_error[i] : NAN;
        h.rms_error_m[i] = l.count > 0 ? std::sqrt(l.sum_squared[i] / static_cast<double>(l.count)) : NAN;
      }
      levels.push_back(h);
    }
    f.hover = levels;
  }
  if (arrival_) f.arrival = arrival_->Result();
  return f;
}

}  // namespace quadtune
