#include "app/compare_command.hpp"

#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include <boost/program_options.hpp>
#include <unistd.h>

#include "app/command_line.hpp"
#include "app/progress_line.hpp"
#include "report/html_pages.hpp"
#include "app/cli.hpp"
#include "study/claims.hpp"
#include "study/experiments.hpp"
#include "report/compare_plots.hpp"
#include "report/compare_report.hpp"
#include "report/compare_tables.hpp"
#include "study/tune_controllers.hpp"
#include "io/config_paths.hpp"
#include "io/gains_file.hpp"
#include "io/input_error.hpp"
#include "io/json_writer.hpp"
#include "io/number_text.hpp"
#include "io/output_file.hpp"
#include "io/problem_file.hpp"

namespace po = boost::program_options;

namespace quadtune::app {
namespace {

// --quick caps the tuning budget of each family at this many evaluations (global + local).
constexpr int kQuickGlobalEvaluations = 24;
constexpr int kQuickLocalEvaluations = 12;

po::options_description Options() {
  po::options_description d("Options", 110, 60);
  d.add_options()
      ("problem", po::value<std::string>()->value_name("P.yaml"),
       "problem file, or the name of a bundled one (configs/problems/<name>.yaml). Default: dclipid_paper. Its "
       "airframe is flown; its own family starts from the problem's gains file, the other families from the "
       "bundled configs/gains/<family>_<airframe>.yaml; with --tune its scenarios, spread, limits and optimiser "
       "settings are the cost and budget of every family.")
      ("tune", po::bool_switch(),
       "tune pid, cascade and dclipid first, each with the problem's cost, budget and seed, then compare the tuned "
       "gains (the bundled figures stay beside them). The problem's family searches the problem's parameter list; "
       "the others all their tunable parameters, tied by the problem's axis symmetry.")
      ("all-parameters", po::bool_switch(),
       "with --tune: every family, the problem's own too, searches all its tunable parameters in their default "
       "ranges (tied by the problem's axis symmetry); for DCLIPID this is docs/controllers.md §3.4 (b) 'free' tuning.")
      ("budget", po::value<long long>()->value_name("N"),
       "with --tune: evaluations per family, split 2:1 between the global and the local stage (as tune --budget). "
       "Default: the problem file's.")
      ("threads", po::value<int>()->value_name("T"),
       "threads, 1..256: the three controllers' experiments run side by side, and --tune flies the runs of one "
       "evaluation in parallel; results do not depend on T. Default: the problem file's optimizer.threads.")
      ("position-noise", po::value<double>()->value_name("M"),
       "sigma of white position-sensor noise in the wind tests [m], 0..0.2 (docs/experiments.md §4.1 allows 0.03-0.05 as a "
       "calibration aid). Default: 0.")
      ("out", po::value<std::string>()->value_name("DIR"),
       "folder for the plots, the CSV tables, report.txt, compare.json and (--tune) the tuned gains. Default: "
       "out/compare. A non-empty folder is refused without --force.")
      ("json", po::bool_switch(), "print ONE JSON object with every figure (simulated and paper) on stdout; the "
                                  "human text then goes to stderr.")
      ("force", po::bool_switch(), "write into a non-empty --out folder, replacing files of the same names.")
      ("quick", po::bool_switch(),
       "a shorter run for tests: 8 dwells per loop-margin sweep (position loop from 0.2 rad/s instead of 0.05), "
       "and with --tune at most 24 + 12 evaluations per family. Figures other than the margins and the tuning are "
       "unchanged; the output says that it is a quick run.")
      ("help,h", "this help.");
  return d;
}

// Text goes to the terminal (or stderr with --json) as it is produced, and into report.txt.
class Text {
 public:
  explicit Text(std::ostream& out) : out_(out) {}
  template <class T>
  Text& operator<<(const T& value) {
    std::ostringstream s;
    s << value;
    out_ << s.str();
    all_ += s.str();
    return *this;
  }
  Text& Flush() {
    out_.flush();
    return *this;
  }
  [[nodiscard]] const std::string& all() const { return all_; }

