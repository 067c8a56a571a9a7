// Inner-loop step responses: the rate loop (acro-like) or the attitude loop (angle-mode-like) of one body
// axis stepped from hover, with the motor commands, measured with the step metrics of cost/metrics.
//
// The step goes through LoopInjection's setpoint overrides (core/control_common.hpp): the rate override
// replaces the attitude loop's output, the attitude override the roll/pitch/yaw setpoints; the position
// and velocity loops keep running, so the thrust holds altitude (and compensates the tilt) as in flight.
// The other two axes are held at 0 by the same override. The run is the plant from exact hover, no wind,
// perfect sensors, the controller's own loop rates.
#pragma once

#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "core/airframe.hpp"
#include "core/controller_family.hpp"
#include "core/plant.hpp"
#include "core/simulator.hpp"
#include "cost/metrics.hpp"

namespace quadtune {

enum class InnerLoop { kRate, kAttitude };

/// "rate" or "attitude".
[[nodiscard]] const char* InnerLoopName(InnerLoop loop);
/// "rad/s" (rate) or "rad" (attitude).
[[nodiscard]] const char* InnerLoopUnit(InnerLoop loop);
/// "roll", "pitch", "yaw".
[[nodiscard]] const char* BodyAxisName(int axis);

struct InnerLoopStepOptions {
  InnerLoop loop = InnerLoop::kRate;
  int axis = 0;                ///< 0 roll, 1 pitch, 2 yaw (body rate p, q, r; or Euler angle φ, θ, ψ)
  double amplitude = 1.0;      ///< step height [rad/s for the rate loop, rad for the attitude loop]
  double duration_s = 1.0;     ///< whole run, hover included [s]
  double step_time_s = 0.1;    ///< the setpoint steps from 0 to `amplitude` here [s]
  double physics_rate_hz = 1000.0;
  Eigen::Vector3d hover_position_W_m = Eigen::Vector3d::Zero();

  /// The defaults of a loop: rate 1 rad/s for 1 s, attitude 10° for 2 s, the step at 0.1 s.
  [[nodiscard]] static InnerLoopStepOptions For(InnerLoop loop, int axis, double physics_rate_hz = 1000.0);
  /// Throws std::invalid_argument naming the field, what was expected and what was found.
  void Validate() const;
};

/// One step: the samples (one per physics step, k = 0..N as in Simulate) and the figures.
struct InnerLoopStepResponse {
  InnerLoopStepOptions options;
  SimulationResult result;  ///< a diverged run keeps its samples up to the divergence

  std::vector<double> time_s;
  std::vector<double> setpoint;  ///< the stepped axis's setpoint [rad/s or rad]
  std::vector<double> response;  ///< measured body rate or ZYX Euler angle of that axis [rad/s or rad]
  std::vector<Eigen::Vector4d> command_rad_s;      ///< rotor speed commands Ω_cmd (held between updates)
  std::vector<Eigen::Vector4d> rotor_speed_rad_s;  ///< the rotors' speeds Ω (after the motor lag)
  std::vector<bool> saturated;                     ///< some command at Ω_min or Ω_max (as ScenarioMeter)
  double speed_min_rad_s = 0.0, speed_max_rad_s = 0.0;  ///< the airframe's limits

  /// From the step on, in the loop's units (rad/s or rad where the names say m): 10–90 % rise time,
  /// overshoot, settling into ±2 % of the step (from the step), final error |y(end) − target|.
  StepMetrics metrics{};
  double rise_start_s = NAN;   ///< absolute time of the 10 % crossing (NaN: not reached)
  double rise_end_s = NAN;     ///< absolute time of the 90 % crossing
  double peak_time_s = NAN;    ///< absolute time of the largest response after the step
  /// Mean of setpoint − response over the last 10 % of the time after the step (signed).
  double steady_state_error = NAN;
  double saturated_fraction = 0.0;  ///< of the samples from the step on
  double max_command_fraction = 0.0;  ///< largest Ω_cmd / Ω_max from the step on
  double min_command_fraction = 0.0;  ///< smallest Ω_cmd / Ω_max from the step on

