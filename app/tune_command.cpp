#include "app/tune_command.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <tuple>

#include <boost/program_options.hpp>
#include <unistd.h>

#include "app/command_line.hpp"
#include "app/mpi_job.hpp"
#include "app/progress_line.hpp"
#include "app/rank_status.hpp"
#include "io/checkpoint.hpp"
#include "app/cli.hpp"
#include "core/format.hpp"
#include "io/config_paths.hpp"
#include "io/gains_file.hpp"
#include "io/input_error.hpp"
#include "io/manifest.hpp"
#include "io/number_text.hpp"
#include "io/output_file.hpp"
#include "report/frequency_plots.hpp"
#include "report/html_pages.hpp"
#include "report/step_plots.hpp"
#include "report/plot.hpp"
#include "io/problem_file.hpp"
#include "io/sha256.hpp"
#include "report/tune_report.hpp"
#include "cost/objective.hpp"
#include "cost/run.hpp"
#include "firmware/parameters.hpp"
#include "firmware/search_space.hpp"
#include "optimize/tuner.hpp"
#include "optimize/validation_wire.hpp"

namespace po = boost::program_options;

namespace quadtune::app {
namespace {

// The one piece of process-wide state of the front end: a signal handler can reach nothing else.
std::atomic<bool> g_stop_requested{false};
std::atomic<int> g_stop_signal{0};  // SIGINT or SIGTERM: the exit code is 128 + it
std::atomic<bool> g_signal_silent{false};  // ranks but 0 of an MPI job: rank 0 says it for all
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free);

void OnInterrupt(int signal) {
  g_stop_signal.store(signal);
  g_stop_requested.store(true);
  if (g_signal_silent.load()) return;
  static const char kMessage[] =
      "\nquadtune tune: stopping after this evaluation; the best result so far will be written "
      "(Ctrl-C or the signal again to quit at once)\n";
  [[maybe_unused]] const ssize_t written = ::write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
}

// SIGINT (Ctrl-C) and SIGTERM (kill, a batch system's time limit) set the tuner's stop flag while the
// search runs, once: the same signal again ends the program at once.
class InterruptGuard {
 public:
  InterruptGuard() {
    g_stop_requested.store(false);
    g_stop_signal.store(0);
    struct sigaction action {};
    action.sa_handler = OnInterrupt;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    installed_int_ = ::sigaction(SIGINT, &action, &previous_int_) == 0;
    installed_term_ = ::sigaction(SIGTERM, &action, &previous_term_) == 0;
  }
  ~InterruptGuard() {
    if (installed_int_) ::sigaction(SIGINT, &previous_int_, nullptr);
    if (installed_term_) ::sigaction(SIGTERM, &previous_term_, nullptr);
  }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  struct sigaction previous_int_ {}, previous_term_ {};
  bool installed_int_ = false, installed_term_ = false;
};

po::options_description Options() {
  po::options_description d("Options", 110, 60);
  d.add_options()
      ("problem", po::value<std::string>()->value_name("P.yaml"),
       "problem file: airframe, starting gains, parameters to tune (+ ties, bounds), scenarios with weights, "
       "robustness spread, hard limits, optimizer stages (format: configs/problems/*.yaml, README 'Tuning'). "
       "A bare name (cascade_paper) means the bundled configs/problems/<name>.yaml. Default: the bundled "
       "dclipid_paper.yaml.")
      ("firmware", po::value<std::string>()->value_name("FW"),
       "the firmware the gains are for: px4, ardupilot, betaflight or none (default: the problem file's "
       "firmware:, else px4/ardupilot when the gains' velocity_pid.thrust_form names one, else none). The search "
       "then keeps to what that firmware holds: its shared parameters tied, bounds inside its documented ranges "
       "(through export's conversion on this airframe), its thrust form and gyro low-pass flown; the report "
       "shows its parameter values. The tuned gains export without --clamp.")
      ("budget", po::value<long long>()->value_name("N"),
       "total evaluation budget, split 2:1 between the global and the local stage (global = round(2N/3), "
       "local = the rest; N >= 2, or N >= 1 with one stage). Default: each stage's max_evaluations in the "
       "problem file (dclipid_paper: 800 + 400).")
      ("seed", po::value<long long>()->value_name("S"),
       "random seed of both stages (stochastic algorithms); default: the problem file's.")
      ("threads", po::value<int>()->value_name("T"),
       "threads flying the runs of one evaluation, 1..256 (the result is bit-identical for any T); default: "
       "the problem file's optimizer.threads.")
      ("global", po::value<std::string>()->value_name("ALG"),
       "global-stage NLopt algorithm (GN_DIRECT_L, GN_CRS2_LM, GN_ISRES, GN_ESCH, GN_MLSL_LDS, ...), or none.")
      ("local", po::value<std::string>()->value_name("ALG"),
       "local-stage NLopt algorithm (LN_BOBYQA, LN_SBPLX, LN_NELDERMEAD, LN_COBYLA, AUGLAG), or none.")
      ("out", po::value<std::string>()->value_name("DIR"),
       "output folder; default out/tune-<problem name>. A folder that is not empty is refused unless --force "
       "(or --resume).")
      ("force", po::bool_switch(), "write into a non-empty --out folder, replacing its files.")
      ("resume", po::bool_switch(),
       "continue the run whose checkpoint.csv is in --out (stopped by Ctrl-C, or with a smaller budget): "
       "stored evaluations are replayed, not flown again; same inputs and seed give the same result.")
      ("json", po::bool_switch(), "print the summary (summary.json) as ONE JSON object on stdout; the human "
                                  "text then goes to stderr.")
      ("quiet", po::bool_switch(), "no progress line and no report: only notes, warnings and errors (and --json).")
      ("help,h", "this help.");
  return d;
}

// ---- options from the command line on top of the problem file's ----

struct Overrides {
  std::string budget_rule = "problem file (each stage's max_evaluations)";
};

void OverrideAlgorithm(const po::variables_map& vm, const char* option, StageOptions& stage, bool& run) {
  if (!vm.count(option)) return;
  const std::string name = vm[option].as<std::string>();
  if (name == "none") {
    run = false;
    return;
  }
  const std::vector<std::string> known = TunerAlgorithms();
  if (std::find(known.begin(), known.end(), name) == known.end()) {
    std::string list;
    for (const std::string& a : known) list += (list.empty() ? "" : ", ") + a;
    throw UsageError(std::string("--") + option + ": expected one of " + list + " or none, found " + Quoted(name));
  }
  stage.algorithm = name;
  run = true;
}

Overrides ApplyOverrides(const po::variables_map& vm, TunerOptions& o) {
  Overrides result;
  OverrideAlgorithm(vm, "global", o.global, o.run_global);
  OverrideAlgorithm(vm, "local", o.local, o.run_local);
  if (!o.run_global && !o.run_local) {
    throw UsageError("--global/--local: expected at least one stage to run, found both disabled");
  }
  if (vm.count("seed")) {
    const long long seed = vm["seed"].as<long long>();
    if (seed < 0 || seed > (1LL << 53)) {
      throw UsageError("--seed: expected a whole number in [0, 2^53], found " + std::to_string(seed));
    }
    o.global.seed = o.local.seed = static_cast<std::uint64_t>(seed);
  }
  if (vm.count("threads")) {
    const int threads = vm["threads"].as<int>();
    if (threads < 1 || threads > 256) throw UsageError("--threads: expected 1..256, found " + std::to_string(threads));
    o.threads = threads;
  }
  if (vm.count("budget")) {
    const long long n = vm["budget"].as<long long>();
    const bool both = o.run_global && o.run_local;
    const long long minimum = both ? 2 : 1;
    if (n < minimum || n > 100000000) {
      throw UsageError("--budget: expected a total of " + std::to_string(minimum) + "..100000000 evaluations" +
                       (both ? " (split 2:1 between the global and the local stage)" : "") + ", found " +
                       std::to_string(n));
    }
    if (both) {
      const long long global = std::llround(2.0 * static_cast<double>(n) / 3.0);
      o.global.max_evaluations = static_cast<int>(global);
      o.local.max_evaluations = static_cast<int>(n - global);
      result.budget_rule = "--budget " + std::to_string(n) + ": global " + std::to_string(global) + " + local " +
                           std::to_string(n - global) + " (2:1)";
    } else {
      (o.run_global ? o.global : o.local).max_evaluations = static_cast<int>(n);
      result.budget_rule = "--budget " + std::to_string(n) + ": all to the " + (o.run_global ? "global" : "local") +
                           " stage (the other is disabled)";
    }
  }
  try {
    o.Validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("options: ") + e.what());
  }
  return result;
}

