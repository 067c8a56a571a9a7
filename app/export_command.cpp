#include "app/export_command.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>

#include <boost/program_options.hpp>

#include "app/command_line.hpp"
#include "io/airframe_file.hpp"
#include "app/cli.hpp"
#include "firmware/ardupilot_file.hpp"
#include "firmware/ardupilot_form.hpp"
#include "firmware/betaflight_file.hpp"
#include "firmware/betaflight_form.hpp"
#include "firmware/c_file.hpp"
#include "firmware/c_form.hpp"
#include "firmware/current_parameters.hpp"
#include "firmware/px4_file.hpp"
#include "firmware/px4_form.hpp"
#include "io/gains_file.hpp"
#include "io/input_error.hpp"
#include "io/output_file.hpp"
#include "core/velocity_loop.hpp"

namespace po = boost::program_options;

namespace quadtune::app {
namespace {

po::options_description Options() {
  po::options_description d("Options", 110, 60);
  d.add_options()
      ("gains", po::value<std::string>()->value_name("G.yaml"),
       "gains file (required): cascade gains for px4, ardupilot and betaflight; dclipid gains for c.")
      ("airframe", po::value<std::string>()->value_name("A.yaml"),
       "airframe file (required): the conversions need its inertia, rotor geometry and spins, c_T, c_Q and "
       "rotor speed limits.")
      ("format", po::value<std::string>()->value_name("F"),
       "px4: QGroundControl .params (or --px4-style config); ardupilot: NAME,VALUE .param; betaflight: CLI "
       "set lines ending in save (rate loop only); c: a C99 header for firmware/dclipid/dclipid.h.")
      ("out", po::value<std::string>()->value_name("FILE"),
       "write the parameter file here (atomically); without it the file goes to standard output.")
      ("current", po::value<std::string>()->value_name("FILE"),
       "the vehicle's parameters: saved in that firmware's format (px4: .params, or param set lines such as a "
       "PX4 airframe file, whose shell lines are skipped; ardupilot: .param/.parm; betaflight: diff or dump; c: a "
       "header from this command) or a flight log that records them (px4: a ULog .ulg; ardupilot: a DataFlash "
       ".bin; the values at the end of the log): print a diff, flag every "
       "change over 30 % (apply those in stages), and write the current values as FILE's rollback next to "
       "--out (x.params -> x.rollback.params). Needs --out.")
      ("clamp", po::bool_switch(),
       "clamp values outside the firmware's documented ranges (with a warning in the output and on stderr); "
       "without it such values are refused.")
      ("force", po::bool_switch(), "overwrite an existing --out (and rollback) file.")
      ("px4-style", po::value<std::string>()->value_name("S"),
       "params (default): QGroundControl .params rows; config: 'param set NAME VALUE' lines for etc/config.txt.")
      ("vehicle-id", po::value<int>()->value_name("N"),
       "px4 .params: the vehicle id column, which must equal the vehicle's MAV_SYS_ID (default: the --current "
       "file's, else 1).")
      ("profile", po::value<int>()->value_name("N"), "betaflight: the PID profile to set, 0..3 (default 0).")
      ("help,h", "this help.");
  return d;
}

std::string Required(const po::variables_map& vm, const char* name, const char* what) {
  if (!vm.count(name)) throw UsageError(std::string("--") + name + ": expected " + what + ", found none");
  return vm[name].as<std::string>();
}

// The 1-based line of "controller:" in a gains file (0 if not found), for the wrong-family message.
int ControllerLine(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.rfind("controller:", 0) == 0) return n;
  }
  return 0;
}

void RequireFamily(const GainsFile& gains, const std::filesystem::path& path, const std::string& format) {
  const std::string family = FamilyName(gains.params);
  const std::string wanted = format == "c" ? "dclipid" : "cascade";
  if (family == wanted) return;
  std::string why;
  if (format == "c") {
    why = "the C build runs DCLIPID; cascade gains export to px4, ardupilot or betaflight";
  } else {
    why = std::string(format == "px4" ? "PX4" : format == "ardupilot" ? "ArduPilot" : "Betaflight") +
          " runs a cascade PID";
    why += family == "dclipid" ? "; dclipid gains export with --format c" : "";
  }
  std::string found = family;
  if (family == "pid") found += " (the paper's conventional PID has no rate loop a firmware runs)";
  throw MakeInputError(path, ControllerLine(path), "controller",
                       wanted + " gains for --format " + format + " (" + why + ")", found);
}

// The velocity_pid.thrust_form the target runs (none for Betaflight: rate loop only).
std::optional<ThrustForm> TargetThrustForm(const std::string& format) {
  if (format == "px4") return ThrustForm::kPx4;
  if (format == "ardupilot") return ThrustForm::kArduPilot;
  if (format == "c") return ThrustForm::kPaperEq20;  // firmware/dclipid/dclipid.c thrust_and_tilt
  return std::nullopt;
}

