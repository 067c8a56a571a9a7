// `quadtune tune`: tune the gains of a problem file (default: the bundled dclipid_paper problem) and
// write the tuned gains, the before/after figures, the plots, the summary and a run manifest.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace quadtune::app {

/// Exit codes of a run stopped by a signal whose best result so far was written (128 + the signal).
inline constexpr int kExitInterrupted = 130;  ///< stopped by SIGINT (Ctrl-C): 128 + 2
inline constexpr int kExitTerminated = 143;   ///< stopped by SIGTERM: 128 + 15, the best result written too

class MpiJob;

/// The options after "tune", in every process of `job` (mpirun -np K: each rank runs the same search and
/// flies its share of every evaluation; rank 0 alone prints and writes). Returns kExitOk, kExitDiverged (the tuned gains diverge in a scenario of
/// the problem; the outputs are still written), kExitInterrupted or kExitTerminated; throws UsageError for a bad command
/// line and InputError for a bad file.
int RunTune(const std::vector<std::string>& args, std::ostream& out, std::ostream& err, const MpiJob& job);

/// The text of `quadtune tune --help`.
std::string TuneHelp();

}  // namespace quadtune::app
