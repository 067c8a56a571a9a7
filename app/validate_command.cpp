#include "app/validate_command.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numeric>
#include <sstream>

#include <boost/program_options.hpp>

#include "app/cli.hpp"
#include "app/command_line.hpp"
#include "app/rank_status.hpp"
#include "core/format.hpp"
#include "io/gains_file.hpp"
#include "io/input_error.hpp"
#include "io/json_writer.hpp"
#include "io/number_text.hpp"
#include "io/output_file.hpp"
#include "io/problem_file.hpp"
#include "optimize/validation.hpp"
#include "report/html_pages.hpp"
#include "report/plot.hpp"
#include "report/validation_plots.hpp"
#include "optimize/validation_wire.hpp"

namespace po = boost::program_options;

namespace quadtune::app {
namespace {

po::options_description Options() {
  po::options_description d("Options", 110, 60);
  d.add_options()
      ("gains", po::value<std::string>()->value_name("G.yaml"), "the gains to validate (required), e.g. a tune's gains.yaml.")
      ("problem", po::value<std::string>()->value_name("P.yaml"),
       "the problem whose airframe, scenarios, hard limits and spread the cases come from (required; a bare "
       "name means the bundled configs/problems/<name>.yaml).")
      ("samples", po::value<int>()->value_name("N")->default_value(1000), "dispersed cases, 1..10000000.")
      ("seed", po::value<long long>()->value_name("S")->default_value(1000),
       "seed of the draws (not the problem's own: its spread's airframes are the ones tune saw).")
      ("widen", po::value<double>()->value_name("F")->default_value(1.0),
       "multiply every spread fraction of the problem by F (identified intervals are kept as they are).")
      ("dispersions", po::value<std::string>()->value_name("D.yaml"),
       "draw the cases from the validation: section of this file instead of the problem's own (or its spread).")
      ("margins", po::bool_switch(),
       "also measure every case's loop margins (tune's coarse sweep, ~10-40 ms per rate loop and case) and fail "
       "the cases that break the problem's margin limits on its margin loops (GM >= 6 dB and PM >= 45 deg on the "
       "rate loops when the problem has none).")
      ("sample", po::value<int>()->value_name("K"), "fly case K alone (the same case as in any run of N > K) and show it.")
      ("threads", po::value<int>()->value_name("T")->default_value(2), "threads, 1..256 (the result does not depend on it).")
      ("out", po::value<std::string>()->value_name("DIR"),
       "write cases.csv, summary.json, the figures (cost_distribution.svg, failure_map.svg, and "
       "margin_distribution.svg with --margins) and report.html (one self-contained page) into DIR.")
      ("json", po::bool_switch(), "print the summary as ONE JSON object on stdout.")
      ("force", po::bool_switch(), "write into a non-empty --out folder, replacing its files.")
      ("help,h", "this help.");
  return d;
}

// Percentile q of the values that are numbers (an invalid margin measurement is NaN).
double Percentile(std::vector<double> v, double q) {
  std::erase_if(v, [](double x) { return std::isnan(x); });
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(at));
  const double t = at - static_cast<double>(i);
  if (i + 1 >= v.size() || t == 0.0) return v[i];
  // A margin of +inf (no crossover in the sweep) above: the percentile is +inf, not inf − inf.
  if (std::isinf(v[i + 1]) || std::isinf(v[i])) return v[i + 1];
  return v[i] + t * (v[i + 1] - v[i]);
}

struct MetricColumn {
  std::string scenario, metric;  ///< scenario: the scenario's name, or the loop's key for a margin
  bool of_loop = false;
  std::vector<double> values;
};

std::vector<MetricColumn> Columns(const ValidationResult& r) {
  std::vector<MetricColumn> columns;
  if (r.cases.empty()) return columns;
  const std::size_t scenarios = r.cases.front().runs.size();
  for (std::size_t s = 0; s < scenarios; ++s) {
    const std::string name = r.cases.front().runs[s].scenario;
    MetricColumn cost{name, "cost", false, {}}, overshoot{name, "overshoot_percent", false, {}},
        saturated{name, "saturated_fraction", false, {}};
    for (const ValidationCase& c : r.cases) {
      cost.values.push_back(c.runs[s].cost);
      overshoot.values.push_back(c.runs[s].overshoot_percent);
      saturated.values.push_back(c.runs[s].saturated_fraction);
    }
    columns.push_back(std::move(cost));
    columns.push_back(std::move(overshoot));
    columns.push_back(std::move(saturated));
  }
  for (std::size_t l = 0; l < r.cases.front().margins.size(); ++l) {
    const std::string loop = LoopKey(r.cases.front().margins[l].loop);
    MetricColumn gm{loop, "gain_margin_db", true, {}}, pm{loop, "phase_margin_deg", true, {}},
        ms{loop, "peak_sensitivity_db", true, {}};
    for (const ValidationCase& c : r.cases) {
      const CaseMargin& m = c.margins[l];
      gm.values.push_back(m.valid ? m.gain_margin_db : NAN);
      pm.values.push_back(m.valid ? m.phase_margin_deg : NAN);
      ms.values.push_back(m.valid ? m.peak_sensitivity_db : NAN);
    }
    columns.push_back(std::move(gm));
    columns.push_back(std::move(pm));
    columns.push_back(std::move(ms));
  }
  return columns;
}

std::string CasesCsv(const ValidationResult& r) {
  std::ostringstream csv;
  csv << "sample";
  if (r.cases.empty()) return csv.str() + "\n";
  for (const std::string& name : r.quantity_names) csv << "," << name;
  for (const RunCost& run : r.cases.front().runs) {
    csv << "," << run.scenario << "_cost," << run.scenario << "_overshoot_percent," << run.scenario
        << "_saturated_fraction," << run.scenario << "_diverged";
  }
  for (const CaseMargin& m : r.cases.front().margins) {
    const std::string loop = LoopKey(m.loop);
    csv << "," << loop << "_valid," << loop << "_gain_margin_db," << loop << "_phase_margin_deg," << loop
        << "_peak_sensitivity_db";
  }
  csv << ",cost,failed,why\n";
  for (const ValidationCase& c : r.cases) {
    csv << c.sample;
    for (const double value : c.quantities) csv << "," << ShortestText(value);
    for (const RunCost& run : c.runs) {
      csv << "," << ShortestText(run.cost) << "," << ShortestText(run.overshoot_percent) << ","
          << ShortestText(run.saturated_fraction) << "," << (run.diverged ? 1 : 0);
    }
    for (const CaseMargin& m : c.margins) {
      csv << "," << (m.valid ? 1 : 0) << "," << ShortestText(m.gain_margin_db) << "," << ShortestText(m.phase_margin_deg)
          << "," << ShortestText(m.peak_sensitivity_db);
    }
    csv << "," << ShortestText(c.cost) << "," << (c.failed ? 1 : 0) << ",\"" << c.why << "\"\n";
  }
  return csv.str();
}

std::string SummaryJson(const ValidationResult& r, const std::string& gains, const std::string& problem,
                        const ValidationOptions& o) {
  std::ostringstream out;
  JsonWriter j(out);
  j.BeginDocument("validate").Field("gains", gains).Field("problem", problem);
  j.IntegerField("samples", static_cast<std::int64_t>(r.cases.size())).IntegerField("first_sample", o.first_sample);
  j.IntegerField("seed", static_cast<std::int64_t>(o.seed)).Field("widen", o.widen);
  j.Field("dispersions", o.dispersions ? "validation" : "spread").Key("quantities").BeginArray();
  for (const std::string& name : r.quantity_names) j.String(name);
  j.EndArray().BoolField("margins", o.margins);
  j.IntegerField("failures", r.failures).Field("failure_probability", r.failure_probability);
  j.Key("failure_probability_ci95").BeginArray().Number(r.lower_95).Number(r.upper_95).EndArray();
  j.Key("metrics").BeginArray();
  for (const MetricColumn& m : Columns(r)) {
    j.BeginObject().Field(m.of_loop ? "loop" : "scenario", m.scenario).Field("metric", m.metric);
    j.Field("p05", Percentile(m.values, 0.05)).Field("p50", Percentile(m.values, 0.5));
    j.Field("p95", Percentile(m.values, 0.95)).Field("max", Percentile(m.values, 1.0));
    j.EndObject();
  }
  j.EndArray().Key("failed_cases").BeginArray();
  for (const ValidationCase& c : r.cases) {
    if (c.failed) j.BeginObject().IntegerField("sample", c.sample).Field("why", c.why).Field("cost", c.cost).EndObject();
  }
  j.EndArray().Field("wall_time_s", r.wall_time_s).EndObject();
  return out.str() + "\n";
}

// One case alone (--sample K): its draws and each run.
void PrintCase(std::ostream& out, const ValidationCase& c, const std::vector<std::string>& quantity_names) {
  out << "case " << c.sample << ":";
  for (std::size_t i = 0; i < quantity_names.size(); ++i) {
    out << " " << quantity_names[i] << " " << Format("%.6g", c.quantities[i]);
  }
  out << "\n";
  for (const RunCost& run : c.runs) {
    out << Format("  %-12s cost %-10.4g overshoot %6.3g %%  saturated %5.3g %%%s\n", run.scenario.c_str(), run.cost,
                  run.overshoot_percent, 100.0 * run.saturated_fraction, run.diverged ? "  DIVERGED" : "");
  }
  for (const CaseMargin& m : c.margins) {
    out << Format("  %-12s ", LoopKey(m.loop).c_str())
        << (m.valid ? Format("GM %.3g dB  PM %.3g deg  Ms %.3g dB", m.gain_margin_db, m.phase_margin_deg, m.peak_sensitivity_db)
                    : std::string("no valid measurement (diverged or not periodic)"))
        << "\n";
  }
  out << (c.failed ? "FAILED: " + c.why : std::string("passed: no run diverged or broke a hard limit")) << "\n";
}

void PrintReport(std::ostream& out, const ValidationResult& r, const std::string& repeat) {
  const int n = static_cast<int>(r.cases.size());
  if (n == 1) return PrintCase(out, r.cases.front(), r.quantity_names);
  out << Format("validate: %d cases, %d failed: failure probability %.4g (95 %% Clopper-Pearson interval [%.4g, %.4g]), "
                "%.1f s\n",
                n, r.failures, r.failure_probability, r.lower_95, r.upper_95, r.wall_time_s);
  out << Format("  %-12s %-20s %10s %10s %10s %10s\n", "scenario", "metric", "p05", "p50", "p95", "max");
  for (const MetricColumn& m : Columns(r)) {
    out << Format("  %-12s %-20s %10.4g %10.4g %10.4g %10.4g\n", m.scenario.c_str(), m.metric.c_str(),
                  Percentile(m.values, 0.05), Percentile(m.values, 0.5), Percentile(m.values, 0.95),
                  Percentile(m.values, 1.0));
  }
  if (r.failures > 0 && n >= 20) {
    out << "failure rate per tenth of each dispersed quantity (lowest tenth first; the tenth's upper edge):\n";
    for (std::size_t q = 0; q < r.quantity_names.size(); ++q) {
      std::vector<double> edges;
      const std::vector<double> rates = FailureRateByTenth(r, q, edges);
      if (edges.empty() || edges.front() == edges.back()) continue;  // not dispersed in this problem
      out << Format("  %-26s", r.quantity_names[q].c_str());
      for (std::size_t d = 0; d < rates.size(); ++d) out << Format(" %4.0f%%", 100.0 * rates[d]);
      out << Format("   (edges %.4g .. %.4g)\n", edges.front(), edges.back());
    }
  }
  std::vector<const ValidationCase*> worst;
  for (const ValidationCase& c : r.cases) worst.push_back(&c);
  std::stable_sort(worst.begin(), worst.end(), [](const auto* a, const auto* b) {
    return a->failed != b->failed ? a->failed : a->cost > b->cost;
  });
  worst.resize(std::min<std::size_t>(worst.size(), 5));
  out << "worst cases (failed first, then by cost; replay one: " << repeat << " --sample K):\n";
  // Only the quantities this problem disperses.
  const std::vector<double>& first = r.cases.front().quantities;
  std::vector<bool> varies(first.size(), false);
  for (const ValidationCase& c : r.cases) {
    for (std::size_t i = 0; i < first.size(); ++i) varies[i] = varies[i] || c.quantities[i] != first[i];
  }
  for (const ValidationCase* c : worst) {
    out << Format("  sample %-7d cost %-10.4g", c->sample, c->cost);
    for (std::size_t i = 0; i < first.size(); ++i) {
      if (varies[i]) out << " " << r.quantity_names[i] << " " << Format("%.4g", c->quantities[i]);
    }
    out << (c->failed ? "  FAILED: " + c->why : std::string("")) << "\n";
  }
}

// report.html: the summary, the metrics and the tenths as tables, the figures, the report as printed.
std::string ValidateHtml(const ValidationResult& r, const std::string& command_line, const std::string& gains,
                         const std::string& problem, const std::string& dispersions, const ValidationOptions& o,
                         const std::vector<HtmlFigure>& figures, const std::string& printed) {
  HtmlPage page{.title = "quadtune validate: " + gains + " on " + problem,
                .command_line = command_line,
                .summary = {},
                .notes = {},
                .tables = {},
                .figures = figures,
                .texts = {{"the report as printed", printed}},
                .inputs = {{"gains", gains}, {"problem", problem}}};
  if (!dispersions.empty()) page.inputs.push_back({"dispersions", dispersions});
  page.summary = {{"cases", Format("%zu (samples %d .. %d, seed %llu)", r.cases.size(), o.first_sample,
                                   o.first_sample + static_cast<int>(r.cases.size()) - 1,
                                   static_cast<unsigned long long>(o.seed))},
                  {"failed", Format("%d: failure probability %.4g, 95 %% interval [%.4g, %.4g] (Clopper-Pearson)",
                                    r.failures, r.failure_probability, r.lower_95, r.upper_95)},
                  {"drawn from", o.dispersions ? "the validation: dispersions" : "the problem's spread"},
                  {"margins per case", o.margins ? "measured (coarse sweep)" : "not measured"},
                  {"time", Format("%.1f s", r.wall_time_s)}};
  page.notes = {"A case fails when a run diverges or breaks the problem's overshoot or saturation limit" +
                std::string(o.margins ? ", or when a loop's margins break the margin limits" : "") +
                "; its first reason is in cases.csv. Replay case K alone with the same command and --sample K."};
  HtmlTable metrics{.caption = "percentiles over the cases", .header = {"scenario or loop", "metric", "p05", "p50", "p95", "max"},
                    .rows = {}, .numeric = {false, false, true, true, true, true}};
  for (const MetricColumn& m : Columns(r)) {
    metrics.rows.push_back({m.scenario, m.metric, Format("%.4g", Percentile(m.values, 0.05)),
                            Format("%.4g", Percentile(m.values, 0.5)), Format("%.4g", Percentile(m.values, 0.95)),
                            Format("%.4g", Percentile(m.values, 1.0))});
  }
  page.tables.push_back(std::move(metrics));
  HtmlTable tenths{.caption = "failure rate per tenth of each dispersed quantity (lowest tenth first)",
                   .header = {"quantity", "1", "2", "3", "4", "5", "6", "7", "8", "9", "10", "range"},
                   .rows = {},
                   .numeric = {false, true, true, true, true, true, true, true, true, true, true, false}};
  for (std::size_t q = 0; q < r.quantity_names.size(); ++q) {
    std::vector<double> edges;
    const std::vector<double> rates = FailureRateByTenth(r, q, edges);
    if (rates.size() != 10 || edges.front() == edges.back()) continue;
    std::vector<std::string> row = {r.quantity_names[q]};
    for (const double rate : rates) row.push_back(Format("%.0f %%", 100.0 * rate));
    row.push_back(Format("%.3g to %.3g", edges.front(), edges.back()));
    tenths.rows.push_back(std::move(row));
  }
  if (!tenths.rows.empty()) page.tables.push_back(std::move(tenths));
  return PageHtml(page);
}


// Rank `rank` of `ranks` flies a contiguous block of the cases: the first N mod K ranks one more than
// the others, so rank 0 always has one when there is any, and the blocks in rank order are the cases in
// sample order.
ValidationOptions BlockOf(const ValidationOptions& o, int rank, int ranks) {
  ValidationOptions block = o;
  const int base = o.samples / ranks, extra = o.samples % ranks;
  block.first_sample = o.first_sample + rank * base + std::min(rank, extra);
  block.samples = base + (rank < extra ? 1 : 0);
  return block;
}

// Each rank flies its block; rank 0 gathers the blocks in rank order and returns the whole result (the
// others an empty one). An error on any rank is rethrown by rank 0 as the same exception type and
// message one process would have thrown (the first in rank order; app/rank_status.hpp).
ValidationResult ValidateOverRanks(const MpiJob& job, const Problem& problem, const ControllerParams& gains,
                                   const ValidationOptions& o, const std::string& gains_name) {
  const auto start = std::chrono::steady_clock::now();
  std::string mine;
  std::vector<std::string> quantity_names;  // rank 0's: it always flies a block
  try {
    const ValidationOptions block = BlockOf(o, job.rank(), job.ranks());
    std::vector<ValidationCase> cases;
    if (block.samples > 0) {
      ValidationResult flown = ValidateGains(problem, gains, block);
      quantity_names = std::move(flown.quantity_names);
      cases = std::move(flown.cases);
    }
    mine = RankResult(EncodeValidationCases(cases));
  } catch (const std::invalid_argument& e) {
    mine = RankFailure(std::make_exception_ptr(InputError(gains_name + ": " + e.what())));
  } catch (...) {
    mine = RankFailure(std::current_exception());
  }
  const std::vector<std::string> blocks = job.GatherToFirst(mine);
  if (job.rank() != 0) return {};
  std::vector<ValidationCase> cases;
  cases.reserve(static_cast<std::size_t>(o.samples));
  for (const std::string& b : ResultsOrFirstFailure(blocks)) {
    for (ValidationCase& c : DecodeValidationCases(b)) cases.push_back(std::move(c));
  }
  ValidationResult result = SummarizeValidation(std::move(quantity_names), std::move(cases));
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}
}  // namespace