 private:
  std::ostream& out_;
  std::string all_;
};

struct Settings {
  bool tune = false, quick = false, json = false, force = false, all_parameters = false;
  std::filesystem::path out_dir = std::filesystem::path("out") / "compare";
  TunerOptions tuner;
  std::string budget_rule = "the problem file's";
  CompareSettings compare;
};

Settings ReadSettings(const po::variables_map& vm, const ProblemFile& file) {
  Settings s;
  s.tune = vm["tune"].as<bool>();
  s.quick = vm["quick"].as<bool>();
  s.json = vm["json"].as<bool>();
  s.force = vm["force"].as<bool>();
  if (vm.count("out")) s.out_dir = vm["out"].as<std::string>();
  s.all_parameters = vm["all-parameters"].as<bool>();
  if (s.all_parameters && !s.tune) throw UsageError("--all-parameters: expected --tune beside it");
  s.tuner = file.options;
  if (vm.count("threads")) {
    const int threads = vm["threads"].as<int>();
    if (threads < 1 || threads > 256) throw UsageError("--threads: expected 1..256, found " + std::to_string(threads));
    s.tuner.threads = threads;
  }
  if (vm.count("budget")) {
    if (!s.tune) throw UsageError("--budget: expected --tune beside it (the budget is the tuning's)");
    const long long n = vm["budget"].as<long long>();
    const bool both = s.tuner.run_global && s.tuner.run_local;
    if (n < (both ? 2 : 1) || n > 100000000) {
      throw UsageError("--budget: expected " + std::string(both ? "2" : "1") + "..100000000 evaluations, found " +
                       std::to_string(n));
    }
    if (both) {
      const long long global = std::llround(2.0 * static_cast<double>(n) / 3.0);
      s.tuner.global.max_evaluations = static_cast<int>(global);
      s.tuner.local.max_evaluations = static_cast<int>(n - global);
    } else {
      (s.tuner.run_global ? s.tuner.global : s.tuner.local).max_evaluations = static_cast<int>(n);
    }
    s.budget_rule = "--budget " + std::to_string(n);
  }
  if (s.quick && s.tune) {
    if (s.tuner.global.max_evaluations > kQuickGlobalEvaluations || s.tuner.local.max_evaluations > kQuickLocalEvaluations) {
      s.budget_rule += ", capped by --quick";
    }
    s.tuner.global.max_evaluations = std::min(s.tuner.global.max_evaluations, kQuickGlobalEvaluations);
    s.tuner.local.max_evaluations = std::min(s.tuner.local.max_evaluations, kQuickLocalEvaluations);
  }
  try {
    s.tuner.Validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("options: ") + e.what());
  }
  s.compare.quick = s.quick;
  s.compare.simulation = file.problem.simulation;
  s.compare.threads = s.tuner.threads;
  if (vm.count("position-noise")) {
    const double sigma = vm["position-noise"].as<double>();
    if (!(sigma >= 0.0 && sigma <= 0.2)) {
      throw UsageError("--position-noise: expected a value in [0, 0.2] m, found " + ShortestText(sigma));
    }
    s.compare.position_noise_m = sigma;
  }
  return s;
}

// The three families' starting gains: the problem's gains for its own family, the bundled ones otherwise.
std::vector<ControllerEntry> LoadControllers(const ProblemFile& file) {
  const Airframe& airframe = file.problem.airframe;
  const std::string own = FamilyName(file.problem.initial);
  std::vector<ControllerEntry> controllers;
  for (std::string_view family : kCompareFamilies) {
    const std::string f(family);
    ControllerEntry e{.family = f};
    if (f == own) {
      e.params = file.problem.initial;
      e.gains_file = file.gains_path.string();
    } else {
      const std::filesystem::path path = BundledGainsPath(f, airframe.name);
      if (!std::filesystem::exists(path)) {
        throw MakeInputError(path, 0, "", "the bundled " + f + " gains for airframe '" + airframe.name +
                                              "' (compare flies pid, cascade and dclipid)",
                             "no such file");
      }
      e.params = ReadGainsFile(path, f, &airframe).params;
      e.gains_file = path.string();
    }
    controllers.push_back(std::move(e));
  }
  return controllers;
}

// Rows won per family key ("dclipid", …) in the primary set ("best" column), ties counted apart.
std::map<std::string, int> Wins(const std::vector<Table>& tables) {
  std::map<std::string, int> wins;
  for (const Table& t : tables) {
    for (const TableRow& r : t.rows) {
      if (r.best.empty() || r.best == "none") continue;
      if (r.best.starts_with("tie")) {
        ++wins["tie"];
        continue;
      }
      for (std::string_view family : kCompareFamilies) {
        if (r.best == FamilyTitle(std::string(family))) ++wins[std::string(family)];
      }
    }
  }
  return wins;
}

struct PendingFile {
  std::unique_ptr<OutputFile> file;
  std::string name;
};

// Everything a compare run has computed, for its printed, CSV, JSON and HTML outputs.
struct CompareRun {
  const ProblemFile& file;
  const Settings& s;
  const std::vector<ControllerEntry>& bundled_controllers;
  WindCalibration calibration;
  std::vector<ControllerResults> bundled;
  // --tune: per family, in bundled_controllers' order.
  std::vector<FamilyTuning> tunings;
  std::vector<ControllerResults> tuned;
  std::vector<std::string> tuned_gains_names;
  // What is printed and written.
  std::vector<Table> tables;
  std::vector<Claim> claims, tuned_claims;
};

void PrintHeader(Text& text, const ProblemFile& file, const Settings& s,
                 const std::vector<ControllerEntry>& controllers) {
  text << "quadtune compare: the paper's experiments for DCLIPID, cascade PID and conventional PID\n"
       << "problem:    " << file.problem.name << " (" << file.path.string() << ")\n"
       << "airframe:   " << file.problem.airframe.name << " (" << file.airframe_path.string() << ")\n";
  for (const ControllerEntry& c : controllers) {
    std::string name = FamilyTitle(c.family) + ":";
    name.resize(12, ' ');
    text << name << c.gains_file << "\n";
  }
  text << "worlds:     step and sine on the airframe as it is, no wind, perfect sensors; wind tests as calibrated "
          "below\n";
  if (s.quick) {
    text << "QUICK RUN:  margins from 8 dwells per loop (position loop from 0.2 rad/s)"
         << (s.tune ? ", tuning capped at 24 + 12 evaluations per family" : "")
         << "; not the figures to quote\n";
  }
  text << "\n";
  text.Flush();
}

// --tune: every family with the same cost, budget and seed, then the experiments with the tuned gains.
void TuneEveryFamily(CompareRun& run, Text& text, std::ostream& err) {
  const Settings& s = run.s;
  text << "tuning (the fair version of the comparison): every family with the problem's scenarios, spread, limits "
          "and optimiser settings, budget "
       << s.budget_rule << ": " << (s.tuner.run_global ? s.tuner.global.algorithm + " " + std::to_string(s.tuner.global.max_evaluations) : "")
       << (s.tuner.run_global && s.tuner.run_local ? " + " : "")
       << (s.tuner.run_local ? s.tuner.local.algorithm + " " + std::to_string(s.tuner.local.max_evaluations) : "")
       << " evaluations, seed " << s.tuner.global.seed << ", " << s.tuner.threads << " thread(s) per evaluation\n";
  text.Flush();
  const bool show_progress = ::isatty(STDERR_FILENO) == 1 && err.rdbuf() == std::cerr.rdbuf();
  std::vector<ControllerEntry> tuned_controllers;
  for (const ControllerEntry& c : run.bundled_controllers) {
    TunerOptions options = s.tuner;
    SearchProgressLine progress(err, show_progress, options, "tuning " + c.family + ":");
    options.progress = [&](const TuneProgress& p) { progress.Update(p); };
    FamilyTuning t;
    try {
      t = TuneFamily(run.file.problem, c.params, options, s.all_parameters);
    } catch (const std::invalid_argument& e) {
      progress.Finish();
      throw MakeInputError(run.file.path, 0, "", "a problem every family can be tuned with (" + c.family + ")", e.what());
    }
    progress.Finish();
    const std::string name = c.family + "_tuned.yaml";
    run.tuned_gains_names.push_back(name);
    std::ostringstream block;
    PrintTuning(block, t, options, (s.out_dir / name).string());
    text << block.str();
    text.Flush();
    tuned_controllers.push_back({.family = c.family, .params = t.tuned, .gains_file = (s.out_dir / name).string()});
    run.tunings.push_back(std::move(t));
  }
  text << "\n";
  run.tuned = RunComparison(run.file.problem.airframe, tuned_controllers, run.calibration, s.compare);
}

void PrintTablesAndClaims(const CompareRun& run, Text& text) {
  const bool tune = run.s.tune;
  std::ostringstream block;
  if (tune) {
    block << "Columns: <family> tuned = gains tuned above, bundled = the starting gains, paper = the paper's reported "
             "figure; best = the winner among the tuned gains.\n\n";
  } else {
    block << "Columns: <family> sim = simulated here with the starting gains, paper = the paper's reported figure "
             "(- = not reported); best = the winner in the simulation.\n\n";
  }
  for (const Table& t : run.tables) PrintTable(block, t);
  const std::map<std::string, int> wins = Wins(run.tables);
  block << "Who won (rows of the tables above where a controller did best" << (tune ? ", tuned gains" : "") << "): ";
  bool first = true;
  for (std::string_view family : kCompareFamilies) {
    const auto it = wins.find(std::string(family));
    block << (first ? "" : ", ") << FamilyTitle(std::string(family)) << " " << (it == wins.end() ? 0 : it->second);
    first = false;
  }
  const auto ties = wins.find("tie");
  block << ", ties " << (ties == wins.end() ? 0 : ties->second) << "\n\n";
  PrintClaims(block, run.claims,
              tune ? "The paper's claims against the bundled gains:" : "The paper's claims against this simulation:");
  if (tune) {
    PrintClaims(block, run.tuned_claims, "The paper's claims against the tuned gains (same budget, cost and seed for all):");
  }
  text << block.str();
}

// The tables, claims, calibration, frequency responses and tuned gains as files (prepared, not committed).
void AddDataFiles(const CompareRun& run, std::vector<PendingFile>& files) {
  const Settings& s = run.s;
  auto add_text = [&](const std::string& name, const std::string& content) {
    files.push_back({std::make_unique<OutputFile>(s.out_dir / name, true), name});
    files.back().file->stream() << content;
  };
  for (const Table& t : run.tables) {
    std::ostringstream csv;
    WriteTableCsv(csv, t);
    add_text(t.id + ".csv", csv.str());
  }
  add_text("claims.csv", ClaimsCsv(s.tune ? run.tuned_claims : run.claims));
  if (s.tune) add_text("claims_bundled.csv", ClaimsCsv(run.claims));
  add_text("wind_calibration.csv", CalibrationCsv(run.calibration));
  add_text("frequency_response.csv", CompareFrequencyResponseCsv(run.bundled));
  if (!s.tune) return;
  add_text("frequency_response_tuned.csv", CompareFrequencyResponseCsv(run.tuned));
  add_text("tuning.csv", TuningCsv(run.tunings));
  for (std::size_t i = 0; i < run.tunings.size(); ++i) {
    const FamilyTuning& t = run.tunings[i];
    GainsFile gains;
    gains.params = t.tuned;
    gains.airframe = run.file.problem.airframe.name;
    gains.description = "Tuned by quadtune compare --tune: problem " + run.file.problem.name + " (" +
                        run.file.path.filename().string() + "), " + t.rule + "; " +
                        std::to_string(t.summary.evaluations) + " evaluations, seed " +
                        std::to_string(s.tuner.global.seed) + "; cost " + ShortestText(t.bundled_cost) + " -> " +
                        ShortestText(t.summary.best_cost) + ".";
    add_text(run.tuned_gains_names[i], GainsYaml(gains));
  }
}

// The figures as PNG and SVG (prepared, not committed) and their SVG for report.html; a plotting failure
// (no gnuplot) is returned as the warning, with no figure files.
std::string AddFigureFiles(const CompareRun& run, std::vector<PendingFile>& files, std::vector<HtmlFigure>& html_figures) {
  const std::string& airframe = run.file.problem.airframe.name;
  std::vector<NamedFigure> figures =
      CompareFigures(run.bundled, airframe, run.s.tune ? "bundled gains" : "starting gains", "");
  if (run.s.tune) {
    for (NamedFigure& f : CompareFigures(run.tuned, airframe, "tuned gains", "_tuned")) figures.push_back(std::move(f));
  }
  std::vector<PendingFile> plots;
  try {
    for (const NamedFigure& f : figures) {
      for (const char* ext : {".png", ".svg"}) {
        const std::string name = f.stem + ext;
        plots.push_back({std::make_unique<OutputFile>(run.s.out_dir / name, true), name});
        PlotPanels(f.figure, *plots.back().file);
      }
      html_figures.push_back({f.figure.title, DrawnText(*plots.back().file)});
    }
  } catch (const InputError& e) {
    html_figures.clear();
    return e.what();
  }
  for (PendingFile& p : plots) files.push_back(std::move(p));
  return "";
}

std::string CompareJson(const CompareRun& run, const std::vector<std::string>& names, const std::string& plot_warning,
                        double elapsed_s) {
  const Settings& s = run.s;
  std::ostringstream json_text;
  JsonWriter j(json_text);
  j.BeginDocument("compare").BoolField("quick", s.quick).BoolField("tuned", s.tune);
  j.BoolField("all_parameters", s.all_parameters);
  j.Key("problem").BeginObject().Field("name", run.file.problem.name).Field("file", AbsolutePathText(run.file.path)).EndObject();
  j.Key("airframe")
      .BeginObject()
      .Field("name", run.file.problem.airframe.name)
      .Field("file", AbsolutePathText(run.file.airframe_path))
      .EndObject();
  j.Key("controllers").BeginArray();
  for (const ControllerEntry& c : run.bundled_controllers) {
    j.BeginObject().Field("family", c.family).Field("gains_file", c.gains_file).EndObject();
  }
  j.EndArray();
  j.Key("wind_calibration");
  WriteCalibrationJson(j, run.calibration);
  j.Key("results").BeginObject();
  j.Key("bundled");
  WriteResultsJson(j, run.bundled);
  if (s.tune) {
    j.Key("tuned");
    WriteResultsJson(j, run.tuned);
  }
  j.EndObject();
  if (s.tune) {
    j.Key("tuning").BeginObject().Field("budget", s.budget_rule);
    for (std::size_t i = 0; i < run.tunings.size(); ++i) {
      j.Key(run.tunings[i].family);
      WriteTuningJson(j, run.tunings[i], s.tuner, (s.out_dir / run.tuned_gains_names[i]).string());
    }
    j.EndObject();
  }
  j.Key("tables").BeginArray();
  for (const Table& t : run.tables) WriteTableJson(j, t);
  j.EndArray();
  j.Key("wins").BeginObject();
  for (const auto& [who, n] : Wins(run.tables)) j.IntegerField(who, n);
  j.EndObject();
  j.Key("claims").BeginObject().Key("bundled");
  WriteClaimsJson(j, run.claims);
  if (s.tune) {
    j.Key("tuned");
    WriteClaimsJson(j, run.tuned_claims);
  }
  j.EndObject();
  j.Key("paper");
  WritePaperJson(j);
  j.Key("outputs").BeginObject().Field("dir", s.out_dir.string()).Key("files").BeginArray();
  for (const std::string& n : names) j.String(n);
  j.EndArray().EndObject();
  j.Field("plot_warning", plot_warning).Field("wall_time_s", elapsed_s);
  j.EndObject();
  json_text << "\n";
  return json_text.str();
}

}  // namespace


