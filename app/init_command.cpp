#include "app/init_command.hpp"

#include <cmath>
#include <sstream>

#include <boost/program_options.hpp>

#include "app/cli.hpp"
#include "app/command_line.hpp"
#include "firmware/current_parameters.hpp"
#include "firmware/search_space.hpp"
#include "io/airframe_file.hpp"
#include "io/config_paths.hpp"
#include "io/gains_file.hpp"
#include "io/input_error.hpp"
#include "io/number_text.hpp"
#include "io/output_file.hpp"
#include "io/problem_file.hpp"
#include "io/yaml_reader.hpp"

namespace po = boost::program_options;

namespace quadtune::app {
namespace {

po::options_description Options() {
  po::options_description d("Options", 110, 60);
  d.add_options()
      ("airframe", po::value<std::string>()->value_name("A.yaml"),
       "the airframe (required): a hand-written one, or what `quadtune identify --vehicle` or `quadtune log "
       "airframe` (filled) wrote.")
      ("firmware", po::value<std::string>()->value_name("FW"), "px4, ardupilot or betaflight (required).")
      ("gains", po::value<std::string>()->value_name("G.yaml"),
       "start from these cascade gains instead of the firmware's defaults converted to this airframe.")
      ("current", po::value<std::string>()->value_name("FILE"),
       "the vehicle's parameters (as export --current takes them: a .params/.param file, a PX4 airframe "
       "script, a ULog, a DataFlash log, a Betaflight `diff all`): the start gains and the gyro low-pass are "
       "then what the vehicle flies now, and later diffs are against it.")
      ("out", po::value<std::string>()->value_name("P.yaml"),
       "the problem file to write (default: <airframe name>_<firmware>.yaml here); without --gains the start "
       "gains go beside it as <stem>_start_gains.yaml.")
      ("force", po::bool_switch(), "overwrite existing output files (never done without it).")
      ("help,h", "this help.");
  return d;
}

// `target` as the problem file names it: relative to the problem's folder when it lies inside it,
// else absolute (a path climbing out with ../.. would break when either moves).
std::string Rel(const std::filesystem::path& target, const std::filesystem::path& problem) {
  const std::filesystem::path from = std::filesystem::absolute(problem).parent_path();
  const std::filesystem::path absolute = std::filesystem::absolute(target).lexically_normal();
  const std::filesystem::path rel = absolute.lexically_relative(from);
  return rel.empty() || rel.string().starts_with("..") ? absolute.string() : rel.string();
}

// Roll and pitch alike (inertia and lever arms within 2 %): then pitch follows roll in the search.
bool RollPitchSymmetric(const Airframe& a) {
  double sx = 0.0, sy = 0.0;
  for (const Rotor& r : a.rotors) {
    sx += r.position_B_m.x() * r.position_B_m.x();
    sy += r.position_B_m.y() * r.position_B_m.y();
  }
  const Eigen::Vector3d& J = a.inertia_kg_m2;
  return std::fabs(J.x() - J.y()) <= 0.02 * std::max(J.x(), J.y()) && std::fabs(sx - sy) <= 0.02 * std::max(sx, sy);
}

double FieldValue(const CascadeParams& gains, const std::string& key) {
  double found = NAN;
  CascadeParams::VisitFields(gains, [&](const std::string& k, const double& v, const FieldInfo&) {
    if (k == key) found = v;
  });
  return found;
}

const char* BundledStartGains(Firmware f) {
  return f == Firmware::kPx4 ? "cascade_px4_x500.yaml"
         : f == Firmware::kArduPilot ? "cascade_paper_table1_ardupilot.yaml"
                                     : "cascade_paper_table1.yaml";
}

struct InitPlan {
  std::vector<std::string> tuned;
  std::vector<std::pair<std::string, std::string>> symmetric_ties;
};

InitPlan WhatToTune(Firmware firmware, bool symmetric) {
  InitPlan plan;
  if (firmware != Firmware::kBetaflight) {  // Betaflight holds the rate loop only
    plan.tuned = {"position_p.x",      "position_p.z",      "velocity_pid.x.kp", "velocity_pid.x.ki",
                  "velocity_pid.z.kp", "velocity_pid.z.ki", "attitude_p.roll",   "attitude_p.yaw"};
    if (!symmetric) plan.tuned.push_back("attitude_p.pitch");
  }
  for (const char* axis : {"roll", "pitch", "yaw"}) {
    const std::string a = axis;
    if (a == "pitch" && symmetric) continue;
    plan.tuned.push_back("rate_pid." + a + ".kp");
    plan.tuned.push_back("rate_pid." + a + ".ki");
    if (a != "yaw") plan.tuned.push_back("rate_pid." + a + ".kd");
  }
  if (symmetric) {
    if (firmware != Firmware::kBetaflight) plan.symmetric_ties.push_back({"attitude_p.pitch", "attitude_p.roll"});
    for (const char* g : {"kp", "ki", "kd"}) {
      plan.symmetric_ties.push_back({std::string("rate_pid.pitch.") + g, std::string("rate_pid.roll.") + g});
    }
  }
  return plan;
}

std::string ProblemYaml(const Problem& p, const AirframeFile& airframe, const std::string& airframe_path,
                        const std::string& gains_path, const std::string& start_from, double gyro_cutoff_hz,
                        const std::string& gyro_from, const std::vector<std::string>& notes) {
  const std::string fw = FirmwareKey(p.firmware);
  const Spread& s = p.spread;
  std::ostringstream y;
  y << "# quadtune problem written by `quadtune init` for " << fw << " on the airframe '" << airframe.airframe.name
    << "'.\n# Run it with: quadtune tune --problem THIS_FILE   (then quadtune export --format " << fw
    << " --gains <out>/gains.yaml ...)\n"
    << "# Start gains: " << start_from << ".\n"
    << "# firmware: " << fw << " keeps the search to what " << fw << " holds (docs/firmware.md §4): the ties and\n"
    << "# bounds below are its shared parameters and documented ranges through export's conversion on this\n"
    << "# airframe (tune derives them again; narrow them here, never widen past them).\n";
  for (const std::string& n : notes) y << "#   " << n << "\n";
  y << "name: " << p.name << "\n"
    << "description: cascade PID for " << fw << " on " << airframe.airframe.name
    << ", step, sine and wind hover, rate-loop margins\n"
    << "airframe: " << airframe_path << "\n"
    << "gains: " << gains_path << "\n"
    << "firmware: " << fw << "\n"
    << "firmware_gyro_cutoff_hz: " << ShortestText(gyro_cutoff_hz) << "   # " << GyroFilterOf(p.firmware).parameter
    << " (" << gyro_from << ")\n"
    << "tune:\n";
  for (const std::string& t : p.tuned_parameters) y << "  - " << t << "\n";
  if (!p.ties.empty()) {
    y << "tie:                                 # follower: leader\n";
    for (const auto& [follower, leader] : p.ties) y << "  " << follower << ": " << leader << "\n";
  }
  if (!p.bounds.empty()) {
    y << "bounds:                              # the firmware's ranges in the simulator's units (SI)\n";
    for (const auto& [name, range] : p.bounds) {
      y << "  " << name << ": [" << ShortestText(range.first) << ", " << ShortestText(range.second) << "]\n";
    }
  }
  y << "scenarios:\n"
    << "  - {name: step, weight: 1.0}\n"
    << "  - {name: sine, weight: 1.0, duration_s: 19.0}\n"
    << "  - {name: wind-hover, weight: 1.0}\n"
    << "spread:                              # the airframes each scenario is also flown with\n"
    << "  samples: " << s.samples << "\n"
    << "  distribution: uniform\n";
  if (s.airframe_from_identified_intervals) y << "  airframe_from_identified_intervals: true   # the airframe's *_ci95\n";
  if (s.motor_from_identified_intervals) y << "  motor_from_identified_intervals: true      # the motor's *_ci95\n";
  if (!s.airframe_from_identified_intervals) {
    y << "  mass_fraction: " << ShortestText(s.mass_fraction) << "                 # +-10 % (no identified intervals)\n"
      << "  inertia_fraction: " << ShortestText(s.inertia_fraction) << "\n";
  }
  if (!s.motor_from_identified_intervals) {
    y << "  motor_time_constant_fraction: " << ShortestText(s.motor_time_constant_fraction) << "\n";
  }
  y << "  seed: 1\n"
    << "limits:\n"
    << "  max_overshoot_percent: 20\n"
    << "  max_saturated_fraction: 0.05\n"
    << "  min_gain_margin_db: 6\n"
    << "  min_phase_margin_deg: 45\n"
    << "  margin_loops: [rate]\n"
    << "optimizer:\n"
    << "  threads: 2\n"
    << "  global: {algorithm: GN_DIRECT_L, max_evaluations: 600, seed: 1}\n"
    << "  local: {algorithm: LN_BOBYQA, max_evaluations: 300}\n";
  return y.str();
}

}  // namespace

std::string InitHelp() {
  std::ostringstream h;
  h << "quadtune init: write a tuning problem for an airframe and the firmware that will fly the gains, which\n"
       "`quadtune tune --problem` runs at once.\n\n"
       "Usage:\n"
       "  quadtune init --airframe A.yaml --firmware px4|ardupilot|betaflight [--gains G.yaml] [--current FILE]\n"
       "                [--out P.yaml] [--force]\n\n"
    << Options()
    << "\nThe problem holds: the firmware's controller form (velocity_pid.thrust_form px4/ardupilot) and start\n"
       "gains (the firmware's defaults converted to this airframe by the inverse of export's conversion, or\n"
       "--gains, or the vehicle's --current values); the scenarios step, sine and wind hover; a spread (the\n"
       "airframe's identified intervals when it has them, else mass and inertia +-10 %, motor lag +-20 %);\n"
       "margin limits GM >= 6 dB and PM >= 45 deg on the rate loops; the firmware's ranges and shared\n"
       "parameters as bounds and ties; the firmware's gyro low-pass; GN_DIRECT_L 600 + LN_BOBYQA 300.\n"
       "Betaflight holds the rate loop only: then only rate gains are tuned.\n\n"
       "Exit codes: 0 ok; 1 bad input (one line naming the file); 2 usage.\n\n"
       "Examples:\n"
       "  quadtune init --airframe configs/airframes/px4_x500.yaml --firmware px4 --out x500_px4.yaml\n"
       "  quadtune init --airframe id/airframe.yaml --firmware betaflight --out quad.yaml\n"
       "  quadtune init --airframe configs/airframes/px4_x500.yaml --firmware px4 \\\n"
       "      --current ../shared/data/ulog/sample.ulg --out x500_as_flown.yaml\n";
  return h.str();
}

int RunInit(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  const std::optional<po::variables_map> parsed = ParseCommandLine(args, Options(), InitHelp(), out);
  if (!parsed) return kExitOk;
  const po::variables_map& vm = *parsed;
  if (!vm.count("airframe")) throw UsageError("--airframe: expected the airframe file, found none");
  if (!vm.count("firmware")) throw UsageError("--firmware: expected px4, ardupilot or betaflight, found none");
  Firmware firmware = Firmware::kNone;
  const std::string key = vm["firmware"].as<std::string>();
  if (!ParseFirmware(key, firmware) || firmware == Firmware::kNone) {
    throw UsageError("--firmware: expected px4, ardupilot or betaflight, found " + Quoted(key));
  }
  const bool force = vm["force"].as<bool>();
  const std::filesystem::path airframe_path = vm["airframe"].as<std::string>();
  const AirframeFile airframe = ReadAirframeFile(airframe_path);
  const std::filesystem::path problem_path =
      vm.count("out") ? std::filesystem::path(vm["out"].as<std::string>())
                      : std::filesystem::path(airframe.airframe.name + "_" + key + ".yaml");
  if (problem_path.extension() != ".yaml") {
    throw UsageError("--out: expected a .yaml problem file, found " + Quoted(problem_path.string()));
  }

  // Start gains: --gains, or a bundled cascade file for its loop rates and limits with every gain the
  // firmware holds set from its defaults (then the vehicle's --current values) on this airframe.
  const bool own_gains = vm.count("gains") > 0;
  const std::filesystem::path gains_in =
      own_gains ? std::filesystem::path(vm["gains"].as<std::string>())
                : BundledConfigDir() / "gains" / BundledStartGains(firmware);
  CascadeParams gains = std::get<CascadeParams>(LoadGains(gains_in, "cascade", &airframe.airframe));
  if (firmware == Firmware::kPx4) gains.velocity.thrust_form = ThrustForm::kPx4;
  if (firmware == Firmware::kArduPilot) gains.velocity.thrust_form = ThrustForm::kArduPilot;
  std::map<std::string, double, std::less<>> values;
  std::string start_from = own_gains ? gains_in.string() : std::string(key) + "'s defaults converted to this airframe";
  if (!own_gains) values = FirmwareDefaults(firmware);
  const FirmwareGyroFilter filter = GyroFilterOf(firmware);
  double gyro_cutoff_hz = filter.default_cutoff_hz;
  std::string gyro_from = key + "'s default";
  if (vm.count("current")) {
    const std::filesystem::path current_path = vm["current"].as<std::string>();
    const CurrentFile current = ReadCurrentParameters(key, current_path);
    for (const CurrentParameter& c : current.parameters) values[c.name] = c.value;
    start_from = "the vehicle's values in " + current_path.string() +
                 (own_gains ? " over " + gains_in.string() : " over " + key + "'s defaults") +
                 ", converted to this airframe";
    if (const CurrentParameter* g = current.Find(filter.parameter)) {
      gyro_cutoff_hz = g->value;
      gyro_from = "from " + current_path.filename().string();
    }
  }
  std::vector<std::string> set;
  try {
    set = SetGainsFromFirmwareValues(firmware, gains, airframe.airframe, values);
  } catch (const std::invalid_argument& e) {
    const std::string from = vm.count("current") ? vm["current"].as<std::string>() : gains_in.string();
    throw InputError(from + ": " + e.what());
  }

  Problem problem;
  problem.name = airframe.airframe.name + "_" + key;
  if (!IsPlainName(problem.name)) problem.name = std::string("quad_") + key;
  problem.airframe = airframe.airframe;
  problem.initial = gains;
  problem.firmware = firmware;
  // Pitch follows roll on a symmetric airframe, unless the start gains tell them apart (a vehicle tuned
  // per axis): then each is tuned.
  InitPlan plan = WhatToTune(firmware, RollPitchSymmetric(airframe.airframe));
  for (auto it = plan.symmetric_ties.begin(); it != plan.symmetric_ties.end();) {
    if (FieldValue(gains, it->first) == FieldValue(gains, it->second)) {
      ++it;
      continue;
    }
    plan.tuned.push_back(it->first);
    it = plan.symmetric_ties.erase(it);
  }
  problem.tuned_parameters = plan.tuned;
  problem.ties = plan.symmetric_ties;
  problem.scenarios = {ScenarioTerm{PaperStepScenario(), 1.0}, ScenarioTerm{PaperSineScenario(), 1.0},
                       ScenarioTerm{PaperWindHoverScenario(), 1.0}};
  problem.scenarios[1].scenario.duration_s = 19.0;
  const Airframe& a = airframe.airframe;
  Spread& spread = problem.spread;
  spread.samples = 2;
  spread.airframe_from_identified_intervals =
      a.inertia_ci95_kg_m2 || a.thrust_coefficient_ci95_N_per_rad2_s2 || a.torque_coefficient_ci95_Nm_per_rad2_s2;
  spread.motor_from_identified_intervals = a.motor.time_constant_ci95_s || a.motor.delay_ci95_s;
  spread.mass_fraction = 0.1;
  spread.inertia_fraction = spread.airframe_from_identified_intervals ? 0.0 : 0.1;
  spread.motor_time_constant_fraction = spread.motor_from_identified_intervals ? 0.0 : 0.2;
  // A start gain outside the parameter space's default search range (PX4's default MC_ROLLRATE_D on a
  // heavy airframe) widens its bounds to a factor 2 around it; the firmware's ranges then narrow them.
  for (const ParameterInfo& info : ParameterSpace(gains)) {
    if (std::find(plan.tuned.begin(), plan.tuned.end(), info.name) == plan.tuned.end()) continue;
    const double v = FieldValue(gains, info.name);
    if (v >= info.lower && v <= info.upper) continue;
    problem.bounds.push_back({info.name, {std::min(info.lower, 0.5 * v), std::max(info.upper, 2.0 * v)}});
  }
  FirmwareSearch search;
  try {
    search = SearchForFirmware(problem, gyro_cutoff_hz);
  } catch (const std::invalid_argument& e) {
    throw InputError(airframe_path.string() + ": " + e.what());
  }

  std::vector<std::unique_ptr<OutputFile>> files;
  std::string gains_ref = Rel(gains_in, problem_path);
  const std::filesystem::path start_gains_path =
      problem_path.parent_path() / (problem_path.stem().string() + "_start_gains.yaml");
  {  // always: the start gains in the firmware's thrust form, with what the firmware cannot hold moved
    GainsFile g{.params = std::get<CascadeParams>(search.problem.initial), .airframe = a.name,
                .description = "Start gains written by quadtune init for " + key + ": " + start_from + "."};
    files.push_back(std::make_unique<OutputFile>(start_gains_path, force));
    files.back()->stream() << GainsYaml(g);
    gains_ref = start_gains_path.filename().string();
  }
  files.push_back(std::make_unique<OutputFile>(problem_path, force));
  files.back()->stream() << ProblemYaml(search.problem, airframe, Rel(airframe_path, problem_path), gains_ref,
                                        start_from, gyro_cutoff_hz, gyro_from, search.notes);
  for (const auto& f : files) f->Commit();

  // What was written is a problem tune takes as it is.
  const ProblemFile check = ReadProblemFile(problem_path);
  out << "init:     " << problem_path.string() << " (" << key << ", airframe '" << a.name << "', "
      << check.problem.tuned_parameters.size() << " gains tuned, " << check.problem.ties.size() << " tied, "
      << check.problem.scenarios.size() << " scenarios x " << (check.problem.spread.samples + 1) << " airframes)\n";
  if (files.size() > 1) out << "gains:    " << start_gains_path.string() << " (" << start_from << ")\n";
  for (const std::string& s : set) out << "  " << s << "\n";
  for (const std::string& n : search.notes) err << "note: " << key << ": " << n << "\n";
  out << "next:     quadtune tune --problem " << problem_path.string() << " --out out/tune-" << check.problem.name
      << "\n";
  return kExitOk;
}

}  // namespace quadtune::app
