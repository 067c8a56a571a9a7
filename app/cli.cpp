#include "app/cli.hpp"

#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "app/compare_command.hpp"
#include "io/config_paths.hpp"
#include "io/manifest.hpp"
#include "app/export_command.hpp"
#include "app/identify_command.hpp"
#include "app/log_command.hpp"
#include "io/input_error.hpp"
#include "io/logs/flight_log.hpp"
#include "app/simulate_command.hpp"
#include "app/tune_command.hpp"

namespace quadtune::app {
namespace {

struct Command {
  const char* name;
  const char* summary;
  bool available;
};

constexpr Command kCommands[] = {
    {"simulate", "fly a step, sine, waypoint or wind-hover scenario and measure it, or replay rotor commands", true},
    {"tune", "search a controller family's gains for an airframe (NLopt); default: the bundled dclipid_paper problem", true},
    {"compare", "the paper's experiments for pid, cascade and dclipid beside the paper's numbers (--tune: tuned first)", true},
    {"identify", "fit motor/ESC lag and delay from a thrust-stand or flight log (Ceres)", true},
    {"export", "write gains as a PX4, ArduPilot, Betaflight or C parameter file", true},
    {"log", "look into a flight log (PX4 ULog, ArduPilot DataFlash, blackbox CSV): info, csv, params, airframe", true},
};

std::string GeneralHelp() {
  std::string h =
      "quadtune: offline gain tuning for quadrotors. A fast deterministic closed-loop simulator of an airframe\n"
      "is the cost function for the gains of a cascade PID (PX4-structured), the paper's DCLIPID, or a plain PID.\n\n"
      "Usage: quadtune <command> [options]        (quadtune <command> --help: that command's options)\n\n"
      "Commands:\n";
  for (const Command& c : kCommands) {
    std::string name = c.name;
    name.resize(10, ' ');
    h += "  " + name + c.summary + (c.available ? "" : " [not available yet]") + "\n";
  }
  h += "\nExit codes: 0 ok, 1 bad input (a file; one line naming FILE:LINE), 2 usage, 3 run diverged,\n"
       "130 interrupted by Ctrl-C with the best result so far written (tune).\n"
       "Bundled configs: " + BundledConfigDir().string() + " (override with QUADTUNE_CONFIG_DIR).\n";
  return h;
}

}  // namespace

int RunCli(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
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
    if (command == "simulate") return RunSimulate(rest, out, err);
    if (command == "tune") return RunTune(rest, out, err);
    if (command == "identify") return RunIdentify(rest, out, err);
    if (command == "export") return RunExport(rest, out, err);
    if (command == "compare") return RunCompare(rest, out, err);
    if (command == "log") return RunLog(rest, std::cin, out, err);
    for (const Command& c : kCommands) {
      if (command == c.name) {
        err << "quadtune " << command << ": not available yet (" << c.summary << "); available now: simulate, tune, compare, identify\n";
        return kExitUsage;
      }
    }
    throw UsageError("expected a command (simulate, tune, compare, identify, export, log), found " + Quoted(command));
  } catch (const UsageError& e) {
    err << "quadtune " << (command.starts_with("-") ? "" : command + " ") << "usage: " << e.what() << " (see quadtune "
        << (command == "simulate" || command == "tune" || command == "compare" || command == "identify" || command == "export" || command == "log" ? command + " " : "") << "--help)\n";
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
