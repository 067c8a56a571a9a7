// Inner-loop steps (see step_response.hpp). The figures come from cost/metrics' StepMeter, the same
// definitions as the position steps of the scenarios (10–90 % rise, ±2 % settling, overshoot above the
// target), fed from the step sample on; only what StepMeter does not keep (the peak's time, the mean
// error at the end, the motor commands) is computed here.
#include "cost/step_response.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <variant>

namespace quadtune {
namespace {

std::string Shortest(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

}  // namespace

const char* InnerLoopName(InnerLoop loop) { return loop == InnerLoop::kRate ? "rate" : "attitude"; }

const char* InnerLoopUnit(InnerLoop loop) { return loop == InnerLoop::kRate ? "rad/s" : "rad"; }

const char* BodyAxisName(int axis) {
  static constexpr const char* kNames[] = {"roll", "pitch", "yaw"};
  return axis >= 0 && axis < 3 ? kNames[axis] : "?";
}

InnerLoopStepOptions InnerLoopStepOptions::For(InnerLoop loop, int axis, double physics_rate_hz) {
  InnerLoopStepOptions o;
  o.loop = loop;
  o.axis = axis;
  o.physics_rate_hz = physics_rate_hz;
  if (loop == InnerLoop::kAttitude) {
    o.amplitude = 10.0 * std::numbers::pi / 180.0;
    o.duration_s = 2.0;
  }
  return o;
}

void InnerLoopStepOptions::Validate() const {
  auto require = [](bool ok, const char* field, const std::string& expected, double found) {
    if (!ok) {
      throw std::invalid_argument(std::string("inner-loop step ") + field + ": expected " + expected + ", found " +
                                  Shortest(found));
    }
  };
  require(axis >= 0 && axis <= 2, "axis", "0 (roll), 1 (pitch) or 2 (yaw)", axis);
  require(std::isfinite(amplitude) && amplitude != 0.0, "amplitude", "a finite non-zero step", amplitude);
  require(std::isfinite(physics_rate_hz) && physics_rate_hz > 0.0, "physics_rate_hz", "a positive rate",
          physics_rate_hz);
  require(std::isfinite(step_time_s) && step_time_s >= 0.0, "step_time_s", "a time >= 0 s", step_time_s);
  require(std::isfinite(duration_s) && duration_s > step_time_s + 10.0 / physics_rate_hz, "duration_s",
          "a run longer than step_time_s = " + Shortest(step_time_s) + " s by at least 10 physics steps", duration_s);
  require(hover_position_W_m.allFinite(), "hover_position_W_m", "finite coordinates", hover_position_W_m.norm());
}

namespace internal {

double EulerAngleOf(const Eigen::Vector4d& q_WB, int axis) {
  const EulerAngles e = EulerFromQuaternion(q_WB);
  return axis == 0 ? e.roll_rad : axis == 1 ? e.pitch_rad : e.yaw_rad;
}

void MeasureInnerLoopStep(InnerLoopStepResponse& r, std::size_t step_index) {
  const std::size_t n = r.time_s.size();
  if (step_index >= n) return;  // diverged before the step: nothing to measure
  StepMeter meter(0.0, r.options.amplitude);
  const double sign = r.options.amplitude > 0.0 ? 1.0 : -1.0;
  double peak = -std::numeric_limits<double>::infinity();
  long saturated = 0;
  r.max_command_fraction = 0.0;
  r.min_command_fraction = std::numeric_limits<double>::infinity();
  for (std::size_t k = step_index; k < n; ++k) {
    meter.Add(r.time_s[k], r.response[k]);
    if (sign * r.response[k] > peak) {
      peak = sign * r.response[k];
      r.peak_time_s = r.time_s[k];
    }
    saturated += r.saturated[k] ? 1 : 0;
    r.max_command_fraction = std::max(r.max_command_fraction, r.command_rad_s[k].maxCoeff() / r.speed_max_rad_s);
    r.min_command_fraction = std::min(r.min_command_fraction, r.command_rad_s[k].minCoeff() / r.speed_max_rad_s);
  }
  r.metrics = meter.Result();
  r.rise_start_s = meter.rise_start_s();
  r.rise_end_s = meter.rise_end_s();
  r.saturated_fraction = static_cast<double>(saturated) / static_cast<double>(n - step_index);
  // The last 10 % of the time after the step (at least the last sample).
  const double from = r.time_s.back() - 0.1 * (r.time_s.back() - r.time_s[step_index]);
  double sum = 0.0;
  long count = 0;
  for (std::size_t k = n; k-- > step_index && (r.time_s[k] >= from || count == 0);) {
    sum += r.setpoint[k] - r.response[k];
    ++count;
  }
  r.steady_state_error = sum / static_cast<double>(count);
}

}  // namespace internal

InnerLoopStepResponse InnerLoopStep(const Airframe& airframe, const ControllerParams& params,
                                    const InnerLoopStepOptions& options) {
  return WithController(airframe, params, [&](auto& controller) { return InnerLoopStepOfController(airframe, controller, options); });
}

InnerLoopStepSet InnerLoopSteps(const Airframe& airframe, const ControllerParams& params, double physics_rate_hz) {
  InnerLoopStepSet set;
  if (!std::holds_alternative<PidControllerParams>(params)) {
    set.rate.emplace();
    for (int axis = 0; axis < 3; ++axis) {
      (*set.rate)[axis] = InnerLoopStep(airframe, params, InnerLoopStepOptions::For(InnerLoop::kRate, axis, physics_rate_hz));
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    set.attitude[axis] = InnerLoopStep(airframe, params, InnerLoopStepOptions::For(InnerLoop::kAttitude, axis, physics_rate_hz));
  }
  return set;
}

}  // namespace quadtune
