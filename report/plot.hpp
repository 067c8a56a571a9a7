// --plot: x, y, z position (and setpoint) against time in three panels, drawn by gnuplot
// (Debian package gnuplot-nox) as PNG (pngcairo) or SVG, chosen by the file extension; and several runs
// of one scenario overlaid (tune's initial vs tuned responses); and general stacked panels of curves
// (compare's figures).
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cost/position_series.hpp"
#include "io/output_file.hpp"

namespace quadtune {

/// A gnuplot single-quoted string: the only escape is '' for '.
std::string GnuplotQuoted(const std::string& text);

/// A scratch file in the system temp folder (data and scripts for gnuplot), removed when the guard goes.
class TempFile {
 public:
  /// Throws InputError if the temp folder is not writable.
  explicit TempFile(const char* stem);
  ~TempFile();
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// Runs gnuplot on `script_text`, which must draw into the temporary file of each of `outputs` (their
/// callers commit them). Throws InputError if gnuplot is not on PATH (naming `needed_for`, e.g.
/// "--plot"), fails (its first error line quoted) or leaves an output empty.
void RunGnuplot(const std::string& script_text, const std::vector<const OutputFile*>& outputs,
                const std::string& needed_for);

/// What `draw` writes into an .svg file, drawn into a scratch file that is removed again (the SVG text of a
/// figure for report.html, when the folder keeps it as PNG or not at all). Same errors as `draw`.
std::string SvgOf(const std::function<void(OutputFile&)>& draw);

/// The text a plot has written into `output`'s temporary file before Commit() (to inline a figure the
/// folder also keeps as .svg without drawing it twice).
std::string DrawnText(const OutputFile& output);

/// Throws UsageError unless `path` ends in .png or .svg.
void CheckPlotPath(const std::filesystem::path& path);

/// Writes the data to a temporary file and runs gnuplot into `output`'s temporary file (the caller
/// commits it). Throws InputError if gnuplot is missing or fails (its first error line is quoted).
void PlotTrajectory(const PositionSeries& series, const std::string& title, OutputFile& output);

struct LabelledSeries {
  std::string label;  ///< shown in the key, e.g. "initial gains"
  PositionSeries series;
};

/// Several runs of one scenario in the same three panels (x, y, z against time): the first run's
/// setpoint dashed, then each run's position (the last one drawn boldest). Same errors as PlotTrajectory.
void PlotRuns(const std::vector<LabelledSeries>& runs, const std::string& title, OutputFile& output);

/// One curve of a panel: y against x.
struct PlotCurve {
  std::string label{};            ///< key entry; "" = no key entry
  std::vector<double> x{}, y{};
  std::string colour{};           ///< "#rrggbb"; "" = gnuplot's next colour
  double width = 1.5;
  bool dashed = false;
  bool points = false;            ///< marks at the data points instead of a line (e.g. the critical point −1)
};

/// A vertical line across a panel at x, labelled at its top (e.g. "wind 2.5 m/s").
struct PlotMarker {
  double x = 0.0;
  std::string label{};
  double label_height = 0.96;  ///< where the label sits, as a fraction of the panel height
  bool label_left = false;     ///< the label ends at the line instead of starting there (near the right edge)
};

struct PlotPanel {
  std::string x_label{}, y_label{};  ///< with units, e.g. "time t [s]", "error |x - x_sp| [m]"
  std::vector<PlotCurve> curves{};
  std::vector<PlotMarker> markers{};
  std::optional<std::pair<double, double>> y_range{};  ///< default: autoscale
  std::optional<std::pair<double, double>> x_range{};  ///< default: autoscale
  std::string key_position = "top right";             ///< gnuplot key placement
  bool log_x = false;                                 ///< logarithmic x axis (Bode plots)
  bool equal_axes = false;                            ///< one unit is as long on x as on y (Nyquist plots)
};

struct PlotFigure {
  std::string title{};
  std::vector<PlotPanel> panels{};  ///< stacked top to bottom; with columns > 1 row by row, left to right
  int width_px = 1000;
  int height_px = 900;
  int columns = 1;  ///< panels per row
};

/// Draws `figure` into `output`'s temporary file (PNG or SVG by the target's extension). Same errors as
/// PlotTrajectory; throws std::invalid_argument for a figure without panels or a curve with x.size() != y.size().
void PlotPanels(const PlotFigure& figure, OutputFile& output);

}  // namespace quadtune
