// The figures of `quadtune compare`: step responses and sine tracking per axis (paper Fig. 8), hover
// error against time in the fan wind with the wind levels marked (Fig. 13 / Table 4), and the distance
// to the target of the flight to (5, 5, 5) m (Fig. 11), and Bode and Nyquist figures of every loop; the three controllers in each, in the paper's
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

/// The figures of one result set: the four of the experiments, then Bode and Nyquist of every loop
/// (bode_rate_roll, nyquist_rate_roll, …; report/frequency_plots) with the controllers overlaid; `label` (e.g. "bundled gains") goes into the titles, `suffix`
/// (e.g. "_tuned") into the stems.
std::vector<NamedFigure> CompareFigures(const std::vector<ControllerResults>& results, const std::string& airframe_name,
                                        const std::string& label, const std::string& suffix);

/// frequency_response.csv of compare: every dwell of every loop of every controller (report/frequency_plots).
std::string CompareFrequencyResponseCsv(const std::vector<ControllerResults>& results);

}  // namespace quadtune
