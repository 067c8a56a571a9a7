// Up to kLanes runs of one cascade or DCLIPID controller (the paper form) flown together as SIMD lanes
// (core/plant_lanes, core/cascade_lanes): what the objective does with the runs of one evaluation. Each
// run's figures are bit-identical to RunScenario's for that run (tests/cost/run_lanes_test.cpp); the lanes
// only make the batch faster. Runs may have different airframes, scenarios and durations: a lane whose
// run has ended (or diverged) is parked in hover until the longest run of the batch ends.
#pragma once

#include <span>
#include <vector>

#include "core/airframe.hpp"
#include "core/simulator.hpp"
#include "cost/run.hpp"
#include "cost/scenario.hpp"

namespace quadtune {

/// One run of a batch; the pointees must outlive the call.
struct LaneRun {
  const Airframe* plant_airframe;    ///< flown (with the scenario's drag if it has none, as RunScenario)
  const Airframe* controller_model;  ///< what the controller is built for
  const Scenario* scenario;
};

/// True when RunScenariosInLanes can fly `params` (cascade or DCLIPID in the paper thrust form).
bool CanRunInLanes(const ControllerParams& params);

/// The figures of each of `runs` (at most kLanes), as RunScenario(plant, model, params, scenario,
/// options) gives them. Throws what RunScenario would throw for any of the runs, and
/// std::invalid_argument when !CanRunInLanes(params).
std::vector<ScenarioFigures> RunScenariosInLanes(std::span<const LaneRun> runs, const ControllerParams& params,
                                                 const SimulationOptions& options);

}  // namespace quadtune
