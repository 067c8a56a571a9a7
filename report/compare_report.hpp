// The text, CSV and JSON of `quadtune compare` beside its tables: the wind calibration, the raw
// figures of every run, the tuning of every family, and the paper's numbers with their sources.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "study/experiments.hpp"
#include "study/tune_controllers.hpp"
#include "io/json_writer.hpp"

namespace quadtune {

void PrintCalibration(std::ostream& out, const WindCalibration& calibration);
/// One loop's margins as a JSON object (figures, crossovers, dwells, the violations of `limits`, warnings).
void WriteLoopMarginsJson(JsonWriter& json, const LoopMargins& margins, const MarginLimits& limits = {});
/// drag_scale,max_error_x_m,max_error_y_m,max_error_z_m,diverged: every evaluation of the search.
std::string CalibrationCsv(const WindCalibration& calibration);
void WriteCalibrationJson(JsonWriter& json, const WindCalibration& calibration);

/// {family: {gains_file, step, sine, wind_hover, waypoint, margins}} with every figure of every run.
void WriteResultsJson(JsonWriter& json, const std::vector<ControllerResults>& results);

/// "parameters searched, budget, cost before -> after, evaluations, time, feasibility".
void PrintTuning(std::ostream& out, const FamilyTuning& tuning, const TunerOptions& options,
                 const std::string& gains_file);
void WriteTuningJson(JsonWriter& json, const FamilyTuning& tuning, const TunerOptions& options,
                     const std::string& gains_file);
/// family,parameters,tied,evaluations,initial_cost,best_cost,wall_time_s,feasible,termination,rule
std::string TuningCsv(const std::vector<FamilyTuning>& tunings);

/// [{experiment, metric, axis, family, low, high, diverged, text, source, remark}]
void WritePaperJson(JsonWriter& json);

}  // namespace quadtune