std::string ValidateHelp() {
  std::ostringstream h;
  h << "quadtune validate: how likely are these gains to fail? Monte-Carlo validation over dispersed airframes.\n\n"
       "Usage:\n"
       "  quadtune validate --gains G.yaml --problem P.yaml [--dispersions D.yaml] [--samples N] [--seed S]\n"
       "                    [--widen F] [--margins] [--threads T] [--out DIR] [--json] [--force]\n"
       "  quadtune validate --gains G.yaml --problem P.yaml [--dispersions D.yaml] [--seed S] [--widen F]\n"
       "                    [--margins] --sample K\n\n"
    << Options()
    << "\nEach case is drawn from the problem's validation: section (or --dispersions): per quantity a uniform\n"
       "range or a (truncated) normal, or the airframe's identified interval, with correlations between pairs.\n"
       "The quantities: mass_factor, inertia_factor, thrust_coefficient_factor, torque_coefficient_factor,\n"
       "motor_time_constant_s, motor_delay_s, cog_x_m, cog_y_m (centre of gravity offset), battery_sag (the\n"
       "fraction of the top rotor speed lost), gyro_noise_rad_s and latency_s (added to each scenario's sensors)\n"
       "and wind_factor (on each scenario's wind). Without a validation: section each case is an airframe of the\n"
       "problem's spread (mass, inertia, thrust coefficient, motor lag and delay). Every case flies every scenario\n"
       "of the problem; the controller keeps the nominal model. A case fails when a run diverges or breaks a\n"
       "hard limit of the problem (max_overshoot_percent, max_saturated_fraction) or, with --margins, a margin\n"
       "limit. An example: configs/dispersions/paper_quad.yaml; docs/validation.md. The report\n"
       "gives the failure probability with its exact 95 % interval (Clopper-Pearson: 0 failures of 1000 still\n"
       "means up to 0.37 %), percentiles of each run's cost, overshoot and saturation, the failure rate per\n"
       "tenth of each dispersed quantity, and the worst cases. Case K is drawn from its own random stream\n"
       "(seed, K): the same case for any N and thread count, so --sample K replays it alone.\n\n"
       "Over MPI (a build with MPI): mpirun -np P quadtune validate ... shares the cases out over P processes\n"
       "in contiguous blocks; rank 0 gathers them and alone prints and writes, the same bytes as one process\n"
       "(as root add --allow-run-as-root; docs/validation.md section 5).\n\n"
       "Exit codes: 0 ok (also when cases fail: the probability is the result); 1 bad input; 2 usage.\n\n"
       "Examples:\n"
       "  quadtune validate --gains out/tune/gains.yaml --problem dclipid_paper --samples 1000\n"
       "  quadtune validate --gains out/tune/gains.yaml --problem dclipid_paper --widen 2 --out out/validate\n"
       "  quadtune validate --gains out/tune/gains.yaml --problem dclipid_paper --sample 417\n";
  return h.str();
}

