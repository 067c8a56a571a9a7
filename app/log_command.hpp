// `quadtune log`: look into a flight log (PX4 ULog, ArduPilot DataFlash, Betaflight blackbox CSV):
// what it holds (info), one topic as CSV (csv), its parameters (params), and a draft airframe file of
// what its parameters say about the vehicle (airframe).
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace quadtune::app {

/// The arguments after "log" (the verb first). Throws UsageError for a bad command line and
/// InputError / logs::LogFormatError for a bad file.
int RunLog(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err);

/// The text of `quadtune log --help`.
std::string LogHelp();

}  // namespace quadtune::app
