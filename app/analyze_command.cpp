#include "app/analyze_command.hpp"

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <sstream>

#include <boost/program_options.hpp>

#include "analysis/margins.hpp"
#include "app/cli.hpp"
#include "app/command_line.hpp"
#include "core/format.hpp"
#include "core/parallel.hpp"
#include "io/airframe_file.hpp"
#include "io/config_paths.hpp"
#include "io/gains_file.hpp"
#include "io/input_error.hpp"
#include "io/json_writer.hpp"
#include "io/number_text.hpp"
#include "io/output_file.hpp"
#include "report/compare_report.hpp"
#include "report/frequency_plots.hpp"
#include "report/html_pages.hpp"

namespace po = boost::program_options;

namespace quadtune::app {
namespace {

po::options_description Options() {
  po::options_description d("Options", 110, 60);
  // clang-format off
  d.add_options()
      ("gains", po::value<std::string>()->value_name("G.yaml"),
       "the gains (required): a gains file (e.g. a tune's gains.yaml), or pid | cascade | dclipid for the bundled "
       "gains of that family for the airframe.")
      ("airframe", po::value<std::string>()->value_name("A.yaml"),
       "the airframe the loops are measured on. Default: the bundled configs/airframes/paper_table1.yaml.")
      ("loops", po::value<std::string>()->value_name("LIST")->default_value("all"),
       "which loops: all, rate, position, or a comma list of rate_roll, rate_pitch, rate_yaw, position_x, "
       "position_y, position_z.")
      ("rate-amplitude", po::value<double>()->value_name("A")->default_value(2.0),
       "injected amplitude for the rate loops [rad/s^2] (for DCLIPID the describing function's argument).")
      ("position-amplitude", po::value<double>()->value_name("A")->default_value(0.2),
       "injected amplitude for the position loops [m/s^2].")
      ("rate-band", po::value<std::string>()->value_name("LO,HI"),
       "the rate loops' sweep [rad/s], default 1,300 (the highest kept below the loop's Nyquist frequency).")
      ("position-band", po::value<std::string>()->value_name("LO,HI"), "the position loops' sweep [rad/s], default 0.05,20.")
      ("physics-rate", po::value<double>()->value_name("HZ")->default_value(1000.0),
       "physics (RK4) rate [Hz]; a whole multiple of the controller's innermost loop rate.")
      ("quick", po::bool_switch(), "the coarse sweep tune's margin limits use (13-19 dwells a loop) instead of the full one.")
      ("threads", po::value<int>()->value_name("T")->default_value(2), "loops measured at once, 1..256 (same numbers for any T).")
      ("out", po::value<std::string>()->value_name("DIR"),
       "write margins.csv, frequency_response.csv, bode_<loop>.svg, nyquist_<loop>.svg and summary.json into DIR.")
      ("json", po::bool_switch(), "print the summary (summary.json) as ONE JSON object on stdout.")
      ("force", po::bool_switch(), "write into a non-empty --out folder, replacing its files.")
      ("help,h", "this help.");
  // clang-format on
  return d;
}

const LoopId kAllLoops[] = {{LoopId::Kind::kRate, 0},     {LoopId::Kind::kRate, 1},     {LoopId::Kind::kRate, 2},
                            {LoopId::Kind::kPosition, 0}, {LoopId::Kind::kPosition, 1}, {LoopId::Kind::kPosition, 2}};

std::vector<LoopId> ParseLoops(const std::string& text) {
  std::vector<LoopId> loops;
  std::stringstream words(text);
  std::string word;
  while (std::getline(words, word, ',')) {
    bool known = false;
    for (const LoopId& loop : kAllLoops) {
      const bool selected = word == "all" || LoopKey(loop) == word ||
                            (word == "rate" && loop.kind == LoopId::Kind::kRate) ||
                            (word == "position" && loop.kind == LoopId::Kind::kPosition);
      if (!selected) continue;
      known = true;
      if (std::find(loops.begin(), loops.end(), loop) == loops.end()) loops.push_back(loop);
    }
    if (!known) {
      throw UsageError(
          "--loops: expected all, rate, position or rate_roll, rate_pitch, rate_yaw, position_x, "
          "position_y, position_z (comma-separated), found '" +
          word + "'");
    }
  }
  if (loops.empty()) throw UsageError("--loops: expected at least one loop, found none");
  return loops;
}

std::string MarginsCsv(const std::vector<LoopMargins>& margins, const std::vector<LoopId>& loops) {
  std::ostringstream csv;
  csv << "loop,valid,amplitude,gain_margin_db,phase_crossover_rad_s,lower_gain_margin_db,lower_phase_crossover_rad_s,"
         "phase_margin_deg,gain_crossover_rad_s,delay_margin_s,peak_sensitivity,peak_sensitivity_db,"
         "peak_sensitivity_rad_s,dwells,warnings\n";
  auto optional = [](const std::optional<double>& v) { return v ? ShortestText(*v) : std::string(); };
  for (std::size_t i = 0; i < margins.size(); ++i) {
    const LoopMargins& m = margins[i];
    std::string warnings;
    for (const std::string& w : m.warnings) warnings += (warnings.empty() ? "" : "; ") + w;
    if (!m.valid) warnings = m.note;
    for (char& c : warnings) c = c == '"' ? '\'' : c;
    csv << LoopKey(loops[i]) << "," << (m.valid ? 1 : 0) << "," << ShortestText(m.amplitude) << ","
        << ShortestText(m.gain_margin_db) << "," << optional(m.phase_crossover_rad_s) << ","
        << ShortestText(m.lower_gain_margin_db) << "," << optional(m.lower_phase_crossover_rad_s) << ","
        << ShortestText(m.phase_margin_deg) << "," << optional(m.gain_crossover_rad_s) << ","
        << ShortestText(m.delay_margin_s) << "," << ShortestText(m.peak_sensitivity) << ","
        << ShortestText(m.peak_sensitivity_db) << "," << ShortestText(m.peak_sensitivity_rad_s) << ","
        << m.response.size() << ",\"" << warnings << "\"\n";
  }
  return csv.str();
}

// --rate-band / --position-band: "LO,HI" with 0 < LO < HI, both finite.
void ParseBand(const po::variables_map& vm, const char* option, SweepOptions& sweep) {
  if (!vm.count(option)) return;
  const std::string text = vm[option].as<std::string>();
  const std::size_t comma = text.find(',');
  double lo = NAN, hi = NAN;
  if (comma != std::string::npos) {
    const auto a = ParseNumber(text.substr(0, comma)), b = ParseNumber(text.substr(comma + 1));
    if (a && b) lo = *a, hi = *b;
  }
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo > 0.0 && hi > lo)) {
    throw UsageError(std::string("--") + option + ": expected LO,HI in rad/s with 0 < LO < HI, found '" + text + "'");
  }
  sweep.min_rad_s = lo;
  sweep.max_rad_s = hi;
}