int RunValidate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err, const MpiJob& job) {
  const std::optional<po::variables_map> parsed = ParseCommandLine(args, Options(), ValidateHelp(), out);
  if (!parsed) return kExitOk;
  const po::variables_map& vm = *parsed;
  if (!vm.count("gains")) throw UsageError("--gains: expected the gains file to validate, found none");
  if (!vm.count("problem")) throw UsageError("--problem: expected the problem the cases come from, found none");
  ValidationOptions o;
  o.samples = vm["samples"].as<int>();
  const long long seed = vm["seed"].as<long long>();
  if (seed < 0) throw UsageError("--seed: expected a whole number >= 0, found " + std::to_string(seed));
  o.seed = static_cast<std::uint64_t>(seed);
  o.widen = vm["widen"].as<double>();
  o.threads = vm["threads"].as<int>();
  if (vm.count("sample")) {
    o.first_sample = vm["sample"].as<int>();
    if (o.first_sample < 0) throw UsageError("--sample: expected a case number >= 0, found " + std::to_string(o.first_sample));
    o.samples = 1;
  }
  try {
    o.Validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--") + e.what());
  }
  const std::filesystem::path problem_path = ResolveProblemPath(vm["problem"].as<std::string>());
  const std::filesystem::path gains_path = vm["gains"].as<std::string>();
  const ProblemFile file = ReadProblemFile(problem_path);
  const GainsFile gains = ReadGainsFile(gains_path, FamilyName(file.problem.initial), &file.problem.airframe);
  if (vm.count("dispersions")) {
    o.dispersions = ReadDispersionsFile(vm["dispersions"].as<std::string>(), file.problem.airframe);
  } else {
    o.dispersions = file.validation;
  }
  if (vm["margins"].as<bool>()) {
    o.margins = true;
    const HardLimits& limits = file.problem.limits;
    if (limits.HasMarginLimits()) {
      o.margin_limits = limits.margins;
      o.margin_loops = limits.margin_loops;
    } else {
      o.margin_limits = {.min_gain_margin_db = 6.0, .min_phase_margin_deg = 45.0, .max_peak_sensitivity_db = kNoMargin};
      o.margin_loops = {{LoopId::Kind::kRate, 0}, {LoopId::Kind::kRate, 1}, {LoopId::Kind::kRate, 2}};
    }
  }
  const bool force = vm["force"].as<bool>();
  std::optional<std::filesystem::path> out_dir;
  if (vm.count("out")) {
    out_dir = vm["out"].as<std::string>();
    RequireOutputFolder(*out_dir);
    if (!force) RequireEmptyOutputFolder(*out_dir);
  }
  if (const std::string note = job.BindingNote(o.threads); !note.empty()) err << note << "\n";
  ValidationResult result;
  if (job.ranks() > 1) {
    result = ValidateOverRanks(job, file.problem, gains.params, o, gains_path.string());
    if (job.rank() != 0) return kExitOk;
  } else {
    try {
      result = ValidateGains(file.problem, gains.params, o);
    } catch (const std::invalid_argument& e) {
      throw InputError(gains_path.string() + ": " + e.what());
    }
  }
  const std::string repeat = "quadtune validate --gains " + gains_path.string() + " --problem " + problem_path.string() +
                             (vm.count("dispersions") ? " --dispersions " + vm["dispersions"].as<std::string>() : "") +
                             " --seed " + std::to_string(o.seed) + (o.widen != 1.0 ? " --widen " + ShortestText(o.widen) : "") +
                             (o.margins ? " --margins" : "");
  const std::string json = SummaryJson(result, gains_path.string(), problem_path.string(), o);
  std::ostream& text = vm["json"].as<bool>() ? err : out;
  std::ostringstream printed;
  PrintReport(printed, result, repeat);
  text << printed.str();
  if (out_dir) {
    OutputFile cases(*out_dir / "cases.csv", true), summary(*out_dir / "summary.json", true);
    cases.stream() << CasesCsv(result);
    summary.stream() << json;
    std::vector<std::string> written = {"cases.csv", "summary.json"};
    // The figures need more than one case; a figure that cannot be drawn is a warning, not a lost result.
    std::vector<std::unique_ptr<OutputFile>> figures;
    std::vector<HtmlFigure> html_figures;
    if (result.cases.size() > 1) {
      auto draw = [&](const std::string& name, const PlotFigure& figure) {
        auto figure_file = std::make_unique<OutputFile>(*out_dir / name, true);
        try {
          PlotPanels(figure, *figure_file);
          html_figures.push_back({figure.title + " (" + name + ")", DrawnText(*figure_file)});
          figures.push_back(std::move(figure_file));
          written.push_back(name);
        } catch (const std::exception& e) {
          err << "warning: " << name << " not drawn: " << e.what() << "\n";
        }
      };
      draw("cost_distribution.svg", CostDistributionFigure(result));
      draw("failure_map.svg", FailureMapFigure(result));
      if (o.margins) draw("margin_distribution.svg", MarginDistributionFigure(result, o.margin_limits));
    }
    OutputFile html(*out_dir / "report.html", true);
    html.stream() << ValidateHtml(result, TypedCommand("validate", args), gains_path.string(), problem_path.string(),
                                  vm.count("dispersions") ? vm["dispersions"].as<std::string>() : "", o, html_figures,
                                  printed.str());
    written.push_back("report.html");
    cases.Commit();
    summary.Commit();
    for (const auto& figure : figures) figure->Commit();
    html.Commit();
    text << "outputs:  " << out_dir->string() << "/";
    for (std::size_t i = 0; i < written.size(); ++i) text << (i ? ", " : " ") << written[i];
    text << "\n";
  }
  if (vm["json"].as<bool>()) out << json;
  return kExitOk;
}

}  // namespace quadtune::app
