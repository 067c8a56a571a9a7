#include "app/simulate_command.hpp"

#include <cctype>
#include <cmath>
#include <optional>
#include <sstream>

#include <boost/program_options.hpp>

#include "app/command_line.hpp"
#include "io/airframe_file.hpp"
#include "app/cli.hpp"
#include "io/config_paths.hpp"
#include "io/gains_file.hpp"
#include "io/input_error.hpp"
#include "io/output_file.hpp"
#include "report/plot.hpp"
#include "report/step_plots.hpp"
#include "report/simulate_report.hpp"
#include "io/trajectory_csv.hpp"
#include "core/replay.hpp"
#include "cost/run.hpp"
#include "cost/scenario.hpp"
#include "cost/step_response.hpp"

namespace po = boost::program_options;

namespace quadtune::app {
namespace {

po::options_description Options() {
  po::options_description d("Options", 110, 60);
  d.add_options()
      ("airframe", po::value<std::string>()->value_name("A.yaml"),
       "airframe file: mass, inertia, rotor geometry and spin, c_T, c_Q, motor lag, delay and speed limits "
       "(SI units). Default: the bundled configs/airframes/paper_table1.yaml (the paper's Table 1 airframe).")
      ("controller", po::value<std::string>()->value_name("C"),
       "pid | cascade | dclipid: that family with the bundled gains configs/gains/<family>_<airframe name>.yaml; "
       "or GAINS.yaml: a gains file (its 'controller:' key gives the family). Default: cascade.")
      ("gains", po::value<std::string>()->value_name("G.yaml"),
       "gains file for the family named by --controller (an error if the file is for another family).")
      ("scenario", po::value<std::string>()->value_name("S"),
       "step: hover at the origin, setpoint (1, 1, 1) m from t = 0, 10 s (paper Fig. 8a-c); "
       "sine: setpoint 0.1*sin(1 rad/s * t) m on x, y and z, 40 s (paper Fig. 8d-f); "
       "waypoint: fly to (5, 5, 5) m in a 2.5 m/s wind with turbulence, 45 s (Fig. 11); "
       "wind-hover: hold (0, 0, 2) m for 100 s in a wind of 1.0, then 2.5 (t = 40 s), then 3.6 m/s (t = 90 s) "
       "with turbulence (Table 4). Airframes without drag get quadratic drag C_d = 0.055 N/(m/s)^2 in the "
       "wind scenarios. Default: step.")
      ("physics-rate", po::value<double>()->value_name("HZ"),
       "physics (RK4) rate [Hz] for scenarios; default 1000. Must be a whole multiple of the controller's innermost "
       "loop rate (loop_rates_hz.rate, or .attitude for pid).")
      ("duration", po::value<double>()->value_name("S"),
       "run length [s], in (0, 3600]; default: the scenario's (step 10 s, sine 40 s, waypoint 45 s, "
       "wind-hover 100 s).")
      ("commands", po::value<std::string>()->value_name("CMD.csv"),
       "open-loop replay instead of a scenario: columns t_s [s] and cmd1_rad_s..cmd4_rad_s [rad/s] found by "
       "header name (other columns ignored), one row per physics step; the uniform t_s step becomes the "
       "physics step. Or t_s and thr1..thr4 (normalised throttle in [0, 1]) for an airframe with a throttle map "
       "(motor.throttle_slope_rad_s/throttle_offset_rad_s: rotor speed = slope*throttle + offset, paper Eq. 3). "
       "Starts in hover at the origin; tilt is not limited (open-loop manoeuvres tilt far).")
      ("out", po::value<std::string>()->value_name("traj.csv"),
       "write the trajectory CSV: one row per physics step, t_s, position, velocity (world ENU) [m, m/s], "
       "quaternion qw..qz, roll/pitch/yaw [rad], body rates p, q, r [rad/s], the setpoints of each loop "
       "(x_sp_m..r_sp_rad_s; empty cells where the run has none: replays, pid's velocity and rate), "
       "commands cmd1..4 and rotor speeds w1..4 [rad/s].")
      ("plot", po::value<std::string>()->value_name("fig.png|fig.svg"),
       "draw x, y, z position and setpoint against time, PNG or SVG by the extension (needs gnuplot); for a "
       "closed-loop run also <stem>_rate.<ext> and <stem>_attitude.<ext> beside it: the roll, pitch and yaw rate "
       "steps (1 rad/s from hover) and attitude steps (10 deg), setpoint dashed, rise, peak and settling marked, "
       "with the motor commands as a fraction of the maximum speed (pid: no rate figure, it has no rate loop).")
      ("json", po::bool_switch(), "print ONE JSON object with all figures on stdout (NaN as null); the human "
                                  "table then goes to stderr.")
      ("force", po::bool_switch(), "overwrite existing --out and --plot files (never done without it).")
      ("help,h", "this help.");
  return d;
}

bool IsFamily(const std::string& name) { return name == "pid" || name == "cascade" || name == "dclipid"; }

std::string Extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// Output files are checked (and reserved) before the run, so that a bad path costs no simulation.
struct Outputs {
  std::optional<OutputFile> csv;
  std::optional<OutputFile> plot;
  std::optional<OutputFile> rate_plot, attitude_plot;  // closed loop: the inner-loop step figures
};

// fig.png → fig_rate.png, fig_attitude.png beside it.
std::filesystem::path SiblingPlot(const std::filesystem::path& plot, const char* suffix) {
  return plot.parent_path() / (plot.stem().string() + suffix + plot.extension().string());
}

// `inner_steps`: a closed-loop run, whose --plot also writes the inner-loop step figures.
void PrepareOutputs(const po::variables_map& vm, Outputs& o, bool inner_steps = false) {
  const bool force = vm["force"].as<bool>();
  if (vm.count("plot")) CheckPlotPath(vm["plot"].as<std::string>());
  if (vm.count("out") && vm.count("plot") &&
      std::filesystem::absolute(vm["out"].as<std::string>()) == std::filesystem::absolute(vm["plot"].as<std::string>())) {
    throw UsageError("--out and --plot: expected two different files, found the same path twice");
  }
  if (vm.count("out") && vm.count("plot") && inner_steps) {
    const auto out = std::filesystem::absolute(vm["out"].as<std::string>());
    const std::filesystem::path plot = vm["plot"].as<std::string>();
    for (const char* suffix : {"_rate", "_attitude"}) {
      if (out == std::filesystem::absolute(SiblingPlot(plot, suffix))) {
        throw UsageError("--out and --plot: expected --out apart from the step figure " +
                         SiblingPlot(plot, suffix).string() + " that --plot writes, found the same path");
      }
    }
  }
  if (vm.count("out")) o.csv.emplace(vm["out"].as<std::string>(), force);
  if (vm.count("plot")) {
    const std::filesystem::path plot = vm["plot"].as<std::string>();
    o.plot.emplace(plot, force);
    if (inner_steps) {
      o.rate_plot.emplace(SiblingPlot(plot, "_rate"), force);
      o.attitude_plot.emplace(SiblingPlot(plot, "_attitude"), force);
    }
  }
}

// Streams every sample to the CSV writer and keeps what the plot needs.
class Recorder {
 public:
  Recorder(Outputs& outputs, SetpointColumns columns, bool with_setpoint) : with_setpoint_(with_setpoint) {
    if (outputs.csv) writer_.emplace(outputs.csv->stream(), columns);
    plot_ = outputs.plot.has_value();
  }
  void operator()(const Sample& s) {
    ++rows_;
    if (writer_) writer_->Write(s);
    if (!plot_) return;
    series_.time_s.push_back(s.time_s);
    for (int i = 0; i < 3; ++i) {
      series_.position_W_m[i].push_back(s.state.position_W_m[i]);
      if (with_setpoint_) series_.setpoint_W_m[i].push_back(s.setpoint.position_W_m[i]);
    }
  }
  [[nodiscard]] long rows() const { return rows_; }
  [[nodiscard]] const PositionSeries& series() const { return series_; }