std::string CompareHelp() {
  std::ostringstream h;
  h << "quadtune compare: fly the paper's experiments with pid, cascade and dclipid on one airframe and print them\n"
       "in the paper's layout beside the paper's reported numbers (Zhang et al. 2024; docs/experiments.md §4.3).\n\n"
       "Usage:\n"
       "  quadtune compare [--problem P.yaml] [--tune [--all-parameters] [--budget N]] [--threads T] [--position-noise M]\n"
       "                   [--out DIR] [--json] [--force] [--quick]\n\n"
    << Options()
    << "\nExperiments (docs/experiments.md §4.1):\n"
       "  Fig. 8a-c  1 m step on x, y, z at once, 10 s, no wind: rise time 10-90 %, overshoot, oscillations\n"
       "  Fig. 8d-f  0.1*sin(t) m on x, y, z, 40 s: delay (cross-correlation) and max error\n"
       "  Table 4    hover at (0, 0, 2) m, fan wind along +x 1.0 -> 2.5 (40 s) -> 3.6 m/s (90 s), 100 s, Dryden\n"
       "             turbulence: max error per axis per wind level\n"
       "  Fig. 11    flight to (5, 5, 5) m in 2.5 m/s wind, 45 s: arrival time, error band after arrival\n"
       "  margins    GM, PM, Ms of the rate loops (roll, pitch, yaw) and position loops (x, y, z) at hover,\n"
       "             flagged against GM >= 6 dB, PM >= 45 deg, Ms <= 6 dB\n"
       "The wind tests fly the airframe with T_m = 0.02 s motors (if its motors are ideal) and a drag model scaled\n"
       "by one factor, searched until the cascade PID's level-1 max x error is the paper's 0.12 m; every controller\n"
       "then flies with that factor, so only rankings and ratios are comparable with the paper's flights.\n"
       "A diverged run is reported as 'diverged at t = ...' (a finding; the exit code stays 0).\n\n"
       "Written into DIR (all files appear together at the end):\n"
       "  fig8_step.csv fig8_sine.csv table4_wind_hover.csv fig11_waypoint.csv loop_margins.csv  the tables\n"
       "  claims.csv wind_calibration.csv report.txt compare.json\n"
       "  report.html  one self-contained page: every table, the claims, every figure, the text report\n"
       "  frequency_response.csv  every dwell of every loop margin sweep: L, S, T and the fit (quadtune analyze)\n"
       "  step_responses sine_tracking wind_hover_error waypoint_distance (.png and .svg; needs gnuplot)\n"
       "  rate_steps attitude_steps  each inner loop stepped alone per body axis, the controllers overlaid\n"
       "  bode_<loop> nyquist_<loop>  per loop (rate_roll ... position_z), the controllers overlaid (.png, .svg)\n"
       "  with --tune: <family>_tuned.yaml (loadable by simulate --controller), tuning.csv, *_tuned plots\n\n"
       "Exit codes: 0 ok; 1 bad input (one line naming the file); 2 usage.\n\n"
       "Examples:\n"
       "  quadtune compare --out out/compare --force\n"
       "  quadtune compare --tune --out out/compare-tuned --json > compare.json\n";
  return h.str();
}

