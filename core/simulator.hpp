// Closed-loop simulation: a controller (at its innermost loop rate, zero-order hold in between) drives
// the plant (at the physics rate) along a setpoint trajectory. Divergence ends the run with a status,
// never an exception. Templated on the controller and the observer so that the hot loop has no
// virtual calls and no allocation.
#pragma once

#include <cmath>
#include <string_view>

#include <Eigen/Core>

#include "core/control_common.hpp"
#include "core/environment.hpp"
#include "core/plant.hpp"

namespace quadtune {

struct SimulationOptions {
  double duration_s = 10.0;
  double physics_rate_hz = 1000.0;
  // Divergence limits: beyond any of these the run stops.
  double max_distance_m = 100.0;        ///< |position − start| (docs/model.md §1.6)
  double max_body_rate_rad_s = 100.0;   ///< |ω| (≈ 5700 °/s)
  double max_tilt_rad = M_PI / 2.0;     ///< angle between z_B and z_W; π/2 = flipped over; π disables
};

enum class SimulationStatus { kCompleted, kNonFinite, kPositionRunaway, kRateRunaway, kTiltRunaway };
std::string_view ToString(SimulationStatus status);

struct SimulationResult {
  SimulationStatus status = SimulationStatus::kCompleted;
  double end_time_s = 0.0;  ///< time of the last valid state
  long steps = 0;           ///< physics steps taken
  [[nodiscard]] bool diverged() const { return status != SimulationStatus::kCompleted; }
};

/// One row of a run: the state at t, the setpoint and the command issued at t (which reaches the
/// motors after the delay). Rows are k = 0..N for N physics steps, as in the golden trajectory.
struct Sample {
  double time_s;
  const PlantState& state;
  const Setpoint& setpoint;
  const Eigen::Vector4d& command_rad_s;
  const ControllerTelemetry* telemetry = nullptr;  ///< the controller's inner setpoints; null in replays
};

/// Divergence check against the limits of the options (start position `origin_W_m`).
class DivergenceCheck {
 public:
  DivergenceCheck(const Eigen::Vector3d& origin_W_m, const SimulationOptions& options);
  [[nodiscard]] SimulationStatus operator()(const PlantState& state) const;

 private:
  Eigen::Vector3d origin_W_m_;
  double max_distance_squared_, max_rate_squared_, min_tilt_cosine_;
};

/// One-off form of DivergenceCheck.
SimulationStatus CheckState(const PlantState& state, const Eigen::Vector3d& origin_W_m,
                            const SimulationOptions& options);

/// Number of physics steps for the options (duration rounded to whole steps).
long StepCount(const SimulationOptions& options);

/// Runs `controller` on `plant` from the plant's current state, in `environment` (wind, sensors).
/// `setpoint_at(t)` returns the Setpoint; `observe(const Sample&)` sees every row (true state).
template <class Controller, class SetpointFn, class Observer>
SimulationResult Simulate(Plant& plant, Controller& controller, SetpointFn&& setpoint_at, Environment& environment,
                          const SimulationOptions& options, Observer&& observe) {
  const long steps = StepCount(options);
  const int physics_per_control =
      WholeRatio(options.physics_rate_hz, controller.update_rate_hz(), "physics rate / controller rate");
  const double h = 1.0 / options.physics_rate_hz;
  const DivergenceCheck check(plant.state().position_W_m, options);
  Eigen::Vector4d command = plant.state().rotor_speed_rad_s;
  SimulationResult result;
  for (long k = 0;; ++k) {
    const double t = static_cast<double>(k) * h;
    const Setpoint setpoint = setpoint_at(t);
    const PlantState& measured = environment.Measure(plant.state());
    if (k % physics_per_control == 0) command = controller.Update(measured, setpoint);
    observe(Sample{t, plant.state(), setpoint, command, &controller.telemetry()});
    result.end_time_s = t;
    if (k == steps) break;
    plant.Step(command, environment.Disturb(t));
    result.steps = k + 1;
    result.status = check(plant.state());
    if (result.status != SimulationStatus::kCompleted) break;
  }
  return result;
}

/// The same in the paper's idealised world: no wind, perfect sensors.
template <class Controller, class SetpointFn, class Observer>
SimulationResult Simulate(Plant& plant, Controller& controller, SetpointFn&& setpoint_at,
                          const SimulationOptions& options, Observer&& observe) {
  Environment ideal(EnvironmentParams{}, 1.0 / options.physics_rate_hz);
  return Simulate(plant, controller, setpoint_at, ideal, options, observe);
}

}  // namespace quadtune
