// `quadtune identify`: fit the motor/ESC model (T_m, delay, throttle map) to a thrust-stand or flight
// log and write the airframe motor section, per-step plots and a report (docs/architecture.md
// "Command-line contract").
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "io/json_writer.hpp"
#include "optimize/motor_identification.hpp"

namespace quadtune::app {

/// The options after "identify". Returns kExitOk; throws UsageError for a bad command line and
/// InputError for a bad file (including a log with fewer than two steps or no usable step).
int RunIdentify(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

/// `identify --vehicle` (app/identify_vehicle_command.cpp): the whole vehicle from a flight log, an airframe
/// file, the check by replay. RunIdentify hands the arguments over when they hold --vehicle.
int RunIdentifyVehicle(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

/// {"value", "standard_error", "ci95": [lo, hi]} (nulls without an interval) under `key`.
void JsonEstimate(JsonWriter& j, const char* key, const Estimate& e);

/// The text of `quadtune identify --help`.
std::string IdentifyHelp();

}  // namespace quadtune::app