// The option a margin-options message is about ("rate.amplitude: …" → --rate-amplitude).
std::string OptionOf(const std::string& message) {
  for (const char* loop : {"rate", "position"}) {
    const std::string l = loop;
    if (message.find(l + ".amplitude") != std::string::npos) return "--" + l + "-amplitude";
    if (message.find(l + ".m") != std::string::npos) return "--" + l + "-band";  // min_rad_s, max_rad_s
  }
  return "--physics-rate";
}

struct AnalyzeInputs {
  std::string gains_file, airframe_file, family;
  double physics_rate_hz = 0.0;
  bool quick = false;
  double wall_time_s = 0.0;
};

std::string SummaryJson(const AnalyzeInputs& in, const std::vector<LoopMargins>& margins,
                        const std::vector<LoopId>& loops) {
  std::ostringstream out;
  JsonWriter j(out);
  j.BeginDocument("analyze").Field("gains", in.gains_file).Field("airframe", in.airframe_file);
  j.Field("controller", in.family).Field("physics_rate_hz", in.physics_rate_hz);
  j.Field("sweep", in.quick ? "coarse" : "full").Key("loops").BeginObject();
  for (std::size_t i = 0; i < margins.size(); ++i) {
    j.Key(LoopKey(loops[i]));
    WriteLoopMarginsJson(j, margins[i]);
  }
  j.EndObject().Key("responses").BeginObject();
  for (std::size_t i = 0; i < margins.size(); ++i) {
    j.Key(LoopKey(loops[i])).BeginArray();
    for (const FrequencyPoint& p : margins[i].response) {
      j.BeginObject().Field("frequency_rad_s", p.frequency_rad_s);
      j.Field("L_real", p.open_loop.real()).Field("L_imag", p.open_loop.imag());
      j.Field("L_magnitude_db", p.magnitude_db).Field("L_phase_deg", p.phase_deg);
      j.Field("sensitivity", p.sensitivity).Field("harmonic_distortion", p.harmonic_distortion);
      j.Field("residual", p.residual).EndObject();
    }
    j.EndArray();
  }
  j.EndObject().Field("wall_time_s", in.wall_time_s).EndObject();
  return out.str() + "\n";
}

