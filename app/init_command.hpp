// `quadtune init`: a documented tuning problem for an airframe and the firmware that will fly the gains,
// which `quadtune tune --problem` runs at once (start gains from the firmware's defaults or the vehicle's
// parameters, scenarios, spread, margin limits, the firmware's ranges and ties, a budget).
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace quadtune::app {

/// The arguments after "init". Throws UsageError for a bad command line and InputError for a bad file.
int RunInit(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

/// The text of `quadtune init --help`.
std::string InitHelp();

}  // namespace quadtune::app