// ---- the output folder ----

void CheckOutDir(const std::filesystem::path& dir, bool force, bool resume) {
  RequireOutputFolder(dir);
  std::error_code ec;
  if (resume) {
    if (!std::filesystem::exists(dir / "checkpoint.csv", ec)) {
      throw MakeInputError(dir / "checkpoint.csv", 0, "", "the checkpoint of a stopped run (--resume continues the run in --out)",
                           "no such file");
    }
    return;
  }
  if (!std::filesystem::exists(dir, ec) || force) return;
  int entries = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    (void)entry;
    ++entries;
  }
  if (entries > 0) {
    throw MakeInputError(dir, 0, "", "an empty or new folder for the outputs",
                         "one with " + std::to_string(entries) +
                             " entries (pass --force to write into it, or --resume to continue the run there)");
  }
}

// ---- before/after runs on the nominal airframe ----

struct Recorder {
  PositionSeries series;
  void operator()(const Sample& s) {
    series.time_s.push_back(s.time_s);
    for (int i = 0; i < 3; ++i) {
      series.position_W_m[i].push_back(s.state.position_W_m[i]);
      series.setpoint_W_m[i].push_back(s.setpoint.position_W_m[i]);
    }
  }
};

struct Flown {
  ScenarioFigures figures;
  PositionSeries series;
};

Flown Fly(const Problem& problem, const ControllerParams& params, const Scenario& scenario) {
  Recorder recorder;
  ScenarioFigures figures = RunScenario(problem.airframe, params, scenario, problem.simulation, recorder);
  return {std::move(figures), std::move(recorder.series)};
}

std::string CostChange(double from, double to) {
  return Format("%.6g -> %.6g (%s)", from, to, PercentChange(from, to).c_str());
}

std::string StageText(const TunerOptions& o) {
  std::string text;
  if (o.run_global) text += o.global.algorithm + " (" + std::to_string(o.global.max_evaluations) + ")";
  if (o.run_local) text += (text.empty() ? "" : " + ") + o.local.algorithm + " (" + std::to_string(o.local.max_evaluations) + ")";
  return text;
}

std::string RepeatCommand(const po::variables_map& vm, const std::filesystem::path& problem,
                          const std::filesystem::path& out_dir) {
  std::string line = "quadtune tune --problem " + ShellQuoted(AbsolutePathText(problem));
  if (vm.count("budget")) line += " --budget " + std::to_string(vm["budget"].as<long long>());
  if (vm.count("seed")) line += " --seed " + std::to_string(vm["seed"].as<long long>());
  if (vm.count("threads")) line += " --threads " + std::to_string(vm["threads"].as<int>());
  if (vm.count("global")) line += " --global " + ShellQuoted(vm["global"].as<std::string>());
  if (vm.count("local")) line += " --local " + ShellQuoted(vm["local"].as<std::string>());
  return line + " --out " + ShellQuoted(out_dir.string()) + " --force";
}

