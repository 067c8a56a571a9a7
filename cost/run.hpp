// Runs one scenario with one controller and measures it: the unit every command and the objective are
// built from.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/airframe.hpp"
#include "core/controller_family.hpp"
#include "core/cascade_controller.hpp"
#include "core/dclipid_controller.hpp"
#include "core/pid_controller.hpp"
#include "core/plant.hpp"
#include "core/simulator.hpp"
#include "cost/metrics.hpp"
#include "cost/scenario.hpp"

namespace quadtune {

struct ScenarioFigures {
  SimulationResult result;
  std::optional<std::array<StepMetrics, 3>> step;  ///< x, y, z (step and waypoint scenarios; NaN on unstepped axes)
  std::optional<std::array<SineMetrics, 3>> sine;  ///< x, y, z (sine scenarios)
  std::optional<std::vector<HoverLevelMetrics>> hover;  ///< per wind level (hover scenarios)
  std::optional<ArrivalMetrics> arrival;                ///< waypoint scenarios
  double saturated_fraction = 0.0;  ///< fraction of samples with at least one motor command at a limit
  double control_effort_rad_s = 0.0;  ///< RMS over samples and rotors of Ω_cmd − Ω_hover
  /// DCLIPID only: how often each HSIC state λ1..λ7 was active, per body axis (roll, pitch, yaw).
  std::optional<std::array<std::array<std::uint64_t, 7>, 3>> hsic_state_counts;
};

/// Measures a run sample by sample (O(1) memory): the metrics of the scenario's kind plus saturation
/// and control effort.
class ScenarioMeter {
 public:
  ScenarioMeter(const Scenario& scenario, const Airframe& flown);
  void Add(const Sample& sample);
  [[nodiscard]] ScenarioFigures Result(const SimulationResult& result) const;

 private:
  struct LevelAccumulator {
    double start_s, end_s;
    double max_error[3] = {0, 0, 0}, sum_squared[3] = {0, 0, 0};
    long count = 0;
  };
  Scenario scenario_;
  std::vector<StepMeter> step_;
  std::vector<SineMeter> sine_;
  std::vector<LevelAccumulator> levels_;
  std::optional<ArrivalMeter> arrival_;
  double speed_min_, speed_max_, hover_speed_;
  long samples_ = 0, saturated_ = 0;
  double effort_sum_squared_ = 0.0;
};

/// Flies `scenario`: the plant is `plant_airframe` (with the scenario's drag if it has none), the
/// controller is built for `controller_model` (they differ when robustness spreads perturb the plant).
/// `observe(const Sample&)` additionally sees every row (e.g. to write a trajectory).
template <class Observer>
ScenarioFigures RunScenario(const Airframe& plant_airframe, const Airframe& controller_model,
                            const ControllerParams& params, const Scenario& scenario, SimulationOptions options,
                            Observer&& observe) {
  options.duration_s = scenario.duration_s;
  const double step_s = 1.0 / options.physics_rate_hz;
  const Airframe flown = AirframeForScenario(plant_airframe, scenario);
  Plant plant(flown, step_s);
  plant.ResetToHover(scenario.start_W_m);
  Environment environment(scenario.environment, step_s);
  ScenarioMeter meter(scenario, flown);
  auto record = [&](const Sample& s) {
    meter.Add(s);
    observe(s);
  };
  auto setpoint_at = [&](double t) { return scenario.At(t); };
  return WithController(controller_model, params, [&](auto& controller) {
    const SimulationResult result = Simulate(plant, controller, setpoint_at, environment, options, record);
    ScenarioFigures figures = meter.Result(result);
    if constexpr (std::is_same_v<std::decay_t<decltype(controller)>, DclipidController>) {
      figures.hsic_state_counts.emplace();
      for (int axis = 0; axis < 3; ++axis) (*figures.hsic_state_counts)[axis] = controller.hsic(axis).state_counts();
    }
    return figures;
  });
}

template <class Observer>
ScenarioFigures RunScenario(const Airframe& airframe, const ControllerParams& params, const Scenario& scenario,
                            const SimulationOptions& options, Observer&& observe) {
  return RunScenario(airframe, airframe, params, scenario, options, observe);
}

inline ScenarioFigures RunScenario(const Airframe& airframe, const ControllerParams& params,
                                   const Scenario& scenario, const SimulationOptions& options = {}) {
  return RunScenario(airframe, airframe, params, scenario, options, [](const Sample&) {});
}

}  // namespace quadtune
