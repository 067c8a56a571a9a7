// The command line: `quadtune <command> [options]` (docs/architecture.md "Command-line contract").
#pragma once

#include <ostream>

namespace quadtune::app {

/// Exit codes of every command.
enum ExitCode : int { kExitOk = 0, kExitBadInput = 1, kExitUsage = 2, kExitDiverged = 3 };

/// Runs the command line `argv[0..argc)` (argv[0] is the program name). Normal output goes to `out`,
/// errors (one line each) to `err`. Never throws; returns an ExitCode.
int RunCli(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace quadtune::app