 private:
  std::optional<TrajectoryCsvWriter> writer_;
  bool plot_ = false;
  bool with_setpoint_ = false;
  PositionSeries series_;
  long rows_ = 0;
};

// Every output is complete before any of them appears: a failing plot leaves no CSV behind either.
void Finish(Outputs& outputs, const Recorder& recorder, const std::string& title, RunInfo& info,
            const InnerLoopStepSet* steps = nullptr) {
  info.rows = recorder.rows();
  if (outputs.plot) PlotTrajectory(recorder.series(), title, *outputs.plot);
  const std::string vehicle = info.airframe_name + ", " + info.family;
  if (steps && outputs.rate_plot && steps->rate) {
    PlotInnerLoopSteps({{.label = info.family, .axes = *steps->rate}},
                       vehicle + ": rate steps of 1 rad/s from hover (acro-like)", *outputs.rate_plot);
  }
  if (steps && outputs.attitude_plot) {
    PlotInnerLoopSteps({{.label = info.family, .axes = steps->attitude}},
                       vehicle + ": attitude steps of 10 deg from hover (angle-mode-like)", *outputs.attitude_plot);
  }
  if (outputs.csv) {
    outputs.csv->Commit();
    info.out_file = outputs.csv->path().string();
  }
  if (outputs.plot) {
    outputs.plot->Commit();
    info.plot_file = outputs.plot->path().string();
  }
  for (auto [file, name] : {std::pair{&outputs.rate_plot, &info.rate_plot_file},
                            std::pair{&outputs.attitude_plot, &info.attitude_plot_file}}) {
    if (*file) {
      (*file)->Commit();
      *name = (*file)->path().string();
    }
  }
}

int RunReplay(const po::variables_map& vm, const AirframeFile& airframe, RunInfo info, std::ostream& text,
              std::ostream& out) {
  for (const char* option : {"controller", "gains", "scenario", "duration", "physics-rate"}) {
    if (vm.count(option)) {
      throw UsageError(std::string("--") + option +
                       ": expected no controller options with --commands (an open-loop replay), found --" + option);
    }
  }
  const std::string commands_path = vm["commands"].as<std::string>();
  Outputs outputs;
  PrepareOutputs(vm, outputs);
  CommandLog log = ReadCommandCsv(commands_path);
  if (log.throttle) {  // paper Eq. 3: Ω = k·Γ + p, the airframe's throttle map
    const MotorModel& motor = airframe.airframe.motor;
    if (!motor.HasThrottleMap()) {
      throw MakeInputError(info.airframe_file, 0, "motor.throttle_slope_rad_s",
                           "a throttle map (throttle_slope_rad_s, throttle_offset_rad_s) to replay thr1..thr4 of " +
                               commands_path,
                           "none");
    }
    for (Eigen::Vector4d& c : log.commands_rad_s) {
      for (int i = 0; i < 4; ++i) c[i] = motor.SpeedFromThrottle(c[i]);
    }
  }
  info.commands_file = commands_path;
  info.step_s = log.step_s;
  Plant plant(airframe.airframe, log.step_s);
  plant.ResetToHover(Eigen::Vector3d::Zero());
  SimulationOptions options;
  options.physics_rate_hz = 1.0 / log.step_s;
  options.max_tilt_rad = M_PI;  // open-loop manoeuvres tilt far; only position, rate and NaN stop a replay
  Recorder recorder(outputs, SetpointColumns::None(), false);
  const SimulationResult result = ReplayCommands(plant, log.commands_rad_s, options, recorder);
  Finish(outputs, recorder, "replay of " + commands_path + " on " + airframe.airframe.name, info);
  const bool json = vm["json"].as<bool>();
  PrintReplayText(text, info, result, plant.state());
  if (json) PrintReplayJson(out, info, result, plant.state());
  return result.diverged() ? kExitDiverged : kExitOk;
}

int RunClosedLoop(const po::variables_map& vm, const AirframeFile& airframe, RunInfo info, std::ostream& text,
                  std::ostream& out) {
  const std::string& name = airframe.airframe.name;
  const std::string controller = vm.count("controller") ? vm["controller"].as<std::string>() : "cascade";
  std::filesystem::path gains_path;
  std::string expected = "any";
  if (IsFamily(controller)) {
    expected = controller;
    if (vm.count("gains")) {
      gains_path = vm["gains"].as<std::string>();
    } else {
      gains_path = BundledGainsPath(controller, name);
      if (!std::filesystem::exists(gains_path)) {
        throw MakeInputError(gains_path, 0, "",
                             "the bundled " + controller + " gains for airframe '" + name + "'",
                             "no such file (pass --gains G.yaml, or --controller G.yaml)");
      }
    }
  } else {
    if (vm.count("gains")) {
      throw UsageError("--gains: expected --controller pid, cascade or dclipid beside it, found --controller " +
                       controller);
    }
    const std::string ext = Extension(controller);
    if (ext != ".yaml" && ext != ".yml" && !std::filesystem::exists(controller)) {
      throw UsageError("--controller: expected pid, cascade, dclipid or a gains file (.yaml), found " +
                       Quoted(controller));
    }
    gains_path = controller;
  }
  Scenario scenario;
  try {
    scenario = ScenarioByName(vm.count("scenario") ? vm["scenario"].as<std::string>() : "step");
    if (vm.count("duration")) scenario.duration_s = vm["duration"].as<double>();
    scenario.Validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string(vm.count("duration") ? "--scenario/--duration: " : "--scenario: ") + e.what());
  }
  Outputs outputs;
  PrepareOutputs(vm, outputs, true);
  const GainsFile gains = ReadGainsFile(gains_path, expected, &airframe.airframe);
  if (std::holds_alternative<PidControllerParams>(gains.params)) outputs.rate_plot.reset();  // no rate loop
  info.family = FamilyName(gains.params);
  info.gains_file = gains_path.string();
  info.scenario = scenario.name;
  info.duration_s = scenario.duration_s;
  SimulationOptions options;
  if (vm.count("physics-rate")) options.physics_rate_hz = vm["physics-rate"].as<double>();
  // The innermost loop: the rate loop, or the attitude loop of pid (which has no rate loop).
  const LoopRates rates = std::visit([](const auto& p) { return p.loop_rates_hz; }, gains.params);
  const double innermost_hz = info.family == "pid" ? rates.attitude_hz : rates.rate_hz;
  try {
    if (!(options.physics_rate_hz >= 10.0 && options.physics_rate_hz <= 100000.0)) {
      throw std::invalid_argument("expected a rate in [10, 100000] Hz");
    }
    (void)WholeRatio(options.physics_rate_hz, innermost_hz, "the physics rate over the controller's innermost loop rate");
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--physics-rate: ") + e.what());
  }
  info.step_s = 1.0 / options.physics_rate_hz;
  if (!gains.airframe.empty() && gains.airframe != name) {
    text << "note:       " << gains_path.string() << " was made for airframe '" << gains.airframe << "', flown here on '"
         << name << "'\n";
  }
  SetpointColumns columns;
  if (info.family == "pid") columns.velocity = columns.rate = false;  // pid has no velocity or rate loop
  Recorder recorder(outputs, columns, true);
  const ScenarioFigures figures = RunScenario(airframe.airframe, gains.params, scenario, options, recorder);
  // The inner loops stepped from hover on the same airframe (no wind), ≈ 9 s of simulated flight.
  const InnerLoopStepSet steps = InnerLoopSteps(airframe.airframe, gains.params, options.physics_rate_hz);
  Finish(outputs, recorder, name + ", " + info.family + ", " + scenario.name, info, &steps);
  PrintScenarioText(text, info, figures, &steps);
  if (vm["json"].as<bool>()) PrintScenarioJson(out, info, figures, &steps);
  return figures.result.diverged() ? kExitDiverged : kExitOk;
}

}  // namespace

