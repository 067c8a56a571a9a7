// What `simulate` reports: a short human table (stdout, or stderr with --json) and one JSON object.
#pragma once

#include <ostream>
#include <string>

#include "core/plant.hpp"
#include "core/simulator.hpp"
#include "cost/run.hpp"
#include "cost/step_response.hpp"

namespace quadtune {

/// What was run and where its outputs went ("" for an output not asked for).
struct RunInfo {
  std::string airframe_name;
  std::string airframe_file;
  std::string family;        ///< closed loop only
  std::string gains_file;    ///< closed loop only
  std::string scenario;      ///< closed loop only
  double duration_s = 0.0;   ///< closed loop only
  std::string commands_file; ///< replay only
  double step_s = 0.0;       ///< physics step [s]
  long rows = 0;             ///< trajectory rows (samples) seen
  std::string out_file;
  std::string plot_file;
  std::string rate_plot_file;      ///< --plot's inner-loop step figures (closed loop; none for pid's rate)
  std::string attitude_plot_file;
};

/// "completed", "non_finite", "position_runaway", "rate_runaway" or "tilt_runaway".
std::string StatusCode(SimulationStatus status);

/// `steps`: the inner-loop step responses of the same controller, or null for none.
void PrintScenarioText(std::ostream& out, const RunInfo& info, const ScenarioFigures& figures,
                       const InnerLoopStepSet* steps = nullptr);
void PrintScenarioJson(std::ostream& out, const RunInfo& info, const ScenarioFigures& figures,
                       const InnerLoopStepSet* steps = nullptr);

void PrintReplayText(std::ostream& out, const RunInfo& info, const SimulationResult& result,
                     const PlantState& end_state);
void PrintReplayJson(std::ostream& out, const RunInfo& info, const SimulationResult& result,
                     const PlantState& end_state);

}  // namespace quadtune
