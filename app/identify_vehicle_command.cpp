// `quadtune identify --vehicle`: the whole vehicle from a flight log (optimize/vehicle_identification),
// the motors from the same log's commands (optimize/motor_identification), an airframe file the simulator
// loads (optimize/vehicle_airframe), and the check by replay on this log and on another of the same vehicle.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include <boost/program_options.hpp>

#include "app/cli.hpp"
#include "app/command_line.hpp"
#include "app/identify_command.hpp"
#include "core/format.hpp"
#include "io/airframe_file.hpp"
#include "io/input_error.hpp"
#include "io/json_writer.hpp"
#include "io/log_vehicle.hpp"
#include "io/output_file.hpp"
#include "io/yaml_reader.hpp"
#include "optimize/motor_identification.hpp"
#include "optimize/motor_residuals.hpp"
#include "optimize/vehicle_airframe.hpp"
#include "report/html_pages.hpp"
#include "report/plot.hpp"

namespace po = boost::program_options;

namespace quadtune::app {
namespace {

po::options_description VehicleOptions() {
  po::options_description d("Options", 110, 60);
  d.add_options()
      ("vehicle", po::bool_switch(), "identify the whole vehicle (this mode; without it identify fits the motors only).")
      ("log", po::value<std::string>()->value_name("LOG"),
       "the flight log (required): a Betaflight blackbox CSV (blackbox_decode, or SI columns gyro_x_rad_s, "
       "acc_x_m_s2, omega0_rad_s, motor0_dshot ...), a PX4 ULog or an ArduPilot DataFlash log with gyro, "
       "accelerometer and rotor speed (ESC telemetry) at >= 100 Hz.")
      ("check", po::value<std::string>()->value_name("LOG"),
       "a second log of the same vehicle: the identified model is replayed on it too (cross-validation).")
      ("mass", po::value<double>()->value_name("KG"),
       "the vehicle's mass [kg]: c_T and the inertias in SI. Without it: the normalised form (1 kg, stated).")
      ("arm-length", po::value<double>()->value_name("M"),
       "centre to rotor hub [m]: scales positions and inertias (the frame's aspect |x|/|y| comes from the log "
       "where the tumbling determines J_y/J_x, else a square X). Without it: 0.1 m (stated).")
      ("rotor-offsets", po::value<std::string>()->value_name("X,Y"),
       "the hubs' |x| and |y| from the centre [m], for a frame you have measured (instead of --arm-length).")
      ("start", po::value<double>()->value_name("S"), "identification window: log time >= S [s] (default: the whole log).")
      ("end", po::value<double>()->value_name("S"), "identification window: log time <= S [s].")
      ("thrust-start", po::value<double>()->value_name("S"),
       "window for c_T/m [s] (default: --start): include a hover, where thrust balances the weight; a throw's "
       "free fall alone determines c_T/m poorly.")
      ("thrust-end", po::value<double>()->value_name("S"), "window for c_T/m, end [s] (default: --end).")
      ("motor-start", po::value<double>()->value_name("S"), "motor fit window start [s] (default: --start).")
      ("motor-end", po::value<double>()->value_name("S"), "motor fit window end [s] (default: --end).")
      ("replay-start", po::value<double>()->value_name("S"), "replay window start [s], on both logs (default: --start).")
      ("replay-end", po::value<double>()->value_name("S"), "replay window end [s] (default: --end).")
      ("horizon", po::value<double>()->value_name("S")->default_value(0.05, "0.05"),
       "replay horizon [s]: each prediction restarts from the logged rates and runs this long.")
      ("gyro-lowpass-hz", po::value<double>()->value_name("HZ"),
       "the first-order low-pass the logged gyro went through [Hz] (default: from the log's parameters; "
       "0 = none).")
      ("poles", po::value<int>()->value_name("N")->default_value(0), "motor magnet count, for eRPM columns (e.g. 14).")
      ("per-rotor-thrust", po::bool_switch(),
       "fit c_T/m per rotor (default: one for all rotors, which a throw determines to a few per cent).")
      ("name", po::value<std::string>()->value_name("NAME")->default_value("identified"), "the airframe's name.")
      ("out", po::value<std::string>()->value_name("DIR"),
       "write into DIR: airframe.yaml, report.txt, replay.csv, report.html (all of it on one page) and the plots replay_fit.png (and replay_check.png "
       "with --check) and pulse_NN.png (the body rates logged and replayed around each motor pulse of the motor fit).")
      ("no-plots", po::bool_switch(), "with --out: skip the PNG plots.")
      ("json", po::bool_switch(), "print ONE JSON object with every figure on stdout; the text goes to stderr.")
      ("force", po::bool_switch(), "overwrite existing files in --out (never done without it).")
      ("help,h", "this help.");
  return d;
}

std::string VehicleHelp() {
  std::ostringstream h;
  h << "quadtune identify --vehicle: the airframe from a flight log. From the rotor speeds Omega_i, the gyro and\n"
       "the accelerometer it fits, per rotor and body axis, the angular acceleration per Omega_i^2 (the control\n"
       "effectiveness G1), the yaw reaction to rotor acceleration (G2), the specific thrust c_T/m, the tumbling\n"
       "body's inertia ratios and the rotor telemetry's lag, each with a 95 % interval or the reason it has none;\n"
       "from the motor commands against Omega_i the motor lag, delay and throttle map; then writes an airframe\n"
       "file that simulate and tune load, and replays the model against the log (and a second log).\n\n"
       "Usage:\n"
       "  quadtune identify --vehicle --log LOG [--check LOG2] [--mass KG] [--arm-length M]\n"
       "                    [--start S] [--end S] [--gyro-lowpass-hz HZ] [--out DIR] [--json] [--force]\n\n"
    << VehicleOptions()
    << "\nWhat the log can and cannot give: accelerations per Omega^2 and ratios of inertias. Kilograms and metres\n"
       "come from --mass and --arm-length; without them the airframe is normalised (1 kg, 0.1 m): the rate loops\n"
       "and the hover behave exactly as identified, only newtons, kg and kg m^2 are scaled. airframe.yaml says\n"
       "under sources: how each number was obtained and which are ASSUMED. It carries the 95 % intervals a\n"
       "tuning spread draws from (spread: airframe_from_identified_intervals and motor_from_identified_intervals).\n\n"
       "Replay: from each point of the window the model, driven by the logged rotor speeds, predicts the body\n"
       "rates --horizon ahead; NRMSE fit % per axis, beside the fit of 'the rate holds' that it must beat. The\n"
       "same again with the rotor speeds predicted from the logged commands through the identified motors.\n\n"
       "Exit codes: 0 ok; 1 bad input (one line naming the file); 2 usage. Outputs appear only when complete\n"
       "and never replace a file without --force.\n\n"
       "Example (from the checkout folder, ../shared beside it; the throw of a 5-inch quad, motors pulsed in\n"
       "turn in free fall from 1.44 s; its gyro went through a 100 Hz PT1):\n"
       "  quadtune identify --vehicle --log ../shared/data/flight-logs/LOG00258_flight.csv \\\n"
       "      --check ../shared/data/flight-logs/LOG00262_flight.csv --gyro-lowpass-hz 100 \\\n"
       "      --start 1.1 --end 1.95 --motor-end 2.1 --thrust-end 8.25 --mass 0.6 --arm-length 0.11 --out id-258\n"
       "The throw's pulses (1.44-1.95 s, open loop) determine the effectiveness; the flight after it adds the\n"
       "hover that determines c_T/m; the pulses with the first 0.15 s of closed loop give the motors.\n";
  return h.str();
}

double OptionalDouble(const po::variables_map& vm, const char* key, double fallback) {
  return vm.count(key) ? vm[key].as<double>() : fallback;
}

Eigen::Vector2d RotorOffsets(const std::string& text) {
  double x = 0.0, y = 0.0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf%c", &x, &y, &tail) != 2 || !(x > 0.0 && y > 0.0)) {
    throw UsageError("--rotor-offsets: expected X,Y (two positive lengths in m, e.g. 0.061,0.092), found " + Quoted(text));
  }
  return {x, y};
}

// The 99.5th percentile of every rotor's logged speed: the fastest the motors were seen to run.
double FastestRotor(const VehicleLog& log) {
  std::vector<double> speeds;
  for (const Eigen::Vector4d& w : log.rotor_speed_rad_s) speeds.insert(speeds.end(), w.data(), w.data() + 4);
  if (speeds.empty()) return 0.0;
  const auto k = static_cast<std::ptrdiff_t>(0.995 * static_cast<double>(speeds.size() - 1));
  std::nth_element(speeds.begin(), speeds.begin() + k, speeds.end());
  return speeds[static_cast<std::size_t>(k)];
}

std::string EstimateText(const Estimate& e) {
  if (!e.has_interval) return Format("%6.1f (no interval)   ", 1e3 * e.value);
  return Format("%6.1f [%5.1f, %5.1f]", 1e3 * e.value, 1e3 * e.lower_95, 1e3 * e.upper_95);
}

// Each rotor's motor fitted alone (the airframe takes the joint fit: one motor model for all four).
std::string PerRotorMotors(const std::vector<MotorChannel>& channels) {
  std::string text = "each motor alone:            T_rise [ms]           T_fall [ms]           delay [ms]\n";
  for (std::size_t i = 0; i < channels.size(); ++i) {
    try {
      const MotorIdentificationSummary s = IdentifyMotor({channels[i]}, {});
      const MotorFit& f = s.joint;
      if (!s.usable()) {
        text += Format("  motor %zu    not fitted: %s\n", i, f.message.c_str());
        continue;
      }
      text += Format("  motor %zu    %2d steps  %s  %s  %s\n", i, f.steps, EstimateText(f.time_constant_s).c_str(),
                     f.separate_fall ? EstimateText(f.time_constant_fall_s).c_str() : "  (one T_m)          ",
                     EstimateText(f.delay_s).c_str());
    } catch (const std::invalid_argument& e) {
      text += Format("  motor %zu    not fitted: %s\n", i, OneLine(e.what()).c_str());
    }
  }
  return text;
}

// The motors from the logged commands against the rotor speeds, inside [start, end].
// `per_rotor` gets each motor fitted alone.
std::optional<MotorIdentificationSummary> IdentifyLogMotors(const VehicleLogRead& read, double start_s, double end_s,
                                                            std::string& per_rotor, std::ostream& err) {
  if (read.throttle[0].empty()) {
    err << "identify: note: the log has no motor commands: the airframe gets an ideal motor\n";
    return std::nullopt;
  }
  std::vector<MotorChannel> channels(4);
  for (std::size_t i = 0; i < 4; ++i) {
    channels[i].name = "motor " + std::to_string(i);
    for (std::size_t k = 0; k < read.log.time_s.size(); ++k) {
      const double t = read.log.time_s[k];
      if (t < start_s || t > end_s) continue;
      channels[i].time_s.push_back(t);
      channels[i].throttle.push_back(read.throttle[i][k]);
      channels[i].speed_rad_s.push_back(read.log.rotor_speed_rad_s[k][static_cast<Eigen::Index>(i)]);
    }
  }
  try {
    MotorIdentificationSummary s = IdentifyMotor(channels, {});
    if (s.usable()) {
      per_rotor = PerRotorMotors(channels);
      return s;
    }
    err << "identify: note: no usable motor step in the motor window (" << s.joint.message
        << "): the airframe gets an ideal motor; set --motor-start/--motor-end around the motor pulses\n";
  } catch (const std::invalid_argument& e) {
    err << "identify: note: motor identification not possible (" << OneLine(e.what()) << "): ideal motor\n";
  }
  return std::nullopt;
}

// The log with its rotor speeds replaced by those the identified motors give for the logged commands.
VehicleLog ThroughMotors(const VehicleLogRead& read, const MotorModel& motor) {
  VehicleLog log = read.log;
  const std::size_t n = log.time_s.size();
  for (std::size_t i = 0; i < 4; ++i) {
    MotorSegment segment;
    segment.time_s = log.time_s;
    segment.throttle_before = read.throttle[i][0];
    for (std::size_t k = 1; k < n; ++k) {
      if (read.throttle[i][k] != read.throttle[i][k - 1]) {
        segment.change_time_s.push_back(log.time_s[k]);
        segment.change_throttle.push_back(read.throttle[i][k]);
      }
    }
    std::vector<double> speed(n);
    SimulateMotorSegment(segment, motor.time_constant_s, motor.FallTimeConstant(), motor.delay_s,
                         read.log.rotor_speed_rad_s[0][static_cast<Eigen::Index>(i)], motor.throttle_slope_rad_s,
                         motor.throttle_offset_rad_s, speed.data());
    for (std::size_t k = 0; k < n; ++k) log.rotor_speed_rad_s[k][static_cast<Eigen::Index>(i)] = speed[k];
  }
  return log;
}

struct Replay {
  std::string label;  ///< "LOG00258_flight.csv, rotor speeds as logged"
  ReplaySummary summary;
};

std::string ReplayTable(const std::vector<Replay>& replays) {
  std::string t = "replay (NRMSE fit %, higher is better; 'hold' = the rate holds over the horizon):\n";
  t += Format("  %-58s %7s %7s %7s   %7s %7s %7s\n", "", "roll", "pitch", "yaw", "hold r", "hold p", "hold y");
  for (const Replay& r : replays) {
    const ReplaySummary& s = r.summary;
    t += Format("  %-58s %7.1f %7.1f %7.1f   %7.1f %7.1f %7.1f\n", r.label.c_str(), s.fit_percent[0], s.fit_percent[1],
                s.fit_percent[2], s.hold_fit_percent[0], s.hold_fit_percent[1], s.hold_fit_percent[2]);
  }
  return t;
}

std::string ReplayCsv(const std::vector<Replay>& replays) {
  std::string csv = "replay,time_s,axis,logged_rad_s,predicted_rad_s\n";
  const char* axes[3] = {"roll", "pitch", "yaw"};
  for (std::size_t r = 0; r < replays.size(); ++r) {
    const ReplaySummary& s = replays[r].summary;
    for (std::size_t k = 0; k < s.time_s.size(); ++k) {
      for (int a = 0; a < 3; ++a) {
        csv += Format("%zu,%.6f,%s,%.6g,%.6g\n", r, s.time_s[k], axes[a], s.logged_rad_s[k][a], s.predicted_rad_s[k][a]);
      }
    }
  }
  return csv;
}

// Roll, pitch and yaw rate, logged and replayed, over [from_s, to_s] of the replay.
std::vector<PlotPanel> RatePanels(const ReplaySummary& s, double from_s, double to_s) {
  const char* axes[3] = {"roll rate p [rad/s]", "pitch rate q [rad/s]", "yaw rate r [rad/s]"};
  std::vector<PlotPanel> panels;
  for (int a = 0; a < 3; ++a) {
    PlotPanel panel;
    panel.x_label = "log time t [s]";
    panel.y_label = axes[a];
    PlotCurve logged, predicted;
    logged.label = "logged gyro";
    logged.colour = "#000000";
    logged.width = 1.0;
    predicted.label = Format("model (fit %.1f %% over the window)", s.fit_percent[static_cast<std::size_t>(a)]);
    predicted.colour = "#d62728";
    for (std::size_t k = 0; k < s.time_s.size(); ++k) {
      if (s.time_s[k] < from_s || s.time_s[k] > to_s) continue;
      logged.x.push_back(s.time_s[k]);
      logged.y.push_back(s.logged_rad_s[k][a]);
      predicted.x.push_back(s.time_s[k]);
      predicted.y.push_back(s.predicted_rad_s[k][a]);
    }
    panel.curves = {logged, predicted};
    panels.push_back(panel);
  }
  return panels;
}

void PlotReplay(const Replay& replay, OutputFile& file) {
  PlotFigure figure;
  figure.title = "replay: " + replay.label + " (each horizon restarts from the logged rates)";
  figure.panels = RatePanels(replay.summary, -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
  PlotPanels(figure, file);
}

// One figure per motor pulse the motor fit used: the body rates around it, logged and replayed (rotor speeds as
// logged), and the pulsed rotor's speed.
void PlotPulse(const StepResult& pulse, const ReplaySummary& replay, const VehicleLog& log, OutputFile& file) {
  const double from_s = pulse.step.step_times_s.front() - 0.03;
  const double to_s = std::min(from_s + 0.2, replay.time_s.empty() ? from_s : replay.time_s.back());  // panels alike
  const auto motor = static_cast<Eigen::Index>(pulse.step.channel);
  PlotFigure figure;
  figure.title = Format("motor %d pulse at %.3f s: body rates logged and replayed, and its rotor speed", pulse.step.channel,
                        pulse.step.step_times_s.front());
  figure.height_px = 1100;
  figure.panels = RatePanels(replay, from_s, to_s);
  PlotPanel speed;
  speed.x_label = "log time t [s]";
  speed.y_label = Format("rotor %d speed [rad/s]", pulse.step.channel);
  PlotCurve measured;
  measured.label = "logged (ESC telemetry)";
  measured.colour = "#1f77b4";
  for (std::size_t k = 0; k < log.time_s.size(); ++k) {
    if (log.time_s[k] < from_s || log.time_s[k] > to_s) continue;
    measured.x.push_back(log.time_s[k]);
    measured.y.push_back(log.rotor_speed_rad_s[k][motor]);
  }
  speed.curves = {measured};
  figure.panels.push_back(speed);
  PlotPanels(figure, file);
}

void JsonParameter(JsonWriter& j, const VehicleParameter& p) {
  j.BeginObject().Field("name", p.name).Field("unit", p.unit).BoolField("determined", p.determined);
  if (p.determined) {
    JsonEstimate(j, "estimate", p.estimate);
  } else {
    j.Field("why_not", p.why_not);
  }
  j.EndObject();
}

void Json(std::ostream& out, const VehicleIdentificationSummary& s, const VehicleAirframe& airframe,
          const std::optional<MotorIdentificationSummary>& motors, const std::vector<Replay>& replays,
          const std::vector<std::string>& written) {
  JsonWriter j(out);
  j.BeginDocument("identify --vehicle");
  j.Key("parameters").BeginArray();
  for (const VehicleParameter* p : s.Parameters()) JsonParameter(j, *p);
  j.EndArray();
  j.Key("axes").BeginArray();
  for (std::size_t a = 0; a < 4; ++a) {
    const VehicleAxisFit& f = s.axes[a];
    j.BeginObject().Field("axis", VehicleAxisName(static_cast<VehicleAxis>(a))).BoolField("fitted", f.fitted);
    j.IntegerField("samples", f.samples).Field("condition_number", f.condition_number).Field("rmse", f.rmse);
    j.Field("r_squared", f.r_squared).Field("noise", f.noise).Field("interval_inflation", f.interval_inflation).EndObject();
  }
  j.EndArray();
  const Airframe& a = airframe.airframe;
  j.Key("airframe").BeginObject().BoolField("normalised", airframe.normalised).Field("mass_kg", a.mass_kg);
  j.Key("inertia_kg_m2").BeginArray().Number(a.inertia_kg_m2.x()).Number(a.inertia_kg_m2.y()).Number(a.inertia_kg_m2.z()).EndArray();
  j.Field("thrust_coefficient_N_per_rad2_s2", a.thrust_coefficient_N_per_rad2_s2);
  j.Field("torque_coefficient_Nm_per_rad2_s2", a.torque_coefficient_Nm_per_rad2_s2);
  j.Field("rotor_inertia_kg_m2", a.rotor_inertia_kg_m2);
  j.Field("motor_time_constant_s", a.motor.time_constant_s).Field("motor_delay_s", a.motor.delay_s);
  j.BoolField("motor_identified", motors.has_value());
  j.Key("notes").BeginArray();
  for (const std::string& n : airframe.notes) j.String(n);
  j.EndArray().EndObject();
  j.Key("replays").BeginArray();
  for (const Replay& r : replays) {
    j.BeginObject().Field("label", r.label).IntegerField("horizons", r.summary.horizons);
    j.Key("fit_percent").BeginArray();
    for (double f : r.summary.fit_percent) j.Number(f);
    j.EndArray().Key("hold_fit_percent").BeginArray();
    for (double f : r.summary.hold_fit_percent) j.Number(f);
    j.EndArray().EndObject();
  }
  j.EndArray();
  j.Key("written").BeginArray();
  for (const std::string& w : written) j.String(w);
  j.EndArray().EndObject();
  out << "\n";
}

// The identification's and the replay's options from the command line, checked (a usage error otherwise).
void ReadVehicleOptions(const po::variables_map& vm, VehicleIdentificationOptions& options,
                        ReplayOptions& replay_options) {
  for (const char* key : {"mass", "arm-length"}) {
    if (vm.count(key) && !(vm[key].as<double>() > 0.0 && std::isfinite(vm[key].as<double>()))) {
      throw UsageError(std::string("--") + key + ": expected a positive number, found " + Format("%g", vm[key].as<double>()));
    }
  }
  const double horizon_s = vm["horizon"].as<double>();
  if (!(horizon_s > 0.0 && horizon_s <= 1.0)) throw UsageError(Format("--horizon: expected 0 < S <= 1 s, found %g", horizon_s));

  options.start_s = OptionalDouble(vm, "start", options.start_s);
  options.end_s = OptionalDouble(vm, "end", options.end_s);
  options.shared_thrust = !vm["per-rotor-thrust"].as<bool>();
  try {
    options.Validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--start/--end: ") + e.what());
  }
  replay_options.start_s = OptionalDouble(vm, "replay-start", options.start_s);
  replay_options.end_s = OptionalDouble(vm, "replay-end", options.end_s);
  replay_options.horizon_s = horizon_s;
}

// The identification over the window, and c_T/m over --thrust-start/--thrust-end when given.
VehicleIdentificationSummary IdentifyOverWindows(const po::variables_map& vm, const VehicleLog& log,
                                                 const VehicleIdentificationOptions& options,
                                                 const std::filesystem::path& log_path) {
  VehicleIdentificationSummary summary;
  try {
    summary = IdentifyVehicle(log, options);
  } catch (const std::invalid_argument& e) {
    throw InputError(log_path.string() + ": " + OneLine(e.what()));
  }
  if (vm.count("thrust-start") || vm.count("thrust-end")) {
    VehicleIdentificationOptions thrust = options;
    thrust.start_s = OptionalDouble(vm, "thrust-start", options.start_s);
    thrust.end_s = OptionalDouble(vm, "thrust-end", options.end_s);
    thrust.axes = {false, false, false, true};
    try {
      const VehicleIdentificationSummary t = IdentifyVehicle(log, thrust);
      summary.specific_thrust = t.specific_thrust;
      summary.axes[static_cast<std::size_t>(VehicleAxis::kThrust)] = t.axes[static_cast<std::size_t>(VehicleAxis::kThrust)];
      summary.notes.push_back(Format("c_T/m from the thrust window %.3f .. %.3f s", t.window_start_s, t.window_end_s));
    } catch (const std::invalid_argument& e) {
      throw InputError(log_path.string() + ": thrust window: " + OneLine(e.what()));
    }
  }
  return summary;
}

}  // namespace

int RunIdentifyVehicle(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  const std::optional<po::variables_map> parsed = ParseCommandLine(args, VehicleOptions(), VehicleHelp(), out);
  if (!parsed) return kExitOk;
  const po::variables_map& vm = *parsed;
  if (!vm.count("log")) throw UsageError("--log: expected the flight log to identify the vehicle from, found none");
  const bool json = vm["json"].as<bool>(), force = vm["force"].as<bool>();
  std::ostream& text = json ? err : out;
  if (vm["no-plots"].as<bool>() && !vm.count("out")) throw UsageError("--no-plots: expected --out beside it");
  if (const std::string name = vm["name"].as<std::string>(); !IsPlainName(name)) {
    throw UsageError("--name: expected " + PlainNameExpected("it names the airframe") + ", found " + Quoted(name));
  }
  VehicleIdentificationOptions options;
  ReplayOptions replay_options;
  ReadVehicleOptions(vm, options, replay_options);

  // Outputs are reserved before any work (an existing file without --force fails now).
  std::optional<std::filesystem::path> folder;
  std::unique_ptr<OutputFile> yaml, report, csv, html, plot_fit, plot_check;
  if (vm.count("out")) {
    folder = vm["out"].as<std::string>();
    RequireOutputFolder(*folder);
    yaml = std::make_unique<OutputFile>(*folder / "airframe.yaml", force);
    html = std::make_unique<OutputFile>(*folder / "report.html", force);
    report = std::make_unique<OutputFile>(*folder / "report.txt", force);
    csv = std::make_unique<OutputFile>(*folder / "replay.csv", force);
    if (!vm["no-plots"].as<bool>()) {
      plot_fit = std::make_unique<OutputFile>(*folder / "replay_fit.png", force);
      if (vm.count("check")) plot_check = std::make_unique<OutputFile>(*folder / "replay_check.png", force);
    }
  }

  VehicleLogRequest request;
  request.motor_poles = vm["poles"].as<int>();
  if (vm.count("gyro-lowpass-hz")) request.gyro_lowpass_cutoff_hz = vm["gyro-lowpass-hz"].as<double>();
  auto read_log = [&](const std::filesystem::path& path) {
    VehicleLogRead read = ReadVehicleLog(path, request);
    err << "identify: " << path.string() << ": " << read.source << "\n";
    for (const std::string& note : read.notes) err << "identify: note: " << note << "\n";
    return read;
  };
  const std::filesystem::path log_path = vm["log"].as<std::string>();
  const VehicleLogRead read = read_log(log_path);
  VehicleIdentificationSummary summary = IdentifyOverWindows(vm, read.log, options, log_path);
  std::string report_text = summary.FullReport();
  if (!summary.usable()) {
    text << report_text;
    throw InputError(log_path.string() + ": the window gives no usable vehicle model (report above)");
  }

  std::string per_rotor_motors;
  const std::optional<MotorIdentificationSummary> motors =
      IdentifyLogMotors(read, OptionalDouble(vm, "motor-start", options.start_s), OptionalDouble(vm, "motor-end", options.end_s),
                        per_rotor_motors, err);
  VehicleAirframeOptions airframe_options;
  airframe_options.name = vm["name"].as<std::string>();
  if (vm.count("mass")) airframe_options.mass_kg = vm["mass"].as<double>();
  if (vm.count("arm-length")) airframe_options.arm_length_m = vm["arm-length"].as<double>();
  if (vm.count("rotor-offsets")) airframe_options.rotor_offset_m = RotorOffsets(vm["rotor-offsets"].as<std::string>());
  airframe_options.observed_speed_max_rad_s = FastestRotor(read.log);
  if (motors) airframe_options.motor = motors->Model();
  VehicleAirframe airframe;
  try {
    airframe = AirframeFromVehicle(summary, airframe_options);
  } catch (const std::invalid_argument& e) {
    text << report_text;
    throw InputError(log_path.string() + ": no airframe: " + OneLine(e.what()));
  }
  if (motors) {
    report_text += "\nmotors (logged commands against rotor speeds; the airframe takes the joint fit):\n" +
                   motors->BriefReport() + per_rotor_motors;
  }

  // Replays: this log and the check log, rotor speeds as logged and through the identified motors.
  const VehicleModel model = summary.Model();
  std::vector<Replay> replays;
  auto replay = [&](const VehicleLogRead& r, const std::filesystem::path& path) {
    const std::string name = path.filename().string();
    try {
      replays.push_back({name + ", rotor speeds as logged", ReplayFit(model, r.log, replay_options)});
      if (motors && !r.throttle[0].empty()) {
        replays.push_back({name + ", rotor speeds from commands via motors", ReplayFit(model, ThroughMotors(r, airframe.airframe.motor), replay_options)});
      }
    } catch (const std::invalid_argument& e) {
      throw InputError(path.string() + ": replay: " + OneLine(e.what()));
    }
  };
  replay(read, log_path);
  const std::size_t own_replays = replays.size();
  if (vm.count("check")) {
    const std::filesystem::path check_path = vm["check"].as<std::string>();
    replay(read_log(check_path), check_path);
  }
  report_text += "\n" + ReplayTable(replays);
  report_text += "\nairframe (" + std::string(airframe.normalised ? "normalised: no --mass" : "with the given mass") + "):\n";
  for (const auto& [key, how] : airframe.sources) report_text += "  " + key + ": " + how + "\n";
  for (const std::string& note : airframe.notes) report_text += "  note: " + note + "\n";
  text << report_text;

  AirframeFile file;
  file.airframe = airframe.airframe;
  file.description = "Identified by quadtune identify --vehicle from " + log_path.string() +
                     Format(" (window %.3f..%.3f s)", summary.window_start_s, summary.window_end_s) +
                     (airframe.normalised ? "; NORMALISED (no mass given): per kg of vehicle" : "");
  file.rotor_names = airframe.rotor_names;
  file.sources = airframe.sources;
  // The pulses the motor fit used, one plot each (known only now: reserved after the fits).
  std::vector<std::unique_ptr<OutputFile>> pulse_plots;
  std::vector<const StepResult*> pulses;
  if (folder && plot_fit && motors) {
    for (const StepResult& step : motors->steps) {
      if (!step.used || step.step.step_times_s.empty()) continue;
      pulses.push_back(&step);
      pulse_plots.push_back(std::make_unique<OutputFile>(*folder / Format("pulse_%02zu.png", pulses.size()), force));
    }
  }
  std::vector<std::string> written;
  if (folder) {
    const std::string airframe_yaml = AirframeYaml(file);
    yaml->stream() << airframe_yaml;
    report->stream() << "quadtune identify --vehicle " << log_path.string() << "\n" << report_text;
    csv->stream() << ReplayCsv(replays);
    HtmlPage page{.title = "quadtune identify --vehicle: " + log_path.filename().string(),
                  .command_line = TypedCommand("identify", args),
                  .summary = {},
                  .notes = {},
                  .tables = {},
                  .figures = {},
                  .texts = {},
                  .inputs = {{"log", log_path}}};
    page.summary = {{"log", log_path.string()},
                    {"read as", read.source},
                    {"window", Format("%.3f .. %.3f s", summary.window_start_s, summary.window_end_s)},
                    {"airframe written", (*folder / "airframe.yaml").string()}};
    page.notes = read.notes;
    if (vm.count("check")) page.inputs.push_back({"check log", vm["check"].as<std::string>()});
    page.texts = {{"the identification (report.txt)", report_text}, {"airframe.yaml", airframe_yaml}};
    // Each figure also as SVG for report.html (the folder keeps the PNG).
    if (plot_fit) {
      PlotReplay(replays[0], *plot_fit);
      page.figures.push_back({"replay on the fitted log", SvgOf([&](OutputFile& f) { PlotReplay(replays[0], f); })});
    }
    if (plot_check) {
      PlotReplay(replays[own_replays], *plot_check);
      page.figures.push_back(
          {"replay on the --check log", SvgOf([&](OutputFile& f) { PlotReplay(replays[own_replays], f); })});
    }
    for (std::size_t i = 0; i < pulses.size(); ++i) {
      PlotPulse(*pulses[i], replays[0].summary, read.log, *pulse_plots[i]);
      page.figures.push_back({pulse_plots[i]->path().filename().string(), SvgOf([&](OutputFile& f) {
                                PlotPulse(*pulses[i], replays[0].summary, read.log, f);
                              })});
    }
    html->stream() << PageHtml(page);
    std::vector<OutputFile*> files = {yaml.get(), report.get(), csv.get(), html.get(), plot_fit.get(), plot_check.get()};
    for (const auto& p : pulse_plots) files.push_back(p.get());
    for (OutputFile* f : files) {
      if (f == nullptr) continue;
      f->Commit();
      written.push_back(f->path().string());
    }
    err << "identify: wrote";
    for (const std::string& w : written) err << " " << w;
    err << "\n";
  }
  if (json) Json(out, summary, airframe, motors, replays, written);
  return kExitOk;
}

}  // namespace quadtune::app
