// `quadtune validate`: Monte-Carlo validation of a gain set over the dispersed airframes of a problem
// (optimize/validation), with the failure probability and its exact interval, percentiles, what drives
// the failures and the worst cases, each replayable alone.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "app/mpi_job.hpp"

namespace quadtune::app {

/// The arguments after "validate". Throws UsageError for a bad command line and InputError for a bad file.
/// Over the K ranks of `job`, rank r flies its block of the cases; rank 0 gathers them in sample order
/// and alone prints and writes (the others return kExitOk, having printed and written nothing), with
/// the result of one process.
int RunValidate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err, const MpiJob& job);

/// The text of `quadtune validate --help`.
std::string ValidateHelp();

}  // namespace quadtune::app
