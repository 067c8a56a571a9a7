#include "app/validate_command.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <sstream>

#include <boost/program_options.hpp>

#include "app/cli.hpp"
#include "app/command_line.hpp"
#include "core/format.hpp"
#include "io/gains_file.hpp"
#include "io/input_error.hpp"
#include "io/json_writer.hpp"
#include "io/number_text.hpp"
#include "io/output_file.hpp"
#include "io/problem_file.hpp"
#include "optimize/validation.hpp"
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
      ("sample", po::value<int>()->value_name("K"), "fly case K alone (the same case as in any run of N > K) and show it.")
      ("threads", po::value<int>()->value_name("T")->default_value(2), "threads, 1..256 (the result does not depend on it).")
      ("out", po::value<std::string>()->value_name("DIR"), "write cases.csv and summary.json into DIR.")
      ("json", po::bool_switch(), "print the summary as ONE JSON object on stdout.")
      ("force", po::bool_switch(), "write into a non-empty --out folder, replacing its files.")
      ("help,h", "this help.");
  return d;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(at));
  const double t = at - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] + t * (v[i + 1] - v[i]) : v[i];
}

struct MetricColumn {
  std::string scenario, metric;
  std::vector<double> values;
};

std::vector<MetricColumn> Columns(const ValidationResult& r) {
  std::vector<MetricColumn> columns;
  if (r.cases.empty()) return columns;
  const std::size_t scenarios = r.cases.front().runs.size();
  for (std::size_t s = 0; s < scenarios; ++s) {
    const std::string name = r.cases.front().runs[s].scenario;
    MetricColumn cost{name, "cost", {}}, overshoot{name, "overshoot_percent", {}}, saturated{name, "saturated_fraction", {}};
    for (const ValidationCase& c : r.cases) {
      cost.values.push_back(c.runs[s].cost);
      overshoot.values.push_back(c.runs[s].overshoot_percent);
      saturated.values.push_back(c.runs[s].saturated_fraction);
    }
    columns.push_back(std::move(cost));
    columns.push_back(std::move(overshoot));
    columns.push_back(std::move(saturated));
  }
  return columns;
}