// One line when the gains were made with another thrust form than the target computes, with the
// check's figure where there is one.
std::optional<std::string> ThrustFormWarning(const GainsFile& gains, const std::filesystem::path& path,
                                             const std::string& format, const std::optional<StepComparison>& check) {
  const std::optional<ThrustForm> target = TargetThrustForm(format);
  const ThrustForm form = std::visit(
      [](const auto& p) {
        if constexpr (requires { p.velocity.thrust_form; }) return p.velocity.thrust_form;
        return ThrustForm::kPaperEq20;
      },
      gains.params);
  if (!target || form == *target) return std::nullopt;
  const std::string firmware = format == "px4" ? "PX4" : format == "ardupilot" ? "ArduPilot" : "the C99 DCLIPID build";
  std::string line = "warning: " + path.filename().string() + " was made with velocity_pid.thrust_form " +
                     ThrustFormName(form) + ", " + firmware + " computes thrust and tilt as " + ThrustFormName(*target) +
                     ": the flown step response will differ from the tuned one";
  if (check && !check->diverged) {  // the header's check: the whole difference, thrust form and the rest
    char figure[96];
    std::snprintf(figure, sizeof figure, " (%.3g mm on the 1 m x, y, z step, %.3g %% of it)", 1e3 * check->max_m,
                  1e2 * check->max_m);
    line += figure;
  }
  return line + "; set thrust_form: " + ThrustFormName(*target) + " in the gains and retune (quadtune tune) before flying";
}

struct Exported {
  ExportPlan plan;
  std::string kind;  // for the summary: "PX4 .params"
};

// The conversion to `format` and its documented ranges (firmware/); UnrepresentableGains for what the
// firmware cannot hold, which the caller names the gains file in.
Exported ConvertAndEnforceRanges(const std::string& format, const GainsFile& gains, const Airframe& airframe,
                                 bool clamp, Px4Style px4_style) {
  Exported e;
  if (format == "px4") {
    e.plan = ConvertToPx4(std::get<CascadeParams>(gains.params), airframe).plan;
    e.kind = px4_style == Px4Style::kParams ? "PX4 .params" : "PX4 param set lines";
  } else if (format == "ardupilot") {
    e.plan = ConvertToArduPilot(std::get<CascadeParams>(gains.params), airframe).plan;
    e.kind = "ArduPilot .param";
  } else if (format == "betaflight") {
    e.plan = ConvertToBetaflight(std::get<CascadeParams>(gains.params), airframe).plan;
    e.kind = "Betaflight CLI";
  } else {
    e.plan = ConvertToDclipidC(std::get<DclipidParams>(gains.params), airframe);
    e.kind = "DCLIPID C99 header";
  }
  EnforceRanges(e.plan, clamp);
  return e;
}

}  // namespace

std::string ExportHelp() {
  std::ostringstream h;
  h << "quadtune export: write gains as a parameter file that firmware loads with the meaning they had in the\n"
       "simulator. The conversions (units and control-law forms) are derived from the airframe and written into\n"
       "the file's header with the numbers, together with what the firmware cannot represent.\n\n"
       "Usage:\n"
       "  quadtune export --gains G.yaml --airframe A.yaml --format px4|ardupilot|betaflight|c [--out FILE]\n"
       "                  [--current FILE] [--clamp] [--force] [--px4-style params|config] [--vehicle-id N]\n"
       "                  [--profile N]\n\n"
    << Options()
    << "\nWhat each format holds:\n"
       "  px4        MC_ROLLRATE_P/I/D/FF/K, MC_PITCHRATE_*, MC_YAWRATE_*, MC_*_INT_LIM, MC_YAW_TQ_CUTOFF,\n"
       "             IMU_DGYRO_CUTOFF, MC_ROLL_P, MC_PITCH_P, MC_YAW_P, MPC_XY_P, MPC_Z_P, MPC_XY_VEL_*_ACC,\n"
       "             MPC_Z_VEL_*_ACC, MPC_VELD_LP, MPC_THR_HOVER, MPC_ACC_DECOUPLE, MPC_TILTMAX_AIR\n"
       "  ardupilot  ATC_RAT_RLL/PIT/YAW_P/I/D/FF/IMAX/FLTT/FLTE/FLTD, ATC_RATE_FF_ENAB, ATC_ANG_*_P, ANGLE_MAX,\n"
       "             PSC_POSXY_P, PSC_VELXY_P/I/D/IMAX/FLTE/FLTD, PSC_POSZ_P, PSC_VELZ_P/I/D/FLTE/FLTD,\n"
       "             PSC_ACCZ_P/I/FF, MOT_THST_HOVER\n"
       "  betaflight p_/i_/d_/f_ roll, pitch, yaw (integers) in a PID profile, then save\n"
       "  c          dclipid_params_t DCLIPID_PARAMS for the C99 reference implementation in firmware/dclipid\n\n"
       "Thrust form: PX4 and ArduPilot compute thrust and tilt in their own ways. Gains made with another\n"
       "velocity_pid.thrust_form than the target's (px4, ardupilot; paper_eq20 for c) are exported with a warning\n"
       "(stderr and header) saying by how much the flown step response will differ; retune in the target's form.\n\n"
       "Exit codes: 0 ok; 1 bad input (one line on stderr naming the file: gains for another controller family,\n"
       "values outside the firmware's documented ranges without --clamp, a malformed --current file or one with a\n"
       "value the firmware cannot hold, an airframe quantity missing); 2 usage. Outputs appear only when complete\n"
       "and never replace a file without --force.\n\n"
       "Examples:\n"
       "  quadtune export --gains configs/gains/cascade_px4_x500.yaml --airframe configs/airframes/px4_x500.yaml \\\n"
       "                  --format px4 --out x500.params\n"
       "  quadtune export --gains configs/gains/cascade_paper_table1_ardupilot.yaml \\\n"
       "                  --airframe configs/airframes/paper_table1.yaml --format ardupilot --current saved.param \\\n"
       "                  --out tuned.param\n"
       "  quadtune export --gains configs/gains/dclipid_paper_table1.yaml --airframe configs/airframes/paper_table1.yaml \\\n"
       "                  --format c --out dclipid_params.h\n";
  return h.str();
}