  /// Ω_cmd,i / Ω_max of sample k.
  [[nodiscard]] double CommandFraction(std::size_t k, int motor) const { return command_rad_s[k][motor] / speed_max_rad_s; }
};

/// The three axes of both inner loops of one controller.
struct InnerLoopStepSet {
  std::optional<std::array<InnerLoopStepResponse, 3>> rate;  ///< none for pid (no rate loop)
  std::array<InnerLoopStepResponse, 3> attitude;
};

namespace internal {
/// ZYX Euler angle `axis` (0 roll, 1 pitch, 2 yaw) of q_WB [rad].
double EulerAngleOf(const Eigen::Vector4d& q_WB, int axis);
/// Fills the figures of `r` from its samples (the index of the step sample given).
void MeasureInnerLoopStep(InnerLoopStepResponse& r, std::size_t step_index);
}  // namespace internal

/// Steps `controller` (any of the simulator's controllers, PX4 and ArduPilot forms included; it is
/// Reset() first) on a plant of `airframe`. Throws std::invalid_argument for bad options, a physics rate
/// that is not a whole multiple of the controller's rate, and a rate step of the conventional PID (it
/// has no rate loop).
template <class Controller>
InnerLoopStepResponse InnerLoopStepOfController(const Airframe& airframe, Controller& controller,
                                                const InnerLoopStepOptions& options) {
  options.Validate();
  if constexpr (std::is_same_v<Controller, PidController>) {
    if (options.loop == InnerLoop::kRate) {
      throw std::invalid_argument("inner-loop step: the conventional PID (pid) has no rate loop to step");
    }
  }
  const double h = 1.0 / options.physics_rate_hz;
  const int physics_per_control =
      WholeRatio(options.physics_rate_hz, controller.update_rate_hz(), "inner-loop step: physics rate / controller rate");
  SimulationOptions simulation;
  simulation.duration_s = options.duration_s;
  simulation.physics_rate_hz = options.physics_rate_hz;
  const long steps = StepCount(simulation);
  const long step_index = std::lround(options.step_time_s * options.physics_rate_hz);

  Plant plant(airframe, h);
  plant.ResetToHover(options.hover_position_W_m);
  controller.Reset();
  const DivergenceCheck check(options.hover_position_W_m, simulation);
  const Setpoint setpoint{.position_W_m = options.hover_position_W_m, .yaw_rad = 0.0};
  LoopInjection injection;
  std::optional<Eigen::Vector3d>& target =
      options.loop == InnerLoop::kRate ? injection.rate_sp_B_rad_s : injection.attitude_sp_rad;
  target = Eigen::Vector3d::Zero();

  InnerLoopStepResponse r;
  r.options = options;
  r.speed_min_rad_s = airframe.motor.speed_min_rad_s;
  r.speed_max_rad_s = airframe.motor.speed_max_rad_s;
  const std::size_t n = static_cast<std::size_t>(steps + 1);
  r.time_s.reserve(n);
  r.setpoint.reserve(n);
  r.response.reserve(n);
  r.command_rad_s.reserve(n);
  r.rotor_speed_rad_s.reserve(n);
  r.saturated.reserve(n);
  Eigen::Vector4d command = plant.state().rotor_speed_rad_s;
  for (long k = 0;; ++k) {
    const double sp = k >= step_index ? options.amplitude : 0.0;
    (*target)[options.axis] = sp;
    const PlantState& state = plant.state();
    if (k % physics_per_control == 0) command = controller.Update(state, setpoint, injection);
    const double y = options.loop == InnerLoop::kRate ? state.rate_B_rad_s[options.axis]
                                                      : internal::EulerAngleOf(state.attitude_WB, options.axis);
    r.time_s.push_back(static_cast<double>(k) * h);
    r.setpoint.push_back(sp);
    r.response.push_back(y);
    r.command_rad_s.push_back(command);
    r.rotor_speed_rad_s.push_back(state.rotor_speed_rad_s);
    r.saturated.push_back((command.array() >= r.speed_max_rad_s).any() || (command.array() <= r.speed_min_rad_s).any());
    r.result.end_time_s = r.time_s.back();
    if (k == steps) break;
    plant.Step(command);
    r.result.steps = k + 1;
    r.result.status = check(plant.state());
    if (r.result.status != SimulationStatus::kCompleted) break;
  }
  internal::MeasureInnerLoopStep(r, static_cast<std::size_t>(step_index));
  return r;
}

/// The same for the controller of `params` (pid, cascade in any thrust form, DCLIPID).
[[nodiscard]] InnerLoopStepResponse InnerLoopStep(const Airframe& airframe, const ControllerParams& params,
                                                  const InnerLoopStepOptions& options);

/// Every axis of both loops with InnerLoopStepOptions::For's defaults (no rate loop for pid).
[[nodiscard]] InnerLoopStepSet InnerLoopSteps(const Airframe& airframe, const ControllerParams& params,
                                              double physics_rate_hz = 1000.0);

}  // namespace quadtune
