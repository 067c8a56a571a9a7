// What `quadtune tune` reports: the before/after figures of every scenario (printed table and
// before_after.csv) and the run summary (summary.json, and --json on stdout).
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "cost/objective.hpp"
#include "cost/problem.hpp"
#include "optimize/tuned_check.hpp"
#include "optimize/tuner.hpp"

namespace quadtune {

/// One figure of one scenario for the initial and the tuned gains (NaN: not reached).
struct MetricRow {
  std::string scenario;
  std::string metric;  ///< e.g. "rise_time_s", "level2.max_error_m"
  std::string axis;    ///< "x", "y", "z", or "" for a figure of the whole run
  std::string unit;
  double initial = 0.0;
  double tuned = 0.0;
  bool lower_is_better = true;
};

/// Every figure of `scenario` flown with both gains: the run's cost (unweighted, as the objective
/// counts it), status, then per axis the figures of its kind, then saturation and control effort.
std::vector<MetricRow> CompareFigures(const Scenario& scenario, const ScenarioFigures& initial,
                                      const ScenarioFigures& tuned, const HardLimits& limits);

/// scenario,metric,axis,unit,initial,tuned (numbers exact; empty cells for NaN).
std::string BeforeAfterCsv(const std::vector<MetricRow>& rows);
void PrintBeforeAfter(std::ostream& out, const std::vector<MetricRow>& rows);

/// A tuned (or tied) parameter in file units (degrees for _deg keys).
struct ParameterRow {
  std::string name;
  std::string unit;
  double lower = 0.0, upper = 0.0;  ///< search bounds (NaN for a tied follower)
  bool log_scale = false;
  double initial = 0.0, tuned = 0.0;
  std::string leader;  ///< non-empty for a tied follower
};
std::vector<ParameterRow> ParameterRows(const Objective& objective, const TunerSummary& summary);

/// Rows of the full-sweep margins, initial vs tuned: scenario = the loop ("rate_roll", "position_z"),
/// metric gain_margin_db, phase_margin_deg, peak_sensitivity_db, delay_margin_s (NaN: not measured).
std::vector<MetricRow> MarginRows(const MarginCheck& check);
/// "margin limits (full sweep …): met / NOT MET: …" lines for the report.
void PrintMarginCheck(std::ostream& out, const MarginCheck& check);

/// Everything summary.json holds beside the TunerSummary.
/// One firmware parameter of the initial and the tuned gains, as `quadtune export` would write it.
struct FirmwareRow {
  std::string name, unit;
  double initial = 0.0, tuned = 0.0;
  double min = 0.0, max = 0.0;  ///< the firmware's documented range
};

struct TuneReport {
  std::string problem_name, problem_file, description;
  std::string firmware = "none";      ///< the problem's firmware key (px4, ardupilot, betaflight, none)
  std::vector<FirmwareRow> firmware_values;  ///< every parameter export writes, when firmware is not none
  std::string airframe_name, airframe_file;
  std::string family, initial_gains_file;
  TunerOptions options;  ///< as used (budgets, algorithms, seeds, threads)
  bool resumed = false;
  int resumed_evaluations = 0;  ///< rows read from the checkpoint
  bool interrupted = false;
  double initial_gains_cost = 0.0;  ///< the bundled gains as given (the search may start clamped into bounds)
  /// The tuned gains on every run of the problem and the margin limits on the full sweep (CheckTunedGains).
  TunedGainsCheck check;
  std::vector<ParameterRow> parameters;
  std::vector<MetricRow> before_after;
  std::string out_dir;
  std::vector<std::string> outputs;  ///< file names written in out_dir
  std::vector<std::string> notes;
};

/// The firmware's values of the initial and the tuned gains (the rows whose value changed), with ranges.
void PrintFirmwareValues(std::ostream& out, const std::string& firmware, const std::vector<FirmwareRow>& rows);

/// "converged", "max_evaluations", "max_time", "stopped", "skipped" or "failure".
std::string TerminationCode(TerminationReason reason);
/// One JSON object (no newline).
void WriteSummaryJson(std::ostream& out, const TuneReport& report, const TunerSummary& summary);

}  // namespace quadtune