int RunCompare(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  const std::optional<po::variables_map> parsed = ParseCommandLine(args, Options(), CompareHelp(), out);
  if (!parsed) return kExitOk;  // --help
  const po::variables_map& vm = *parsed;
  const auto started = std::chrono::steady_clock::now();
  const std::filesystem::path problem_path =
      vm.count("problem") ? ResolveProblemPath(vm["problem"].as<std::string>()) : DefaultProblemPath();
  const ProblemFile file = ReadProblemFile(problem_path);
  const Settings s = ReadSettings(vm, file);
  if (s.force) {
    RequireOutputFolder(s.out_dir);
  } else {
    RequireEmptyOutputFolder(s.out_dir);
  }
  const std::vector<ControllerEntry> bundled_controllers = LoadControllers(file);
  Text text(s.json ? err : out);
  for (const std::string& note : file.notes) err << "note: " << note << "\n";
  PrintHeader(text, file, s, bundled_controllers);

  // The wind-force calibration, with the cascade PID's starting gains (kept for the tuned comparison too).
  const Airframe& airframe = file.problem.airframe;
  CompareRun run{.file = file, .s = s, .bundled_controllers = bundled_controllers,
                 .calibration = CalibrateWind(airframe, bundled_controllers[1].params, s.compare), .bundled = {},
                 .tunings = {}, .tuned = {}, .tuned_gains_names = {}, .tables = {}, .claims = {}, .tuned_claims = {}};
  {
    std::ostringstream block;
    PrintCalibration(block, run.calibration);
    text << block.str();
    text.Flush();
  }
  run.bundled = RunComparison(airframe, bundled_controllers, run.calibration, s.compare);
  if (s.tune) TuneEveryFamily(run, text, err);

  // Tables, claims, plots.
  std::vector<ResultSet> sets;
  if (s.tune) {
    sets = {{"tuned", &run.tuned}, {"bundled", &run.bundled}};
  } else {
    sets = {{"sim", &run.bundled}};
  }
  run.tables = BuildTables(sets, run.calibration, MarginLimits{});
  run.claims = CheckClaims(run.bundled);
  if (s.tune) run.tuned_claims = CheckClaims(run.tuned);
  PrintTablesAndClaims(run, text);

  // Outputs: everything prepared, then committed together.
  std::vector<PendingFile> files;
  AddDataFiles(run, files);
  std::vector<HtmlFigure> html_figures;
  const std::string plot_warning = AddFigureFiles(run, files, html_figures);
  std::vector<std::string> names;
  for (const PendingFile& f : files) names.push_back(f.name);
  names.push_back("report.txt");
  names.push_back("compare.json");
  names.push_back("report.html");

  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  {
    std::ostringstream block;
    block << "outputs:    " << s.out_dir.string() << "/ (" << names.size() << " files: tables as CSV, "
          << (plot_warning.empty() ? "plots as PNG and SVG, " : "no plots, ") << "report.txt, compare.json"
          << (s.tune ? ", the tuned gains" : "") << ")\n";
    char line[64];
    std::snprintf(line, sizeof line, "%.1f s", elapsed);
    block << "time:       " << line << (s.quick ? " (quick run)" : "") << "\n";
    text << block.str();
  }
  const std::string json_text = CompareJson(run, names, plot_warning, elapsed);
  auto add_text = [&](const std::string& name, const std::string& content) {
    files.push_back({std::make_unique<OutputFile>(s.out_dir / name, true), name});
    files.back().file->stream() << content;
  };
  add_text("report.txt", text.all());
  add_text("compare.json", json_text);
  std::vector<std::pair<std::string, const std::vector<Claim>*>> claim_lists = {
      {s.tune ? "against the bundled gains" : "against this simulation", &run.claims}};
  if (s.tune) claim_lists.push_back({"against the tuned gains (same budget, cost and seed for all)", &run.tuned_claims});
  std::vector<HtmlInput> inputs = {{"problem", file.path}, {"airframe", file.airframe_path}};
  for (const ControllerEntry& c : bundled_controllers) inputs.push_back({c.family + " gains", c.gains_file});
  add_text("report.html",
           CompareHtml(TypedCommand("compare", args), inputs, run.tables, claim_lists, html_figures, text.all()));
  for (PendingFile& f : files) f.file->Commit();
  if (!plot_warning.empty()) err << "warning: plots not drawn: " << plot_warning << "\n";
  if (s.json) out << json_text;
  return kExitOk;
}

}  // namespace quadtune::app
