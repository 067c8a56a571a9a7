// `quadtune validate`: Monte-Carlo validation of a gain set over the dispersed airframes of a problem
// (optimize/validation), with the failure probability and its exact interval, percentiles, what drives
// the failures and the worst cases, each replayable alone.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace quadtune::app {

/// The arguments after "validate". Throws UsageError for a bad command line and InputError for a bad file.
int RunValidate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

/// The text of `quadtune validate --help`.
std::string ValidateHelp();

}  // namespace quadtune::app
