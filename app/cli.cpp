#include "app/cli.hpp"

#include <algorithm>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "app/analyze_command.hpp"
#include "app/compare_command.hpp"
#include "io/config_paths.hpp"
#include "io/manifest.hpp"
#include "app/export_command.hpp"
#include "app/identify_command.hpp"
#include "app/init_command.hpp"
#include "app/log_command.hpp"
#include "app/mpi_job.hpp"
#include "io/input_error.hpp"
#include "io/logs/flight_log.hpp"
#include "app/simulate_command.hpp"
#include "app/tune_command.hpp"
#include "app/validate_command.hpp"

namespace quadtune::app {
namespace {

struct Command {
  const char* name;
  const char* summary;
};

constexpr Command kCommands[] = {
    {"simulate", "fly a step, sine, waypoint or wind-hover scenario and measure it, or replay rotor commands"},
    {"tune", "search a controller family's gains for an airframe (NLopt); default: the bundled dclipid_paper problem"},
    {"compare", "the paper's experiments for pid, cascade and dclipid beside the paper's numbers (--tune: tuned first)"},
    {"analyze", "loop margins and frequency responses of gains on an airframe: Bode and Nyquist figures, L, S, T as CSV"},
    {"identify", "fit motor/ESC lag and delay from a thrust-stand or flight log (Ceres)"},
    {"export", "write gains as a PX4, ArduPilot, Betaflight or C parameter file"},
    {"log", "look into a flight log (PX4 ULog, ArduPilot DataFlash, blackbox CSV): info, csv, params, airframe"},
    {"validate", "how likely are gains to fail: Monte-Carlo over the dispersed airframes of a problem"},
    {"init", "write a tuning problem for an airframe and the firmware that will fly the gains (PX4, ArduPilot, Betaflight)"},
};

std::string CommandNames() {
  std::string names;
  for (const Command& c : kCommands) names += (names.empty() ? "" : ", ") + std::string(c.name);
  return names;
}

bool IsCommand(const std::string& name) {
  return std::any_of(std::begin(kCommands), std::end(kCommands), [&](const Command& c) { return name == c.name; });
}

std::string GeneralHelp() {
  std::string h =
      "quadtune: offline gain tuning for quadrotors. A fast deterministic closed-loop simulator of an airframe\n"
      "is the cost function for the gains of a cascade PID (PX4-structured), the paper's DCLIPID, or a plain PID.\n\n"
      "Usage: quadtune <command> [options]        (quadtune <command> --help: that command's options)\n\n"
      "Commands:\n";
  for (const Command& c : kCommands) {
    std::string name = c.name;
    name.resize(10, ' ');
    h += "  " + name + c.summary + "\n";
  }
  h += "\nExit codes: 0 ok, 1 bad input (a file; one line naming FILE:LINE), 2 usage, 3 run diverged,\n"
       "130 interrupted by Ctrl-C (143 by SIGTERM) with the best result so far written (tune).\n"
       "Bundled configs: " + BundledConfigDir().string() + " (override with QUADTUNE_CONFIG_DIR).\n";
  return h;
}

}  // namespace

int RunCli(int argc, const char* const* argv, std::ostream& out_stream, std::ostream& err_stream) {
  // Started by mpirun: rank 0 alone prints (every rank meets the same usage and input errors, so each
  // exits with the same code). Only validate and tune share their work out; the others run in one process.
  const MpiJob job;
  std::ostream silent(nullptr);
  std::ostream& out = job.rank() == 0 ? out_stream : silent;
  std::ostream& err = job.rank() == 0 ? err_stream : silent;
  std::vector<std::string> args;
  for (int i = 1; i < argc; ++i) args.emplace_back(argv[i]);
  if (args.empty()) {
    err << GeneralHelp();
    return kExitUsage;
  }
  const std::string command = args.front();
  if (command == "-h" || command == "--help" || command == "help") {
    out << GeneralHelp();
    return kExitOk;
  }
  if (command == "--version") {
    // CMake's PROJECT_VERSION, and the git describe of the last configure where there was one.
    out << "quadtune " << QuadtuneVersion();
    if (GitDescribe() != "unknown") out << " (git " << GitDescribe() << ")";
    out << "\n";
    return kExitOk;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  try {
    if (!job.unusable().empty()) throw UsageError(job.unusable());
    if (job.ranks() > 1 && command != "validate" && command != "tune") {
      throw UsageError("only validate and tune run over several MPI processes; found " + std::to_string(job.ranks()) +
                       " (run " + command + " without mpirun, or with -np 1)");
    }
    if (command == "simulate") return RunSimulate(rest, out, err);
    if (command == "tune") return RunTune(rest, out, err, job);
    if (command == "identify") return RunIdentify(rest, out, err);
    if (command == "export") return RunExport(rest, out, err);
    if (command == "compare") return RunCompare(rest, out, err);
    if (command == "log") return RunLog(rest, std::cin, out, err);
    if (command == "init") return RunInit(rest, out, err);
    if (command == "validate") return RunValidate(rest, out, err, job);
    if (command == "analyze") return RunAnalyze(rest, out, err);
    throw UsageError("expected a command (" + CommandNames() + "), found " + Quoted(command));
  } catch (const UsageError& e) {
    err << "quadtune " << (command.starts_with("-") ? "" : command + " ") << "usage: " << e.what() << " (see quadtune "
        << (IsCommand(command) ? command + " " : "") << "--help)\n";
    return kExitUsage;
  } catch (const InputError& e) {
    err << e.what() << "\n";
    return kExitBadInput;
  } catch (const logs::LogFormatError& e) {
    err << OneLine(e.what()) << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    err << "quadtune " << command << ": error: " << OneLine(e.what()) << "\n";
    return kExitBadInput;
  }
}

}  // namespace quadtune::app