int RunExport(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  const std::optional<po::variables_map> parsed = ParseCommandLine(args, Options(), ExportHelp(), out);
  if (!parsed) return kExitOk;  // --help
  const po::variables_map& vm = *parsed;
  const std::filesystem::path gains_path = Required(vm, "gains", "a gains file (--gains G.yaml)");
  const std::filesystem::path airframe_path = Required(vm, "airframe", "an airframe file (--airframe A.yaml)");
  const std::string format = Required(vm, "format", "px4, ardupilot, betaflight or c");
  if (format != "px4" && format != "ardupilot" && format != "betaflight" && format != "c") {
    throw UsageError("--format: expected px4, ardupilot, betaflight or c, found " + Quoted(format));
  }
  auto only_with = [&](const char* option, const char* fmt) {
    if (vm.count(option) && format != fmt) {
      throw UsageError(std::string("--") + option + ": expected only with --format " + fmt + ", found --format " + format);
    }
  };
  only_with("px4-style", "px4");
  only_with("vehicle-id", "px4");
  only_with("profile", "betaflight");
  Px4FileOptions px4;
  if (vm.count("px4-style")) {
    const std::string style = vm["px4-style"].as<std::string>();
    if (style != "params" && style != "config") throw UsageError("--px4-style: expected params or config, found " + Quoted(style));
    px4.style = style == "config" ? Px4Style::kConfig : Px4Style::kParams;
  }
  if (vm.count("vehicle-id")) {
    px4.vehicle_id = vm["vehicle-id"].as<int>();
    if (px4.vehicle_id < 1 || px4.vehicle_id > 255) {
      throw UsageError("--vehicle-id: expected a MAVLink system id 1..255, found " + std::to_string(px4.vehicle_id));
    }
  }
  const int profile = vm.count("profile") ? vm["profile"].as<int>() : 0;
  if (profile < 0 || profile > 3) throw UsageError("--profile: expected a PID profile 0..3, found " + std::to_string(profile));
  const bool force = vm["force"].as<bool>();
  const bool has_out = vm.count("out") > 0;
  std::optional<std::filesystem::path> current_path;
  if (vm.count("current")) {
    current_path = vm["current"].as<std::string>();
    if (!has_out) {
      throw UsageError("--current: expected --out FILE beside it (the rollback file goes next to the output), found none");
    }
    if (std::filesystem::absolute(*current_path).lexically_normal() ==
        std::filesystem::absolute(vm["out"].as<std::string>()).lexically_normal()) {
      throw UsageError("--out: expected a file other than --current (the vehicle's saved values), found the same path");
    }
  }

  // The outputs are checked (and reserved) before any work: a bad path costs nothing.
  std::optional<OutputFile> file, rollback_file;
  if (has_out) {
    file.emplace(vm["out"].as<std::string>(), force);
    if (current_path) rollback_file.emplace(RollbackPath(file->path()), force);
  }

  // Inputs: the airframe, then the gains (checked by building their controller on it).
  const AirframeFile airframe = ReadAirframeFile(airframe_path);
  const GainsFile gains = ReadGainsFile(gains_path, "any", &airframe.airframe);
  RequireFamily(gains, gains_path, format);
  const ExportSource source{.gains_file = gains_path.filename().string(), .family = FamilyName(gains.params),
                            .gains_airframe = gains.airframe, .airframe_file = airframe_path.filename().string(),
                            .airframe_name = airframe.airframe.name};
  if (!gains.airframe.empty() && gains.airframe != airframe.airframe.name) {
    err << "note: " << gains_path.string() << " was made for airframe '" << gains.airframe << "', exported for '"
        << airframe.airframe.name << "'\n";
  }

  Exported e;
  try {
    e = ConvertAndEnforceRanges(format, gains, airframe.airframe, vm["clamp"].as<bool>(), px4.style);
  } catch (const UnrepresentableGains& unrepresentable) {
    throw MakeInputError(gains_path, 0, unrepresentable.key(), unrepresentable.expected(), unrepresentable.found());
  }
  std::optional<StepComparison> check;
  if (format == "px4" || format == "ardupilot") {
    const CascadeParams& cascade = std::get<CascadeParams>(gains.params);
    check = format == "px4" ? Px4Check(e.plan, cascade, airframe.airframe)
                            : ArduPilotCheck(e.plan, cascade, airframe.airframe);
    auto at = std::find_if(e.plan.notes.begin(), e.plan.notes.end(),
                           [](const std::string& n) { return n.starts_with("Not represented"); });
    e.plan.notes.insert(at, CheckLine(*check, format == "px4" ? "quadtune's PX4-form controller"
                                                              : "quadtune's ArduPilot-form controller"));
  }
  if (const std::optional<std::string> w = ThrustFormWarning(gains, gains_path, format, check)) {
    e.plan.warnings.push_back(*w);
  }

  std::optional<CurrentFile> current;
  if (current_path) {
    current = ReadCurrentParameters(format, *current_path, profile);
    CheckCurrentValues(e.plan, *current);
    for (const std::string& r : current->repeated) err << "warning: " << r << "\n";
    if (format == "px4" && current->vehicle_id) {
      if (!vm.count("vehicle-id")) {
        px4.vehicle_id = *current->vehicle_id;
      } else if (*current->vehicle_id != px4.vehicle_id) {
        err << "warning: --vehicle-id " << px4.vehicle_id << " differs from " << current_path->string()
            << "'s vehicle id " << *current->vehicle_id << ": QGroundControl loads a file only onto its own id\n";
      }
      if (current->component_id) px4.component_id = *current->component_id;
    }
  }
  auto text_of = [&](const ExportPlan& plan) {
    if (format == "px4") return Px4FileText(plan, source, px4);
    if (format == "ardupilot") return ArduPilotFileText(plan, source);
    if (format == "betaflight") return BetaflightFileText(plan, source, profile);
    return CHeaderText(plan, source);
  };
  const std::string text = text_of(e.plan);
  if (!has_out) {
    out << text;
    for (const std::string& w : e.plan.warnings) err << w << "\n";
    err << "export: " << e.kind << ", " << e.plan.parameters.size() << " parameters (standard output)\n";
    return kExitOk;
  }
  // Every output is complete before any of them appears.
  std::optional<ExportPlan> rollback;
  if (current) {
    rollback = RollbackPlan(e.plan, *current);
    if (format == "c" && rollback->parameters.size() != e.plan.parameters.size()) {
      // A partial designated initialiser compiles, with zeros: a rollback header must be complete.
      throw MakeInputError(*current_path, 0, "",
                           "every field of dclipid_params_t (the rollback header must be complete)",
                           std::to_string(e.plan.parameters.size() - rollback->parameters.size()) + " values missing");
    }
    rollback_file->stream() << text_of(*rollback);
  }
  file->stream() << text;
  file->Commit();
  if (rollback_file) rollback_file->Commit();
  for (const std::string& w : e.plan.warnings) err << w << "\n";
  out << "export:   " << e.kind << ", " << e.plan.parameters.size() << " parameters -> " << file->path().string() << "\n"
      << "from:     gains " << gains_path.string() << " (" << source.family << "), airframe " << airframe_path.string()
      << " ('" << airframe.airframe.name << "')\n";
  if (current) {
    if (current->skipped_lines > 0) {
      err << "export: note: " << current->skipped_lines << " lines of " << current_path->string()
          << " set no parameter (shell lines of an airframe file) and were skipped\n";
    }
    out << DiffText(Diff(e.plan, *current), *current_path, e.plan.firmware);
    out << "rollback: " << rollback_file->path().string() << " (the current values of " << rollback->parameters.size()
        << " of the " << e.plan.parameters.size() << " parameters)\n";
  }
  return kExitOk;
}

}  // namespace quadtune::app