std::string AnalyzeHtml(const AnalyzeInputs& in, const std::string& command_line, const std::vector<LoopMargins>& margins,
                        const std::vector<LoopId>& loops, const std::vector<HtmlFigure>& figures) {
  HtmlPage page{.title = "quadtune analyze: " + in.family + " loops of " + in.gains_file,
                .command_line = command_line,
                .summary = {},
                .notes = {},
                .tables = {},
                .figures = {},
                .texts = {},
                .inputs = {}};
  page.summary = {{"gains", in.gains_file + " (" + in.family + ")"},
                  {"airframe", in.airframe_file},
                  {"sweep", std::string(in.quick ? "coarse" : "full") + " sine dwells, physics at " +
                                ShortestText(in.physics_rate_hz) + " Hz"},
                  {"time", Format("%.1f s", in.wall_time_s)}};
  page.notes = {"Each loop is broken at the plant input and measured by sine dwells at hover: L(jw) = -U_c/U from "
                "the first harmonics. GM at the phase crossover, PM at the gain crossover, Ms = max |1/(1 + L)|. A "
                "margin 'inf' means no crossover in the swept range."};
  HtmlTable table{.caption = "loop margins (margins.csv)",
                  .header = {"loop", "GM [dB]", "at [rad/s]", "lower GM [dB]", "PM [deg]", "at [rad/s]",
                             "delay margin [ms]", "Ms", "at [rad/s]", "dwells", "notes"},
                  .rows = {},
                  .numeric = {false, true, true, true, true, true, true, true, true, true, false}};
  auto at = [](const std::optional<double>& w) { return w ? Format("%.3g", *w) : std::string("-"); };
  for (std::size_t i = 0; i < margins.size(); ++i) {
    const LoopMargins& m = margins[i];
    std::string notes = m.valid ? "" : "not measured: " + m.note;
    for (const std::string& w : m.warnings) notes += (notes.empty() ? "" : "; ") + w;
    table.rows.push_back({LoopName(loops[i]), Format("%.1f", m.gain_margin_db), at(m.phase_crossover_rad_s),
                          Format("%.1f", m.lower_gain_margin_db), Format("%.1f", m.phase_margin_deg),
                          at(m.gain_crossover_rad_s), Format("%.1f", 1e3 * m.delay_margin_s),
                          Format("%.3f", m.peak_sensitivity), Format("%.3g", m.peak_sensitivity_rad_s),
                          std::to_string(m.response.size()), notes});
  }
  page.tables.push_back(std::move(table));
  page.figures = figures;
  page.inputs = {{"gains", in.gains_file}, {"airframe", in.airframe_file}};
  return PageHtml(page);
}

}  // namespace

