// The numbers the paper reports for its experiments (Zhang et al. 2024, CSSE 48(6); the table of
// docs/experiments.md §4.3, taken from the paper's text because its figures are not
// available), as data: each number with the figure or table it comes from, so that `compare` can print
// it beside the simulated value and a test can check it against the document.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

namespace quadtune {

/// One reported figure. A range ("error fluctuation between 0.1 and 0.3 m") has low < high; a single
/// value has low == high; a qualitative report ("starting to shake, drone landing") has no value.
struct PaperNumber {
  std::string_view experiment;  ///< "step", "sine", "waypoint", "hover"
  /// step: rise_time_s, overshoot_percent, oscillation_count; sine: delay_s, max_error_m;
  /// waypoint: arrival_time_s, error_band_m, error_reduction_m; hover: max_error_level1_m,
  /// max_error_level2_m, max_error_level3_m, oscillation_amplitude_level1_m, oscillation_amplitude_level2_m
  std::string_view metric;
  std::string_view axis;    ///< "x", "y", "z", or "" for a figure of the whole vehicle
  std::string_view family;  ///< "dclipid", "cascade" or "pid" (the paper's "conventional PID")
  std::optional<double> low;
  std::optional<double> high;
  bool diverged = false;  ///< the paper reports the run as shaking / landing / diverging
  /// The figure as the paper prints it, in the metric's unit ("0.70", "0.1-0.3"), or its words for a
  /// qualitative report ("starting to shake, drone landing").
  std::string_view text;
  std::string_view source;  ///< e.g. "Fig. 8a (Sec. 5 text)", "Table 4 (Sec. 6.3)"
  std::string_view remark{};  ///< what the paper adds, e.g. "y starts to diverge"
};

/// Every number of docs/experiments.md §4.3, in the table's order.
const std::vector<PaperNumber>& PaperNumbers();

/// The entry for (experiment, metric, axis, family), or null when the paper reports nothing there.
const PaperNumber* FindPaperNumber(std::string_view experiment, std::string_view metric, std::string_view axis,
                                   std::string_view family);

}  // namespace quadtune
