// The figures of `quadtune compare`: step responses and sine tracking per axis (paper Fig. 8), hover
// error against time in the fan wind with the wind levels marked (Fig. 13 / Table 4), and the distance
// to the target of the flight to (5, 5, 5) m (Fig. 11); the three controllers in each, in the paper's
// colours (DCLIPID blue, cascade PID green, PID red), setpoints dashed.
#pragma once

#include <string>
#include <vector>

#include "study/experiments.hpp"
#include "report/plot.hpp"

namespace quadtune {

struct NamedFigure {
  std::string stem{};  ///< file name without extension, e.g. "step_responses" (+ "_tuned")
  PlotFigure figure{};
};

/// The four figures of one result set; `label` (e.g. "bundled gains") goes into the titles, `suffix`
/// (e.g. "_tuned") into the stems.
std::vector<NamedFigure> CompareFigures(const std::vector<ControllerResults>& results, const std::string& airframe_name,
                                        const std::string& label, const std::string& suffix);

}  // namespace quadtune