std::string AnalyzeHelp() {
  std::ostringstream h;
  h << "quadtune analyze: loop margins and frequency responses of a set of gains on an airframe, at hover.\n\n"
       "Usage:\n"
       "  quadtune analyze --gains G.yaml|pid|cascade|dclipid [--airframe A.yaml] [--loops LIST] [--quick]\n"
       "                   [--out DIR] [--json] [--force]\n\n"
    << Options()
    << "\nEach loop is broken at the plant input (the rate loops at the angular-acceleration command, the position\n"
       "loops at the world acceleration command) and a sine is injected there, one frequency at a time (a sine\n"
       "dwell, as a flight controller's frequency-response analyser does): the open loop is L(jw) = -U_c/U from\n"
       "the first harmonics of the controller's output U_c and the plant input U. The outer loops stay closed\n"
       "through the inner ones. From L: gain margin GM (dB) at the phase crossover, phase margin PM (deg) at the\n"
       "gain crossover, the delay margin, and the peak sensitivity Ms = max |1/(1 + L)|. For DCLIPID (tanh laws,\n"
       "rule-based rate loop) L is a describing function: the margins hold at the injected amplitude only.\n"
       "Each dwell's fit is reported (harmonic distortion, residual): a large residual means the loop did not\n"
       "answer with a sine at that frequency. The same measurement as `quadtune compare`'s margins table.\n\n"
       "Outputs in --out DIR:\n"
       "  margins.csv          one row per loop: GM, PM, crossovers, delay margin, Ms, dwells, warnings\n"
       "  frequency_response.csv  one row per dwell and loop: frequency, L (re, im, dB, deg), |S|, |T| (dB), fit\n"
       "                       quality (harmonic distortion, residual)\n"
       "  bode_<loop>.svg      |L| and phase with PM and GM marked, |S| and |T| with the Ms peak\n"
       "  nyquist_<loop>.svg   L near -1 with the unit circle and the 1/Ms circle about -1\n"
       "  summary.json         all of it as one JSON object (also --json on stdout)\n"
       "  report.html          one self-contained page: the margins table and every figure (no script, no network)\n"
       "The figures need gnuplot; without it the CSV and JSON are still written and a warning says so.\n\n"
       "Exit codes: 0 ok (also when a loop is unstable: its row says so); 1 bad input; 2 usage.\n\n"
       "Examples:\n"
       "  quadtune analyze --gains cascade --loops rate\n"
       "  quadtune analyze --gains out/tune/gains.yaml --airframe configs/airframes/paper_table1.yaml --out "
       "out/analyze\n"
       "  quadtune analyze --gains dclipid --rate-amplitude 0.5 --loops rate_roll --json\n";
  return h.str();
}