// The margin re-check appended to manifest.yaml (a top-level key after the manifest's own).
std::string MarginManifest(const MarginCheck& check) {
  if (!check.enabled) return "";
  std::string text = "margin_limits:\n  checked_by: full sweep, nominal airframe at hover\n  hold: ";
  text += check.hold() ? "true\n" : "false  # NOT MET by the tuned gains\n";
  text += "  violations:" + std::string(check.violations.empty() ? " []\n" : "\n");
  for (const std::string& v : check.violations) text += "    - \"" + v + "\"\n";
  return text;
}


// ---- the steps of a run ----

// What a run works on, read and checked before anything is written.
struct TuneRun {
  ProblemFile file;
  TunerOptions options;  // the problem file's, with the command line's overrides (no callbacks)
  Overrides overrides;
  std::filesystem::path out_dir;
  bool resume = false;
};

// --firmware over the problem file's, then the search narrowed to what that firmware holds.
void ApplyFirmware(const po::variables_map& vm, ProblemFile& file) {
  Problem& problem = file.problem;
  if (vm.count("firmware")) {
    const std::string key = vm["firmware"].as<std::string>();
    if (!ParseFirmware(key, problem.firmware)) {
      throw UsageError("--firmware: expected " + std::string(kFirmwareKeys) + ", found " + Quoted(key));
    }
    std::erase_if(file.notes, [](const std::string& n) { return n.rfind("firmware: ", 0) == 0; });
  }
  if (problem.firmware == Firmware::kNone) return;
  try {
    FirmwareSearch search = SearchForFirmware(problem, file.firmware_gyro_cutoff_hz);
    problem = std::move(search.problem);
    for (const std::string& note : search.notes) file.notes.push_back(std::string(FirmwareKey(problem.firmware)) + ": " + note);
  } catch (const std::invalid_argument& e) {
    throw InputError(file.path.string() + ": " + e.what());
  }
}

// `owns_out_dir`: this process writes the outputs (rank 0 of an MPI job; the others never look at the
// folder, which rank 0 may already have filled).
TuneRun ReadTuneRun(const po::variables_map& vm, bool owns_out_dir) {
  TuneRun run;
  run.resume = vm["resume"].as<bool>();
  if (run.resume && vm["force"].as<bool>()) {  // each means the other's opposite: say so rather than pick one
    throw UsageError("--resume and --force: expected one of them (--resume continues the checkpoint in --out; "
                     "--force starts afresh, replacing the folder's files)");
  }
  const std::filesystem::path problem_path =
      vm.count("problem") ? ResolveProblemPath(vm["problem"].as<std::string>()) : DefaultProblemPath();
  run.file = ReadProblemFile(problem_path);
  ApplyFirmware(vm, run.file);
  run.options = run.file.options;
  run.overrides = ApplyOverrides(vm, run.options);
  run.out_dir = vm.count("out") ? std::filesystem::path(vm["out"].as<std::string>())
                                : std::filesystem::path("out") / ("tune-" + run.file.problem.name);
  if (owns_out_dir) CheckOutDir(run.out_dir, vm["force"].as<bool>(), run.resume);
  return run;
}

std::vector<ManifestFile> InputFiles(const ProblemFile& file) {
  return {{"problem", AbsolutePathText(file.path), FileSha256Hex(file.path)},
          {"airframe", AbsolutePathText(file.airframe_path), FileSha256Hex(file.airframe_path)},
          {"gains", AbsolutePathText(file.gains_path), FileSha256Hex(file.gains_path)}};
}

// The firmware changes the search without changing an input file (--firmware): part of what a stored
// cost depends on. "" without one, so that checkpoints of runs without a firmware stay valid.
std::string FirmwareFingerprint(const ProblemFile& file) {
  if (file.problem.firmware == Firmware::kNone) return "";
  return std::string("\nfirmware ") + FirmwareKey(file.problem.firmware) + " " +
         ShortestText(file.firmware_gyro_cutoff_hz);
}

// The checkpoint in the output folder (created when `writes`), for the objective's parameters and these
// inputs. Not `writes` (the ranks of an MPI job but rank 0): read when resuming, kept in memory.
Checkpoint OpenCheckpoint(const TuneRun& run, const Objective& objective, const std::vector<ManifestFile>& inputs,
                          bool writes) {
  std::vector<std::string> names;
  for (const ParameterInfo& p : objective.parameters()) names.push_back(p.name);
  // The cost of a point depends on these inputs and on the program, nothing else.
  const std::string fingerprint =
      Sha256Hex("quadtune " + QuadtuneVersion() + "\n" + inputs[0].sha256 + "\n" + inputs[1].sha256 + "\n" +
                inputs[2].sha256 + FirmwareFingerprint(run.file));
  std::error_code ec;
  if (writes) std::filesystem::create_directories(run.out_dir, ec);
  if (ec) throw MakeInputError(run.out_dir, 0, "", "a folder we can create for the outputs", ec.message());
  return Checkpoint(run.out_dir / "checkpoint.csv", run.resume ? Checkpoint::Mode::kResume : Checkpoint::Mode::kCreate,
                    fingerprint, names, writes);
}

void PrintProblem(std::ostream& text, std::ostream& err, const TuneRun& run, const Objective& objective,
                  const Checkpoint& checkpoint, int ranks) {
  const ProblemFile& file = run.file;
  const Problem& problem = file.problem;
  for (const std::string& note : file.notes) err << "note: " << note << "\n";
  text << "problem:    " << problem.name << " (" << file.path.string() << ")\n"
       << "airframe:   " << problem.airframe.name << " (" << file.airframe_path.string() << ")\n"
       << "controller: " << FamilyName(problem.initial) << ", starting from " << file.gains_path.string() << "\n"
       << "search:     " << objective.dimension() << " parameters (+ " << problem.ties.size() << " tied), "
       << objective.runs_per_evaluation() << " runs per evaluation, " << StageText(run.options) << " evaluations, "
       << run.options.threads << (run.options.threads == 1 ? " thread" : " threads")
       << (ranks > 1 ? " in each of " + std::to_string(ranks) + " MPI processes\n" : std::string("\n"));
  if (run.resume) {
    text << "resuming:   " << checkpoint.resumed() << " evaluations stored in " << checkpoint.path().string() << "\n";
  }
}

