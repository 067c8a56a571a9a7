// `quadtune identify`: fit the motor/ESC model (T_m, delay, throttle map) to a thrust-stand or flight
// log and write the airframe motor section, per-step plots and a report (docs/architecture.md
// "Command-line contract").
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace quadtune::app {

/// The options after "identify". Returns kExitOk; throws UsageError for a bad command line and
/// InputError for a bad file (including a log with fewer than two steps or no usable step).
int RunIdentify(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

/// The text of `quadtune identify --help`.
std::string IdentifyHelp();

}  // namespace quadtune::app