int RunAnalyze(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  const std::optional<po::variables_map> parsed = ParseCommandLine(args, Options(), AnalyzeHelp(), out);
  if (!parsed) return kExitOk;
  const po::variables_map& vm = *parsed;
  if (!vm.count("gains")) throw UsageError("--gains: expected a gains file or pid, cascade, dclipid, found none");
  const std::vector<LoopId> loops = ParseLoops(vm["loops"].as<std::string>());
  const int threads = vm["threads"].as<int>();
  if (threads < 1 || threads > 256) throw UsageError("--threads: expected 1..256, found " + std::to_string(threads));
  const bool force = vm["force"].as<bool>();
  std::optional<std::filesystem::path> out_dir;
  if (vm.count("out")) {
    out_dir = vm["out"].as<std::string>();
    RequireOutputFolder(*out_dir);
    if (!force) RequireEmptyOutputFolder(*out_dir);
  }
  AnalyzeInputs in;
  const std::filesystem::path airframe_path =
      vm.count("airframe") ? std::filesystem::path(vm["airframe"].as<std::string>()) : DefaultAirframePath();
  const AirframeFile airframe = ReadAirframeFile(airframe_path);
  in.airframe_file = airframe_path.string();
  std::filesystem::path gains_path = vm["gains"].as<std::string>();
  std::string expected = "any";
  if (gains_path == "pid" || gains_path == "cascade" || gains_path == "dclipid") {
    expected = gains_path.string();
    gains_path = BundledGainsPath(expected, airframe.airframe.name);
    if (!std::filesystem::exists(gains_path)) {
      throw MakeInputError(gains_path, 0, "",
                           "the bundled " + expected + " gains for airframe '" + airframe.airframe.name + "'",
                           "no such file (pass --gains G.yaml)");
    }
  }
  const GainsFile gains = ReadGainsFile(gains_path, expected, &airframe.airframe);
  in.gains_file = gains_path.string();
  in.family = FamilyName(gains.params);
  in.physics_rate_hz = vm["physics-rate"].as<double>();
  in.quick = vm["quick"].as<bool>();
  if (!(in.physics_rate_hz >= 10.0 && in.physics_rate_hz <= 100000.0)) {
    throw UsageError("--physics-rate: expected a rate in [10, 100000] Hz, found " + ShortestText(in.physics_rate_hz));
  }
  MarginOptions options = in.quick ? CoarseMarginOptions(gains.params, in.physics_rate_hz)
                                   : FullMarginOptions(gains.params, in.physics_rate_hz);
  ParseBand(vm, "rate-band", options.rate);
  ParseBand(vm, "position-band", options.position);
  options.rate.amplitude = vm["rate-amplitude"].as<double>();
  options.position.amplitude = vm["position-amplitude"].as<double>();
  try {
    options.Validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(OptionOf(e.what()) + ": " + e.what());
  }
  std::ostream& text = vm["json"].as<bool>() ? err : out;
  text << "analyze:  " << in.family << " gains " << in.gains_file << " on " << airframe.airframe.name << " ("
       << in.airframe_file << "), " << loops.size() << (loops.size() == 1 ? " loop" : " loops") << ", "
       << (in.quick ? "coarse" : "full") << " sweep at " << ShortestText(in.physics_rate_hz) << " Hz physics\n";
  if (!gains.airframe.empty() && gains.airframe != airframe.airframe.name) {
    text << "note:     " << in.gains_file << " was made for airframe '" << gains.airframe << "', measured here on '"
         << airframe.airframe.name << "'\n";
  }
  std::vector<LoopMargins> margins(loops.size());
  std::vector<std::function<void()>> tasks;
  std::string failure;
  const auto start = std::chrono::steady_clock::now();
  // Position loops first: they take most of the time, so the threads share the work evenly.
  for (const LoopId::Kind kind : {LoopId::Kind::kPosition, LoopId::Kind::kRate}) {
    for (std::size_t i = 0; i < loops.size(); ++i) {
      if (loops[i].kind != kind) continue;
      tasks.emplace_back(
          [&, i] { margins[i] = MeasureLoopMargins(airframe.airframe, gains.params, loops[i], options); });
    }
  }
  try {
    RunTasks(tasks, threads);
  } catch (const std::invalid_argument& e) {
    const std::string option = OptionOf(e.what());
    if (option != "--physics-rate") throw UsageError(option + ": " + e.what());  // a band above Nyquist
    throw InputError(in.gains_file + ": " + e.what());
  }
  in.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (const LoopMargins& m : margins) {
    text << "  " << m.BriefReport() << "\n";
    for (const std::string& w : m.warnings) text << "    warning: " << w << "\n";
  }
  text << Format("measured in %.1f s\n", in.wall_time_s);
  const std::string json = SummaryJson(in, margins, loops);
  if (out_dir) {
    std::vector<std::unique_ptr<OutputFile>> files;
    auto add = [&](const std::string& name, const std::string& content) {
      files.push_back(std::make_unique<OutputFile>(*out_dir / name, true));
      files.back()->stream() << content;
    };
    add("margins.csv", MarginsCsv(margins, loops));
    std::vector<ResponseRows> rows;
    for (std::size_t i = 0; i < loops.size(); ++i) rows.push_back({in.family, LoopKey(loops[i]), &margins[i]});
    add("frequency_response.csv", FrequencyResponseCsv("controller", rows));
    add("summary.json", json);
    std::vector<std::string> written = {"margins.csv", "frequency_response.csv", "summary.json"};
    std::vector<HtmlFigure> figures;
    try {
      bool drawn = false;
      for (std::size_t i = 0; i < loops.size(); ++i) {
        if (margins[i].response.empty()) continue;
        const std::string key = LoopKey(loops[i]);
        const std::vector<LabelledLoop> one = {{"", &margins[i], OverlayColour(1)}};
        const std::string title = in.family + " " + LoopName(loops[i]) + " loop on " + airframe.airframe.name;
        auto bode = std::make_unique<OutputFile>(*out_dir / ("bode_" + key + ".svg"), true);
        PlotPanels(BodeFigure(one, "Bode: " + title), *bode);
        auto nyquist = std::make_unique<OutputFile>(*out_dir / ("nyquist_" + key + ".svg"), true);
        PlotPanels(NyquistFigure(one, "Nyquist: " + title), *nyquist);
        figures.push_back({"Bode: " + title, DrawnText(*bode)});
        figures.push_back({"Nyquist: " + title, DrawnText(*nyquist)});
        files.push_back(std::move(bode));
        files.push_back(std::move(nyquist));
        drawn = true;
      }
      if (drawn) {
        written.push_back("bode_<loop>.svg");
        written.push_back("nyquist_<loop>.svg");
      }
    } catch (const InputError& e) {
      err << "warning: no figures: " << e.what() << "\n";
      figures.clear();
    }
    add("report.html", AnalyzeHtml(in, TypedCommand("analyze", args), margins, loops, figures));
    written.push_back("report.html");
    for (auto& f : files) f->Commit();
    text << "outputs:  " << out_dir->string() << "/";
    for (std::size_t i = 0; i < written.size(); ++i) text << (i ? ", " : " ") << written[i];
    text << "\n";
  }
  if (vm["json"].as<bool>()) out << json;
  return kExitOk;
}

}  // namespace quadtune::app