struct SearchOutcome {
  TunerSummary summary;
  int resumed_evaluations = 0;  // read from the checkpoint
  bool interrupted = false;     // by Ctrl-C (or a checkpoint that could not be written)
};

// The search, every evaluation checkpointed, with the progress line and Ctrl-C. `stop` ends it: the
// signal handler's flag, or over MPI the flag all ranks agreed on (ShareOverRanks).
SearchOutcome RunSearch(const Objective& objective, TunerOptions options, Checkpoint& checkpoint, bool show_progress,
                        std::ostream& err, const std::atomic<bool>& stop) {
  std::optional<InputError> record_error;
  options.cached = [&](const Eigen::VectorXd& x) { return checkpoint.Find(x); };
  options.record = [&](const Eigen::VectorXd& x, const StoredEvaluation& result) {
    if (record_error) return;
    try {
      checkpoint.Record(x, result);
    } catch (const InputError& e) {
      record_error = e;
      g_stop_requested.store(true);  // a run that cannot be checkpointed stops
    }
  };
  SearchProgressLine progress(err, show_progress, options);
  options.progress = [&](const TuneProgress& p) { progress.Update(p, g_stop_requested.load()); };
  options.stop = &stop;
  SearchOutcome outcome;
  outcome.resumed_evaluations = checkpoint.resumed();
  {
    const InterruptGuard guard;
    outcome.summary = Tune(objective, options);
  }
  progress.Finish();
  if (record_error) throw *record_error;
  outcome.interrupted = g_stop_requested.load() || outcome.summary.termination == TerminationReason::kStopped;
  g_stop_requested.store(false);
  return outcome;
}

// The before/after responses of each scenario on the nominal airframe, to plot.
using ScenarioPlots = std::vector<std::pair<std::string, std::vector<LabelledSeries>>>;

struct CheckedResult {
  ControllerParams tuned;
  TuneReport report;
  ScenarioPlots plots;
  InnerLoopStepSet initial_steps, tuned_steps;  ///< rate and attitude steps on the nominal airframe
};

// Rows of the before/after table for the inner-loop steps: scenario rate_step / attitude_step, per body axis.
void AddStepRows(const std::optional<std::array<InnerLoopStepResponse, 3>>& initial,
                 const std::optional<std::array<InnerLoopStepResponse, 3>>& tuned, std::vector<MetricRow>& rows) {
  if (!initial || !tuned) return;
  for (int axis = 0; axis < 3; ++axis) {
    const InnerLoopStepResponse& a = (*initial)[axis];
    const InnerLoopStepResponse& b = (*tuned)[axis];
    const std::string scenario = std::string(InnerLoopName(a.options.loop)) + "_step";
    const std::string unit = InnerLoopUnit(a.options.loop);
    const std::string name = BodyAxisName(axis);
    rows.push_back({scenario, "rise_time_s", name, "s", a.metrics.rise_time_s, b.metrics.rise_time_s, true});
    rows.push_back({scenario, "overshoot_percent", name, "%", a.metrics.overshoot_percent, b.metrics.overshoot_percent, true});
    rows.push_back({scenario, "settling_time_s", name, "s", a.metrics.settling_time_s, b.metrics.settling_time_s, true});
    rows.push_back({scenario, "steady_state_error", name, unit, std::abs(a.steady_state_error), std::abs(b.steady_state_error), true});
    rows.push_back({scenario, "saturated_fraction", name, "", a.saturated_fraction, b.saturated_fraction, true});
  }
}

// The tuned gains checked on every run of the problem, and flown before/after on the nominal airframe.
CheckedResult CheckResult(const TuneRun& run, const Objective& objective, const SearchOutcome& search) {
  const ProblemFile& file = run.file;
  const Problem& problem = file.problem;
  CheckedResult result{.tuned = objective.ParamsFromVector(search.summary.best_x), .report = {}, .plots = {},
                       .initial_steps = {}, .tuned_steps = {}};
  TuneReport& report = result.report;
  report.problem_name = problem.name;
  report.problem_file = file.path.string();
  report.description = file.description;
  report.airframe_name = problem.airframe.name;
  report.airframe_file = file.airframe_path.string();
  report.family = FamilyName(problem.initial);
  report.initial_gains_file = file.gains_path.string();
  report.options = run.options;
  report.resumed = run.resume;
  report.resumed_evaluations = search.resumed_evaluations;
  report.interrupted = search.interrupted;
  report.initial_gains_cost = objective.Evaluate(objective.InitialVector(), run.options.threads);
  report.check = CheckTunedGains(objective, search.summary.best_x, run.options.threads);
  report.parameters = ParameterRows(objective, search.summary);
  report.notes = file.notes;
  report.out_dir = run.out_dir.string();
  for (const ScenarioTerm& term : problem.scenarios) {
    Flown before = Fly(problem, problem.initial, term.scenario), after = Fly(problem, result.tuned, term.scenario);
    const std::vector<MetricRow> rows = CompareFigures(term.scenario, before.figures, after.figures, problem.limits);
    report.before_after.insert(report.before_after.end(), rows.begin(), rows.end());
    result.plots.push_back({term.scenario.name,
                            {{"initial gains", std::move(before.series)}, {"tuned gains", std::move(after.series)}}});
  }
  report.firmware = FirmwareKey(problem.firmware);
  if (problem.firmware != Firmware::kNone) {
    const auto& initial = std::get<CascadeParams>(problem.initial);
    const auto& tuned = std::get<CascadeParams>(result.tuned);
    const std::vector<FirmwareParameter> before = FirmwareValues(problem.firmware, initial, problem.airframe);
    const std::vector<FirmwareParameter> after = FirmwareValues(problem.firmware, tuned, problem.airframe);
    for (std::size_t i = 0; i < after.size(); ++i) {
      const FirmwareParameter& a = after[i];
      report.firmware_values.push_back(
          {.name = a.name, .unit = a.unit, .initial = before[i].value, .tuned = a.value, .min = a.min, .max = a.max});
    }
  }
  // The inner loops stepped alone (acro- and angle-mode-like), initial vs tuned.
  result.initial_steps = InnerLoopSteps(problem.airframe, problem.initial, problem.simulation.physics_rate_hz);
  result.tuned_steps = InnerLoopSteps(problem.airframe, result.tuned, problem.simulation.physics_rate_hz);
  AddStepRows(result.initial_steps.rate, result.tuned_steps.rate, report.before_after);
  AddStepRows(result.initial_steps.attitude, result.tuned_steps.attitude, report.before_after);
  if (report.check.margins.enabled) {
    const std::vector<MetricRow> rows = MarginRows(report.check.margins);
    report.before_after.insert(report.before_after.end(), rows.begin(), rows.end());
  }
  return result;
}

