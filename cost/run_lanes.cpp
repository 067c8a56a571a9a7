#include "cost/run_lanes.hpp"

#include <array>
#include <cstdint>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include "core/cascade_lanes.hpp"
#include "core/environment.hpp"
#include "core/plant_lanes.hpp"

namespace quadtune {
namespace {

// What one lane's run keeps: RunScenario's locals and Simulate's.
struct LaneFlight {
  const Scenario* scenario;
  Airframe flown;
  Environment environment;
  ScenarioMeter meter;
  DivergenceCheck check;
  long steps;
  SimulationResult result;
  bool flying = true;
  std::array<std::array<std::uint64_t, 7>, 3> hsic_state_counts{};
};

}  // namespace

bool CanRunInLanes(const ControllerParams& params) {
  return std::visit(
      [](const auto& p) {
        if constexpr (std::is_same_v<std::decay_t<decltype(p)>, PidControllerParams>) {
          return false;
        } else {
          return CascadeLanes::Supports(p);
        }
      },
      params);
}

std::vector<ScenarioFigures> RunScenariosInLanes(std::span<const LaneRun> runs, const ControllerParams& params,
                                                 const SimulationOptions& options) {
  if (!CanRunInLanes(params)) throw std::invalid_argument("RunScenariosInLanes: no lane form for these parameters");
  if (runs.empty()) return {};
  if (runs.size() > static_cast<std::size_t>(kLanes)) throw std::invalid_argument("RunScenariosInLanes: more runs than lanes");
  const int used = static_cast<int>(runs.size());
  const double step_s = 1.0 / options.physics_rate_hz;
  std::vector<LaneFlight> flights;
  flights.reserve(static_cast<std::size_t>(kLanes));  // PlantLanes keeps pointers to `flown`
  for (int v = 0; v < kLanes; ++v) {
    // Unused lanes fly a copy of the first run; nothing of them is reported.
    const LaneRun& run = runs[static_cast<std::size_t>(v < used ? v : 0)];
    SimulationOptions lane_options = options;
    lane_options.duration_s = run.scenario->duration_s;
    Airframe flown = AirframeForScenario(*run.plant_airframe, *run.scenario);
    flights.push_back(LaneFlight{run.scenario, flown, Environment(run.scenario->environment, step_s),
                                 ScenarioMeter(*run.scenario, flown), DivergenceCheck(run.scenario->start_W_m, lane_options),
                                 StepCount(lane_options), SimulationResult{}, v < used, {}});
  }
  PlantLanes plant(flights[0].flown, step_s);
  const bool dclipid = std::holds_alternative<DclipidParams>(params);
  CascadeLanes controller = dclipid ? CascadeLanes(*runs[0].controller_model, std::get<DclipidParams>(params))
                                    : CascadeLanes(*runs[0].controller_model, std::get<CascadeParams>(params));
  for (int v = 0; v < kLanes; ++v) {
    LaneFlight& f = flights[static_cast<std::size_t>(v)];
    plant.ResetLaneToHover(v, f.flown, f.scenario->start_W_m);
    controller.SetLaneAirframe(v, *runs[static_cast<std::size_t>(v < used ? v : 0)].controller_model);
  }
  controller.Reset();
  const int physics_per_control = WholeRatio(options.physics_rate_hz, controller.update_rate_hz(), "physics rate / controller rate");

  // Simulate(), lane by lane where it does per-run work, the controller and the plant for all lanes at once.
  double command[4][kLanes];
  for (int v = 0; v < kLanes; ++v) {
    for (int i = 0; i < 4; ++i) command[i][v] = plant.states().rotor_speed_rad_s[i][v];
  }
  Setpoint setpoints[kLanes];
  Disturbance disturbances[kLanes];
  PlantState states[kLanes];  // each flying lane's true state at t
  auto park = [&](int v) {    // hover at the start, hover command: stays finite and cheap
    LaneFlight& f = flights[static_cast<std::size_t>(v)];
    if (f.flying && dclipid) f.hsic_state_counts = controller.HsicStateCounts(v);  // RunScenario's, at the end
    f.flying = false;
    plant.ResetLaneToHover(v, f.flown, f.scenario->start_W_m);
    controller.ParkLane(v);
    for (int i = 0; i < 4; ++i) command[i][v] = plant.states().rotor_speed_rad_s[i][v];
    setpoints[v] = Setpoint{.position_W_m = f.scenario->start_W_m};
    disturbances[v] = Disturbance{};
  };
  for (int v = 0; v < kLanes; ++v) states[v] = plant.LaneState(v);
  for (int v = used; v < kLanes; ++v) park(v);
  bool ideal_sensors = true;  // then the controllers see the plant's own lanes
  for (const LaneFlight& f : flights) ideal_sensors = ideal_sensors && f.scenario->environment.sensors.IsIdeal();
  LaneStates measured{};
  for (long k = 0;; ++k) {
    const double t = static_cast<double>(k) * step_s;
    const bool control_due = k % physics_per_control == 0;
    if (!ideal_sensors) measured = plant.states();
    for (int v = 0; v < kLanes; ++v) {
      LaneFlight& f = flights[static_cast<std::size_t>(v)];
      if (!f.flying) continue;
      setpoints[v] = f.scenario->At(t);
      if (ideal_sensors) continue;
      const PlantState& seen = f.environment.Measure(states[v]);  // every step: the sensor models keep history
      if (control_due) measured.SetLane(v, seen);
    }
    if (control_due) controller.Update(ideal_sensors ? plant.states() : measured, setpoints, command);
    bool any_flying = false;
    for (int v = 0; v < kLanes; ++v) {
      LaneFlight& f = flights[static_cast<std::size_t>(v)];
      if (!f.flying) continue;
      const Eigen::Vector4d lane_command(command[0][v], command[1][v], command[2][v], command[3][v]);
      f.meter.Add(Sample{t, states[v], setpoints[v], lane_command, nullptr});
      f.result.end_time_s = t;
      if (k == f.steps) {
        park(v);
        continue;
      }
      disturbances[v] = f.environment.Disturb(t);
      any_flying = true;
    }
    if (!any_flying) break;
    plant.Step(command, disturbances);
    for (int v = 0; v < kLanes; ++v) {
      LaneFlight& f = flights[static_cast<std::size_t>(v)];
      if (!f.flying) continue;
      states[v] = plant.LaneState(v);
      f.result.steps = k + 1;
      f.result.status = f.check(states[v]);
      if (f.result.status != SimulationStatus::kCompleted) park(v);
    }
  }
  std::vector<ScenarioFigures> figures;
  for (int v = 0; v < used; ++v) {
    const LaneFlight& f = flights[static_cast<std::size_t>(v)];
    figures.push_back(f.meter.Result(f.result));
    if (dclipid) figures.back().hsic_state_counts = f.hsic_state_counts;
  }
  return figures;
}

}  // namespace quadtune