std::string SimulateHelp() {
  std::ostringstream h;
  h << "quadtune simulate: fly one scenario with one controller on one airframe and measure it, or replay\n"
       "rotor-speed commands open loop through the plant.\n\n"
       "Usage:\n"
       "  quadtune simulate [--airframe A.yaml] [--controller pid|cascade|dclipid|GAINS.yaml] [--gains G.yaml]\n"
       "                    [--scenario step|sine|waypoint|wind-hover] [--duration S] [--out traj.csv] [--plot fig.png|fig.svg]\n"
       "                    [--json] [--force]\n"
       "  quadtune simulate [--airframe A.yaml] --commands CMD.csv [--out traj.csv] [--plot fig.png] [--json] [--force]\n\n"
    << Options()
    << "\nModel: RK4 rigid body with motor lag and delay (docs/model.md §1.1–§1.6), physics at 1000 Hz for scenarios;\n"
       "the controller's loops run at the loop_rates_hz of its gains file. World frame ENU (z up), body FLU.\n"
       "Bundled configs: " << BundledConfigDir().string() << " (override with the environment variable\n"
       "QUADTUNE_CONFIG_DIR).\n\n"
       "Printed figures (stdout, or stderr with --json): status; for step, per axis, the 10-90 % rise time [s],\n"
       "overshoot [%], 2 % settling time [s], oscillations (maxima above the band) and final error [m]; for\n"
       "sine, the delay [s] and max error [m] over whole periods; for waypoint, the step figures and the\n"
       "arrival time [s] and error after arrival [m]; for wind-hover, max and RMS error [m] per wind level;\n"
       "always the fraction of samples with a motor command at a limit and the control effort [rad/s]; for\n"
       "dclipid, how many samples each HSIC state lambda1..lambda7 was active per axis; and for every closed-loop\n"
       "run the inner-loop steps from hover (rate 1 rad/s for 1 s, attitude 10 deg for 2 s, per body axis, the\n"
       "position loops holding the thrust): rise, overshoot, settling (+-2 %), steady-state error (mean over the\n"
       "last 10 %), the share of samples with a motor at a limit and the commands' range (JSON inner_loop_steps).\n"
       "Replays print the end state.\n\n"
       "Exit codes: 0 ok; 1 bad input (one line on stderr naming FILE:LINE); 2 usage (bad command line);\n"
       "3 the run diverged (status printed; --out and --plot are still written, up to the divergence).\n"
       "Outputs appear only when complete, and never replace an existing file without --force.\n\n"
       "Examples:\n"
       "  quadtune simulate --controller dclipid --scenario step --out step.csv --plot step.png\n"
       "  quadtune simulate --airframe configs/airframes/px4_x500.yaml --controller cascade --scenario sine --json\n"
       "  quadtune simulate --airframe configs/airframes/paper_table1_lag.yaml \\\n"
       "                    --commands ../shared/data/golden/open_loop_maneuvers.csv --out replay.csv --json\n";
  return h.str();
}

int RunSimulate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  const std::optional<po::variables_map> parsed = ParseCommandLine(args, Options(), SimulateHelp(), out);
  if (!parsed) return kExitOk;  // --help
  const po::variables_map& vm = *parsed;
  const bool json = vm["json"].as<bool>();
  std::ostream& text = json ? err : out;
  RunInfo info;
  const std::filesystem::path airframe_path =
      vm.count("airframe") ? std::filesystem::path(vm["airframe"].as<std::string>()) : DefaultAirframePath();
  const AirframeFile airframe = ReadAirframeFile(airframe_path);
  info.airframe_name = airframe.airframe.name;
  info.airframe_file = airframe_path.string();
  if (vm.count("commands")) return RunReplay(vm, airframe, info, text, out);
  return RunClosedLoop(vm, airframe, info, text, out);
}

}  // namespace quadtune::app