// manifest.yaml but for the hashes of the outputs.
Manifest MakeManifest(const std::vector<std::string>& args, const po::variables_map& vm, const TuneRun& run,
                      std::vector<ManifestFile> inputs, const SearchOutcome& search) {
  const TunerSummary& summary = search.summary;
  Manifest manifest;
  manifest.command_line = TypedCommand("tune", args);
  manifest.repeat = RepeatCommand(vm, run.file.path, run.out_dir);
  manifest.inputs = std::move(inputs);
  manifest.options = run.options;
  manifest.budget_rule = run.overrides.budget_rule;
  manifest.resumed = run.resume;
  manifest.resumed_evaluations = search.resumed_evaluations;
  manifest.termination = TerminationCode(summary.termination);
  manifest.interrupted = search.interrupted;
  manifest.initial_cost = summary.initial_cost;
  manifest.best_cost = summary.best_cost;
  manifest.evaluations = summary.evaluations;
  manifest.cached_evaluations = summary.global.cached_evaluations + summary.local.cached_evaluations;
  return manifest;
}

std::string TunedGainsYaml(const TuneRun& run, const ControllerParams& tuned, const SearchOutcome& search) {
  const Problem& problem = run.file.problem;
  const TunerOptions& options = run.options;
  GainsFile gains;
  gains.params = tuned;
  gains.airframe = problem.airframe.name;
  gains.description = "Tuned by quadtune tune: problem " + problem.name + " (" + run.file.path.filename().string() +
                      "), " + StageText(options) + " evaluations, seeds " + std::to_string(options.global.seed) +
                      "/" + std::to_string(options.local.seed) + "; cost " +
                      CostChange(search.summary.initial_cost, search.summary.best_cost) + "." +
                      (search.interrupted ? " Interrupted: the best point found before the stop." : "");
  return GainsYaml(gains);
}

struct WrittenOutputs {
  std::string summary_json;  // with its newline
  std::string plot_warning;  // why the plots were not drawn ("": they were)
};

