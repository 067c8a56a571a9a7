// `quadtune analyze`: the loop margins of a set of gains and the frequency responses behind them (L, S, T per
// loop as CSV, Bode and Nyquist figures).
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace quadtune::app {

/// The options after "analyze". Returns kExitOk; throws UsageError for a bad command line and InputError
/// for a bad file.
int RunAnalyze(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

/// The text of `quadtune analyze --help`.
std::string AnalyzeHelp();

}  // namespace quadtune::app