// The failure rate in each tenth of a quantity's drawn range (equal counts), to show what drives failures.
std::vector<double> FailureRateByDecile(const ValidationResult& r, std::size_t quantity, std::vector<double>& edges) {
  std::vector<std::pair<double, bool>> drawn;
  for (const ValidationCase& c : r.cases) drawn.push_back({Named(c.quantities)[quantity].second, c.failed});
  std::sort(drawn.begin(), drawn.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<double> rates;
  edges.clear();
  const std::size_t n = drawn.size();
  for (std::size_t d = 0; d < 10; ++d) {
    const std::size_t from = d * n / 10, to = (d + 1) * n / 10;
    if (from >= to) continue;
    int failed = 0;
    for (std::size_t i = from; i < to; ++i) failed += drawn[i].second ? 1 : 0;
    rates.push_back(static_cast<double>(failed) / static_cast<double>(to - from));
    edges.push_back(drawn[to - 1].first);
  }
  return rates;
}

std::string CasesCsv(const ValidationResult& r) {
  std::ostringstream csv;
  csv << "sample";
  if (r.cases.empty()) return csv.str() + "\n";
  for (const auto& [name, value] : Named(r.cases.front().quantities)) csv << "," << name;
  for (const RunCost& run : r.cases.front().runs) {
    csv << "," << run.scenario << "_cost," << run.scenario << "_overshoot_percent," << run.scenario
        << "_saturated_fraction," << run.scenario << "_diverged";
  }
  csv << ",cost,failed,why\n";
  for (const ValidationCase& c : r.cases) {
    csv << c.sample;
    for (const auto& [name, value] : Named(c.quantities)) csv << "," << ShortestText(value);
    for (const RunCost& run : c.runs) {
      csv << "," << ShortestText(run.cost) << "," << ShortestText(run.overshoot_percent) << ","
          << ShortestText(run.saturated_fraction) << "," << (run.diverged ? 1 : 0);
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
  j.IntegerField("failures", r.failures).Field("failure_probability", r.failure_probability);
  j.Key("failure_probability_ci95").BeginArray().Number(r.lower_95).Number(r.upper_95).EndArray();
  j.Key("metrics").BeginArray();
  for (const MetricColumn& m : Columns(r)) {
    j.BeginObject().Field("scenario", m.scenario).Field("metric", m.metric);
    j.Field("p05", Percentile(m.values, 0.05)).Field("p50", Percentile(m.values, 0.5));
    j.Field("p95", Percentile(m.values, 0.95)).Field("max", *std::max_element(m.values.begin(), m.values.end()));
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
void PrintCase(std::ostream& out, const ValidationCase& c) {
  out << "case " << c.sample << ":";
  for (const auto& [name, value] : Named(c.quantities)) out << " " << name << " " << Format("%.6g", value);
  out << "\n";
  for (const RunCost& run : c.runs) {
    out << Format("  %-12s cost %-10.4g overshoot %6.3g %%  saturated %5.3g %%%s\n", run.scenario.c_str(), run.cost,
                  run.overshoot_percent, 100.0 * run.saturated_fraction, run.diverged ? "  DIVERGED" : "");
  }
  out << (c.failed ? "FAILED: " + c.why : std::string("passed: no run diverged or broke a hard limit")) << "\n";
}

void PrintReport(std::ostream& out, const ValidationResult& r, const std::string& repeat) {
  const int n = static_cast<int>(r.cases.size());
  if (n == 1) return PrintCase(out, r.cases.front());
  out << Format("validate: %d cases, %d failed: failure probability %.4g (95 %% Clopper-Pearson interval [%.4g, %.4g]), "
                "%.1f s\n",
                n, r.failures, r.failure_probability, r.lower_95, r.upper_95, r.wall_time_s);
  out << Format("  %-12s %-20s %10s %10s %10s %10s\n", "scenario", "metric", "p05", "p50", "p95", "max");
  for (const MetricColumn& m : Columns(r)) {
    out << Format("  %-12s %-20s %10.4g %10.4g %10.4g %10.4g\n", m.scenario.c_str(), m.metric.c_str(),
                  Percentile(m.values, 0.05), Percentile(m.values, 0.5), Percentile(m.values, 0.95),
                  *std::max_element(m.values.begin(), m.values.end()));
  }
  if (r.failures > 0 && n >= 20) {
    out << "failure rate per tenth of each dispersed quantity (lowest tenth first; the tenth's upper edge):\n";
    for (std::size_t q = 0; q < Named(r.cases.front().quantities).size(); ++q) {
      std::vector<double> edges;
      const std::vector<double> rates = FailureRateByDecile(r, q, edges);
      if (edges.empty() || edges.front() == edges.back()) continue;  // not dispersed in this problem
      out << Format("  %-26s", Named(r.cases.front().quantities)[q].first.c_str());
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
  const auto first = Named(r.cases.front().quantities);
  std::vector<bool> varies(first.size(), false);
  for (const ValidationCase& c : r.cases) {
    const auto q = Named(c.quantities);
    for (std::size_t i = 0; i < q.size(); ++i) varies[i] = varies[i] || q[i].second != first[i].second;
  }
  for (const ValidationCase* c : worst) {
    out << Format("  sample %-7d cost %-10.4g", c->sample, c->cost);
    const auto q = Named(c->quantities);
    for (std::size_t i = 0; i < q.size(); ++i) {
      if (varies[i]) out << " " << q[i].first << " " << Format("%.4g", q[i].second);
    }
    out << (c->failed ? "  FAILED: " + c->why : std::string("")) << "\n";
  }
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

// What a rank sends rank 0: a status byte, then its encoded cases or the message of its error.
constexpr char kCasesFollow = 'C', kInputErrorFollows = 'I', kErrorFollows = 'E';

// Each rank flies its block; rank 0 gathers the blocks in rank order and returns the whole result (the
// others an empty one). An error on any rank is rethrown by rank 0 as the same exception type and
// message one process would have thrown (the first in rank order); the other ranks never wait for a
// rank that failed, since every rank takes part in the one gather whatever happened to it.
ValidationResult ValidateOverRanks(const MpiJob& job, const Problem& problem, const ControllerParams& gains,
                                   const ValidationOptions& o, const std::string& gains_name) {
  const auto start = std::chrono::steady_clock::now();
  std::string mine;
  try {
    const ValidationOptions block = BlockOf(o, job.rank(), job.ranks());
    std::vector<ValidationCase> cases;
    if (block.samples > 0) cases = ValidateGains(problem, gains, block).cases;
    mine = kCasesFollow + EncodeValidationCases(cases);
  } catch (const std::invalid_argument& e) {
    mine = kInputErrorFollows + gains_name + ": " + e.what();
  } catch (const std::exception& e) {
    mine = kErrorFollows + std::string(e.what());
  }
  const std::vector<std::string> blocks = job.GatherToFirst(mine);
  if (job.rank() != 0) return {};
  std::vector<ValidationCase> cases;
  cases.reserve(static_cast<std::size_t>(o.samples));
  for (const std::string& b : blocks) {
    const std::string body = b.substr(1);
    if (b.front() == kInputErrorFollows) throw InputError(body);
    if (b.front() == kErrorFollows) throw std::runtime_error(body);
    for (ValidationCase& c : DecodeValidationCases(body)) cases.push_back(std::move(c));
  }
  ValidationResult result = SummarizeValidation(std::move(cases));
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}
}  // namespace

std::string ValidateHelp() {
  std::ostringstream h;
  h << "quadtune validate: how likely are these gains to fail? Monte-Carlo validation over dispersed airframes.\n\n"
       "Usage:\n"
       "  quadtune validate --gains G.yaml --problem P.yaml [--samples N] [--seed S] [--widen F] [--threads T]\n"
       "                    [--out DIR] [--json] [--force]\n"
       "  quadtune validate --gains G.yaml --problem P.yaml [--seed S] [--widen F] --sample K\n\n"
    << Options()
    << "\nEach case draws an airframe from the problem's spread (its distribution and fractions, or the airframe's\n"
       "identified intervals: mass, inertia, thrust and torque coefficients, motor lag and delay) and flies every\n"
       "scenario of the problem. A case fails when a run diverges or breaks a hard limit of the problem\n"
       "(max_overshoot_percent, max_saturated_fraction); margin limits are not checked per case. The report\n"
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
  const bool force = vm["force"].as<bool>();
  std::optional<std::filesystem::path> out_dir;
  if (vm.count("out")) {
    out_dir = vm["out"].as<std::string>();
    RequireOutputFolder(*out_dir);
    if (!force) RequireEmptyOutputFolder(*out_dir);
  }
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
                             " --seed " + std::to_string(o.seed) + (o.widen != 1.0 ? " --widen " + ShortestText(o.widen) : "");
  const std::string json = SummaryJson(result, gains_path.string(), problem_path.string(), o);
  std::ostream& text = vm["json"].as<bool>() ? err : out;
  PrintReport(text, result, repeat);
  if (out_dir) {
    OutputFile cases(*out_dir / "cases.csv", true), summary(*out_dir / "summary.json", true);
    cases.stream() << CasesCsv(result);
    summary.stream() << json;
    cases.Commit();
    summary.Commit();
    text << "outputs:  " << out_dir->string() << "/ cases.csv, summary.json\n";
  }
  if (vm["json"].as<bool>()) out << json;
  return kExitOk;
}

}  // namespace quadtune::app