// Every output prepared, then committed together; report.outputs lists them.
WrittenOutputs WriteOutputs(const TuneRun& run, const SearchOutcome& search, CheckedResult& result,
                            Manifest manifest) {
  const std::filesystem::path& out_dir = run.out_dir;
  const Problem& problem = run.file.problem;
  TuneReport& report = result.report;
  WrittenOutputs written;
  const std::string gains_text = TunedGainsYaml(run, result.tuned, search);
  const std::string csv_text = BeforeAfterCsv(report.before_after);
  std::vector<std::pair<std::string, std::string>> texts = {{"gains.yaml", gains_text}, {"before_after.csv", csv_text}};
  std::vector<std::unique_ptr<OutputFile>> files;
  for (const auto& [name, content] : texts) {
    files.push_back(std::make_unique<OutputFile>(out_dir / name, true));
    files.back()->stream() << content;
    report.outputs.push_back(name);
  }
  {
    std::vector<ResponseRows> rows;
    for (const LoopResponses& r : report.check.responses) {
      rows.push_back({"initial", LoopKey(r.loop), &r.initial});
      rows.push_back({"tuned", LoopKey(r.loop), &r.tuned});
    }
    const std::string name = "frequency_response.csv";
    files.push_back(std::make_unique<OutputFile>(out_dir / name, true));
    files.back()->stream() << FrequencyResponseCsv("gains", rows);
    report.outputs.push_back(name);
  }
  std::vector<HtmlFigure> figures;
  for (const auto& [scenario, runs] : result.plots) {
    const std::string name = scenario + ".png";
    auto plot = std::make_unique<OutputFile>(out_dir / name, true);
    const std::string title = problem.airframe.name + ", " + report.family + ", " + scenario + ": tuned vs initial gains";
    try {
      PlotRuns(runs, title, *plot);
      figures.push_back({title, SvgOf([&](OutputFile& svg) { PlotRuns(runs, title, svg); })});
    } catch (const InputError& e) {
      written.plot_warning = e.what();
      break;
    }
    files.push_back(std::move(plot));
    report.outputs.push_back(name);
  }
  if (written.plot_warning.empty()) {
    // Rate and attitude steps per body axis, initial vs tuned, with the motor commands.
    for (const bool rate : {true, false}) {
      const auto& a = rate ? result.initial_steps.rate : std::optional(result.initial_steps.attitude);
      const auto& b = rate ? result.tuned_steps.rate : std::optional(result.tuned_steps.attitude);
      if (!a || !b) continue;
      const std::vector<LabelledInnerLoopSteps> runs = {{"initial gains", OverlayColour(0), *a},
                                                        {"tuned gains", OverlayColour(1), *b}};
      const std::string name = std::string(rate ? "rate" : "attitude") + "_steps.svg";
      const std::string title = problem.airframe.name + ", " + report.family + ": " + (rate ? "rate" : "attitude") +
                                " steps per axis, initial vs tuned gains";
      auto plot = std::make_unique<OutputFile>(out_dir / name, true);
      try {
        PlotInnerLoopSteps(runs, title, *plot);
      } catch (const InputError& e) {
        written.plot_warning = e.what();
        break;
      }
      figures.push_back({title, DrawnText(*plot)});
      files.push_back(std::move(plot));
      report.outputs.push_back(name);
    }
  }
  if (written.plot_warning.empty()) {
    // Bode and Nyquist of each loop, initial vs tuned (the loops both measurements have dwells of).
    bool drawn = false;
    for (const LoopResponses& r : report.check.responses) {
      if (r.initial.response.empty() || r.tuned.response.empty()) continue;
      const std::vector<LabelledLoop> loops = {{"initial gains", &r.initial, OverlayColour(0)},
                                               {"tuned gains", &r.tuned, OverlayColour(1)}};
      const std::string title = LoopName(r.loop) + " loop at hover, " + problem.airframe.name + ", " + report.family +
                                (r.full_sweep ? " (full sweep)" : " (coarse sweep; quadtune analyze for the full one)");
      for (const bool bode : {true, false}) {
        const std::string name = (bode ? "bode_" : "nyquist_") + LoopKey(r.loop) + ".svg";
        auto plot = std::make_unique<OutputFile>(out_dir / name, true);
        try {
          const std::string caption = (bode ? "Bode: " : "Nyquist: ") + title;
          PlotPanels(bode ? BodeFigure(loops, caption) : NyquistFigure(loops, caption), *plot);
          figures.push_back({caption, DrawnText(*plot)});
        } catch (const InputError& e) {
          written.plot_warning = e.what();
          break;
        }
        files.push_back(std::move(plot));
        drawn = true;
      }
    }
    if (drawn) report.outputs.push_back("bode_<loop>.svg, nyquist_<loop>.svg");
  }
  report.outputs.push_back("summary.json");
  report.outputs.push_back("manifest.yaml");
  report.outputs.push_back("report.html");
  report.outputs.push_back("checkpoint.csv");
  std::ostringstream summary_json;
  WriteSummaryJson(summary_json, report, search.summary);
  summary_json << "\n";
  written.summary_json = summary_json.str();
  files.push_back(std::make_unique<OutputFile>(out_dir / "summary.json", true));
  files.back()->stream() << written.summary_json;

  manifest.outputs = {{"gains.yaml", "gains.yaml", Sha256Hex(gains_text)},
                      {"before_after.csv", "before_after.csv", Sha256Hex(csv_text)},
                      {"summary.json", "summary.json", Sha256Hex(written.summary_json)}};
  const std::string manifest_text = ManifestYaml(manifest) + MarginManifest(report.check.margins);
  files.push_back(std::make_unique<OutputFile>(out_dir / "manifest.yaml", true));
  files.back()->stream() << manifest_text;
  files.push_back(std::make_unique<OutputFile>(out_dir / "report.html", true));
  files.back()->stream() << TuneHtml(report, search.summary, manifest.command_line, figures, gains_text, manifest_text);
  for (const auto& f : files) f->Commit();
  return written;
}

void PrintReport(std::ostream& text, std::ostream& err, const TuneRun& run, const Objective& objective,
                 const SearchOutcome& search, const TuneReport& report, const WrittenOutputs& written) {
  const Problem& problem = run.file.problem;
  const MarginCheck& margins = report.check.margins;
  text << search.summary.FullReport(objective.parameters());
  for (const auto& [follower, leader] : problem.ties) text << "tied: " << follower << " = " << leader << "\n";
  text << "\nbefore/after on the nominal airframe " << problem.airframe.name << ":\n";
  PrintBeforeAfter(text, report.before_after);
  PrintMarginCheck(text, margins);
  PrintFirmwareValues(text, report.firmware, report.firmware_values);
  for (const FirmwareRow& f : report.firmware_values) {
    if (!(f.tuned >= f.min && f.tuned <= f.max)) {
      err << "warning: " << report.firmware << ": the tuned " << f.name << " = " << ShortestText(f.tuned)
          << " is outside its range [" << ShortestText(f.min) << ", " << ShortestText(f.max)
          << "]; export will refuse it without --clamp (please report this: the search should not reach it)\n";
    }
  }
  if (!margins.hold()) {
    std::string list;
    for (const std::string& v : margins.violations) list += (list.empty() ? "" : "; ") + v;
    err << "warning: the tuned gains do not meet the margin limits on the full sweep (" << list
        << "); the search's coarse estimate said they did (feasible: "
        << (search.summary.best_violation <= 1e-6 ? "yes" : "no") << "). See margin_limits in "
        << (run.out_dir / "summary.json").string() << "\n";
  }
  if (report.check.flies()) {
    text << "\ncheck:      the tuned gains fly all " << report.check.evaluation.runs.size()
         << " runs of the problem (scenarios x airframes) without divergence\n";
  }
  text << "outputs:    " << run.out_dir.string() << "/ ";
  for (std::size_t i = 0; i < report.outputs.size(); ++i) text << (i > 0 ? ", " : "") << report.outputs[i];
  text << "\n";
  if (!written.plot_warning.empty()) err << "warning: plots not drawn: " << written.plot_warning << "\n";
  std::error_code ec;
  if (!std::filesystem::exists(run.out_dir / "checkpoint.csv", ec)) {  // the folder was removed during the run
    err << "warning: " << (run.out_dir / "checkpoint.csv").string()
        << " vanished during the run (the folder was removed or moved): the outputs were written into "
           "a new folder, but this run cannot be resumed\n";
  }
}

