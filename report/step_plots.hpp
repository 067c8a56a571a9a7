// Inner-loop step figures (cost/step_response): for one loop (rate or attitude) the roll, pitch and yaw
// steps side by side — setpoint dashed, response, the ±2 % settling band, rise (10 %, 90 %), peak and
// settling marked, the figures in the key — and under each the four motor commands as a fraction of
// Ω_max with the limits. Several labelled runs overlay (tune's initial and tuned gains, compare's
// controllers); the markers are then left out and the key carries each run's figures.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "cost/step_response.hpp"
#include "io/output_file.hpp"
#include "report/plot.hpp"

namespace quadtune {

/// One run's steps of one loop, roll, pitch and yaw.
struct LabelledInnerLoopSteps {
  std::string label{};   ///< key entry, e.g. "tuned gains", "cascade"
  std::string colour{};  ///< "#rrggbb"; "" = by position in the list
  std::array<InnerLoopStepResponse, 3> axes{};
};

/// The figure of `runs` (same loop in all; at least one). Throws std::invalid_argument otherwise.
[[nodiscard]] PlotFigure InnerLoopStepFigure(const std::vector<LabelledInnerLoopSteps>& runs, const std::string& title);

/// Draws InnerLoopStepFigure into `output`'s temporary file (the caller commits it); errors as PlotPanels.
void PlotInnerLoopSteps(const std::vector<LabelledInnerLoopSteps>& runs, const std::string& title, OutputFile& output);

/// One line of figures, e.g. "rise 0.109 s, overshoot 0.0 %, settled 0.196 s, ss error 1.2e-04 rad/s, at a limit 0 %".
[[nodiscard]] std::string InnerLoopStepBrief(const InnerLoopStepResponse& step);

}  // namespace quadtune