// The exit code, with its closing line: diverged (3) before interrupted (130) before ok.
int Conclude(std::ostream& err, const TuneRun& run, const SearchOutcome& search, const TunedGainsCheck& check) {
  if (!check.flies()) {
    std::string list;
    for (const std::string& d : check.diverged) list += (list.empty() ? "" : ", ") + d;
    err << "quadtune tune: the tuned gains diverge in " << list << "; they are written to " << run.out_dir.string()
        << " for inspection but do not fly this problem (raise the budget, narrow the bounds or set limits)\n";
    return kExitDiverged;
  }
  if (search.interrupted) {
    err << "quadtune tune: interrupted after " << search.summary.evaluations << " evaluations; the best result so far "
        << "(cost " << ShortestText(search.summary.best_cost) << ") is written to " << run.out_dir.string()
        << "; continue with the same command and --resume\n";
    return g_stop_signal.load() == SIGTERM ? kExitTerminated : kExitInterrupted;
  }
  return kExitOk;
}

// ---- the inputs, and over MPI: every rank runs the same search, each flying its share of every evaluation ----

// What the search works on: read and checked, the checkpoint open (on every rank of an MPI job; rank 0
// alone checks and fills the output folder).
struct Prepared {
  TuneRun run;
  Objective objective;
  std::vector<ManifestFile> inputs;
  Checkpoint checkpoint;
};

std::unique_ptr<Prepared> Prepare(const po::variables_map& vm, const MpiJob& job) {
  TuneRun run = ReadTuneRun(vm, job.rank() == 0);
  if (job.ranks() > 1) {
    // NLopt checks a time limit on each process's own clock: the ranks could stop at different evaluations.
    for (const auto& [name, stage, on] : {std::tuple("global", &run.options.global, run.options.run_global),
                                          std::tuple("local", &run.options.local, run.options.run_local)}) {
      if (on && stage->max_time_s > 0.0) {
        throw MakeInputError(run.file.path, 0, std::string("optimizer.") + name + ".max_time_s",
                             "no time limit in a tune over several MPI processes (each would stop on its own clock)",
                             ShortestText(stage->max_time_s));
      }
    }
  }
  Objective objective(run.file.problem);  // the problem was validated by the loader
  std::vector<ManifestFile> inputs = InputFiles(run.file);
  Checkpoint checkpoint = OpenCheckpoint(run, objective, inputs, job.rank() == 0);
  return std::make_unique<Prepared>(
      Prepared{std::move(run), std::move(objective), std::move(inputs), std::move(checkpoint)});
}

// Prepare on every rank, then one gather in which every rank takes part whatever happened to it: an error
// on any rank is thrown on every rank as one process would have thrown it (printed once, by rank 0), and
// the ranks resuming must have read the same checkpoint rows, or the searches would part.
std::unique_ptr<Prepared> PrepareOnEveryRank(const po::variables_map& vm, const MpiJob& job) {
  std::unique_ptr<Prepared> prepared;
  std::string mine;
  try {
    prepared = Prepare(vm, job);
    mine = RankResult(prepared->checkpoint.resumed_sha256());
  } catch (...) {
    mine = RankFailure(std::current_exception());
  }
  const std::vector<std::string> rows = ResultsOrFirstFailure(job.AllGather(mine));
  for (std::size_t rank = 1; rank < rows.size(); ++rank) {
    if (rows[rank] != rows[0]) {
      throw MakeInputError(prepared->checkpoint.path(), 0, "",
                           "the same checkpoint rows on every MPI rank (one file all ranks read)",
                           "other rows on rank " + std::to_string(rank) + " (a copy per node that differs?)");
    }
  }
  return prepared;
}

// The exchange of each evaluation (Objective::set_sharing): every rank's share in one all-gather, with
// each rank's stop request (a signal, or a checkpoint it could not write) in the same message, so that
// every rank sees the same requests after the same evaluation and the searches stop together.
ShareExchange ShareOverRanks(const MpiJob& job, std::atomic<bool>& agreed_stop, std::ostream& err) {
  return [&job, &agreed_stop, &err](const EvaluationShare& mine) {
    std::vector<EvaluationShare> all;
    try {
      const std::string stop = {g_stop_requested.load() ? '1' : '0', static_cast<char>(g_stop_signal.load())};
      for (const std::string& bytes : job.AllGather(stop + EncodeEvaluationShare(mine))) {
        if (bytes.size() < 2) throw std::runtime_error("a rank's share of an evaluation is cut short");
        if (bytes[0] == '1') agreed_stop.store(true);
        if (bytes[1] != 0 && g_stop_signal.load() == 0) g_stop_signal.store(static_cast<unsigned char>(bytes[1]));
        all.push_back(DecodeEvaluationShare(std::string_view(bytes).substr(2)));
      }
    } catch (const std::exception& e) {
      // Every rank gathered the same bytes and meets the same error: none can go on with the others.
      err << "quadtune tune: error: the ranks' shares of an evaluation do not decode (" << e.what()
          << "): the MPI job is ended\n";
      err.flush();
      job.Abort(kExitBadInput);
    }
    return all;
  };
}

}  // namespace

std::string TuneHelp() {
  std::ostringstream h;
  h << "quadtune tune: search the gains of a controller for an airframe (NLopt: a global stage, then a local\n"
       "refinement) so that the weighted cost of the problem's scenarios is lowest, and write the result.\n\n"
       "Usage:\n"
       "  quadtune tune [--problem P.yaml] [--firmware FW] [--budget N] [--seed S] [--threads T] [--global ALG]\n"
       "                [--local ALG] [--out DIR] [--json] [--force] [--resume] [--quiet]\n\n"
    << Options()
    << "\nWith no options it tunes the bundled default problem, configs/problems/dclipid_paper.yaml: DCLIPID on the\n"
       "paper airframe, the tanh outer laws and HSIC rule parameters, judged by the paper's step and sine (Fig. 8)\n"
       "on the nominal airframe and one with mass and inertia drawn +-10 %.\n\n"
       "Written into DIR (each file complete or absent):\n"
       "  gains.yaml        the tuned gains (quadtune simulate --controller DIR/gains.yaml)\n"
       "  before_after.csv  every figure of every scenario, initial vs tuned gains, nominal airframe\n"
       "  summary.json      the search: per stage algorithm, termination, costs, evaluations, time; parameters\n"
       "  <scenario>.png    tuned vs initial responses (x, y, z against time; needs gnuplot)\n"
       "  rate_steps.svg, attitude_steps.svg  each loop stepped alone per body axis (1 rad/s, 10 deg), initial vs\n"
       "                    tuned, with the motor commands; their rise, overshoot, settling in before_after.csv\n"
       "  frequency_response.csv  initial and tuned: every dwell of each loop's sweep, L, S, T and the fit\n"
       "  bode_<loop>.svg, nyquist_<loop>.svg  initial vs tuned per loop (rate_roll ... position_z): PM, GM, Ms\n"
       "                    marked; the full sweep for loops with margin limits, else the coarse one\n"
       "  manifest.yaml     inputs with SHA-256, program version, compiler, options used, command line\n"
       "  report.html       one self-contained page of all of it: summary, tables, every figure, gains.yaml and\n"
       "                    manifest.yaml (inline SVG; no script, no network access)\n"
       "  checkpoint.csv    every evaluation, appended as it happens (what --resume replays)\n\n"
       "Progress (stage, evaluations, best cost, elapsed and remaining time) is shown on stderr when it is a\n"
       "terminal. Ctrl-C (SIGINT) or SIGTERM ends the search: the best result so far is written (exit 130, or 143\n"
       "for SIGTERM) and --resume continues it; the same signal a second time quits at once.\n"
       "After the search the tuned gains fly every scenario on every airframe of the problem; a divergence is\n"
       "reported and exits 3.\n\n"
       "Over MPI (a build with MPI): mpirun -np P quadtune tune ... runs the same search in P processes, each\n"
       "flying its share of the runs (and margin loops) of every evaluation with --threads threads; one\n"
       "all-gather per evaluation brings the others' results, so every process has the same cost to the bit.\n"
       "Rank 0 alone prints, checkpoints and writes: the same gains.yaml and summary.json as one process. It pays\n"
       "when an evaluation has many runs (a spread of airframes); a stage time limit is refused (as root add\n"
       "--allow-run-as-root; docs/validation.md section 7).\n\n"
       "Exit codes: 0 ok; 1 bad input (one line on stderr naming FILE:LINE); 2 usage (bad command line);\n"
       "3 the tuned gains diverge in a scenario of the problem (outputs written); 130 interrupted by Ctrl-C, 143 by\n"
       "SIGTERM (outputs written).\n\n"
       "Examples:\n"
       "  quadtune tune --out out/tune --force\n"
       "  quadtune tune --problem cascade_paper --budget 600 --seed 2 --json > summary.json\n"
       "  quadtune tune --problem cascade_paper --firmware px4 --out out/px4   # gains PX4 can hold\n"
       "  quadtune tune --problem configs/problems/cascade_robust_lag.yaml --out out/robust --resume\n";
  return h.str();
}

int RunTune(const std::vector<std::string>& args, std::ostream& out, std::ostream& err, const MpiJob& job) {
  const std::optional<po::variables_map> parsed = ParseCommandLine(args, Options(), TuneHelp(), out);
  if (!parsed) return kExitOk;  // --help
  const po::variables_map& vm = *parsed;
  const bool json = vm["json"].as<bool>(), quiet = vm["quiet"].as<bool>();
  std::ostringstream discarded;
  std::ostream& text = quiet ? discarded : (json ? err : out);

  std::unique_ptr<Prepared> prepared = job.ranks() > 1 ? PrepareOnEveryRank(vm, job) : Prepare(vm, job);
  const TuneRun& run = prepared->run;
  Objective& objective = prepared->objective;
  Checkpoint& checkpoint = prepared->checkpoint;
  PrintProblem(text, err, run, objective, checkpoint, job.ranks());
  if (const std::string note = job.BindingNote(run.options.threads); !note.empty()) err << note << "\n";

  const bool interactive = !quiet && ::isatty(STDERR_FILENO) == 1 && err.rdbuf() == std::cerr.rdbuf();
  g_signal_silent.store(job.rank() != 0);
  std::atomic<bool> agreed_stop{false};
  if (job.ranks() > 1) objective.set_sharing(job.rank(), job.ranks(), ShareOverRanks(job, agreed_stop, err));
  const SearchOutcome search =
      RunSearch(objective, run.options, checkpoint, interactive, err, job.ranks() > 1 ? agreed_stop : g_stop_requested);
  // The search is over on every rank; rank 0 alone checks the result and writes it, with no rank waiting.
  objective.set_sharing(0, 1, {});
  if (job.rank() != 0) return kExitOk;
  CheckedResult result = CheckResult(run, objective, search);
  Manifest manifest = MakeManifest(args, vm, run, std::move(prepared->inputs), search);
  const WrittenOutputs written = WriteOutputs(run, search, result, std::move(manifest));
  PrintReport(text, err, run, objective, search, result.report, written);
  if (json) out << written.summary_json;
  return Conclude(err, run, search, result.report.check);
}

}  // namespace quadtune::app
