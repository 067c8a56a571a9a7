#include "optimize/tuner.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>

#include "core/format.hpp"

namespace quadtune {
namespace {

using Clock = std::chrono::steady_clock;

const std::map<std::string, nlopt::algorithm>& Algorithms() {
  static const std::map<std::string, nlopt::algorithm> algorithms = {
      {"GN_DIRECT_L", nlopt::GN_DIRECT_L},   {"GN_DIRECT", nlopt::GN_DIRECT},
      {"GN_CRS2_LM", nlopt::GN_CRS2_LM},     {"GN_ISRES", nlopt::GN_ISRES},
      {"GN_ESCH", nlopt::GN_ESCH},           {"GN_MLSL_LDS", nlopt::GN_MLSL_LDS},
      {"LN_BOBYQA", nlopt::LN_BOBYQA},       {"LN_SBPLX", nlopt::LN_SBPLX},
      {"LN_NELDERMEAD", nlopt::LN_NELDERMEAD}, {"LN_COBYLA", nlopt::LN_COBYLA},
      {"AUGLAG", nlopt::AUGLAG}};
  return algorithms;
}

nlopt::algorithm AlgorithmByName(const std::string& name, const char* option) {
  const auto it = Algorithms().find(name);
  if (it == Algorithms().end()) {
    std::string known;
    for (const auto& [n, a] : Algorithms()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument(std::string(option) + ": unknown algorithm '" + name + "'; expected one of " + known);
  }
  return it->second;
}

bool NeedsLocalOptimizer(const std::string& name) { return name == "GN_MLSL_LDS" || name == "AUGLAG"; }
bool TakesConstraints(const std::string& name) {
  return name == "LN_COBYLA" || name == "GN_ISRES" || name == "AUGLAG";
}

void ValidateStage(const StageOptions& s, const char* stage) {
  const std::string prefix = std::string(stage) + ".";
  AlgorithmByName(s.algorithm, (prefix + "algorithm").c_str());
  if (NeedsLocalOptimizer(s.algorithm)) AlgorithmByName(s.local_algorithm, (prefix + "local_algorithm").c_str());
  if (s.max_evaluations <= 0) {
    throw std::invalid_argument(prefix + "max_evaluations: expected a budget > 0, found " + std::to_string(s.max_evaluations));
  }
  if (!(s.max_time_s >= 0.0)) throw std::invalid_argument(prefix + "max_time_s: expected >= 0 (0 = no limit)");
  if (!(s.relative_x_tolerance >= 0.0) || !(s.relative_f_tolerance >= 0.0)) {
    throw std::invalid_argument(prefix + "tolerances: expected values >= 0");
  }
  if (s.population < 0) throw std::invalid_argument(prefix + "population: expected >= 0");
}

TerminationReason FromNlopt(nlopt::result r) {
  switch (r) {
    case nlopt::MAXEVAL_REACHED: return TerminationReason::kMaxEvaluations;
    case nlopt::MAXTIME_REACHED: return TerminationReason::kMaxTime;
    case nlopt::FORCED_STOP: return TerminationReason::kStopped;
    case nlopt::SUCCESS:
    case nlopt::STOPVAL_REACHED:
    case nlopt::FTOL_REACHED:
    case nlopt::XTOL_REACHED: return TerminationReason::kConverged;
    default: return TerminationReason::kFailure;
  }
}

// Feasible points beat infeasible ones; among feasible points the lower cost wins, among infeasible
// ones the smaller violation (so an unconstrained global stage cannot hand back an infeasible "best").
constexpr double kFeasibilityTolerance = 1e-6;
bool Better(double cost, double violation, double best_cost, double best_violation) {
  const bool feasible = violation <= kFeasibilityTolerance, best_feasible = best_violation <= kFeasibilityTolerance;
  if (feasible != best_feasible) return feasible;
  return feasible ? cost < best_cost : violation < best_violation;
}

double Violation(const SearchProblem& problem, const Evaluation& e) {
  double violation = 0.0;
  for (int index : problem.constraints) {
    const std::size_t i = static_cast<std::size_t>(index);
    if (i < e.constraints.size() && std::isfinite(e.constraints[i])) violation = std::max(violation, e.constraints[i]);
  }
  return violation;
}

// State shared by the NLopt callbacks of one stage (NLopt calls them from this thread, one at a time).
struct Stage {
  const SearchProblem& problem;
  const TunerOptions& options;
  const char* name;
  int max_evaluations;
  nlopt::opt* opt = nullptr;
  Clock::time_point start = Clock::now();
  int evaluations = 0, cached = 0;
  double best_cost = INFINITY;
  double best_violation = INFINITY;
  Eigen::VectorXd best_u;
  Eigen::VectorXd last_u;
  Evaluation last;

  const Evaluation& EvaluateAt(const std::vector<double>& u_values) {
    const Eigen::VectorXd u = Eigen::Map<const Eigen::VectorXd>(u_values.data(), static_cast<Eigen::Index>(u_values.size()));
    if (evaluations > 0 && u == last_u) return last;
    const Eigen::VectorXd x = FromUnit(problem.parameters, u);
    const std::optional<StoredEvaluation> stored = options.cached ? options.cached(x) : std::nullopt;
    if (stored) {
      last = Evaluation{stored->cost, {}, stored->constraints};
      ++cached;
    } else {
      last = problem.evaluate(x, options.threads);
      if (options.record) options.record(x, {last.cost, last.constraints});
    }
    last_u = u;
    ++evaluations;
    const double violation = Violation(problem, last);
    if (Better(last.cost, violation, best_cost, best_violation)) best_cost = last.cost, best_violation = violation, best_u = u;
    if (options.progress) {
      options.progress({name, evaluations, max_evaluations, best_cost,
                        std::chrono::duration<double>(Clock::now() - start).count()});
    }
    if (options.stop && options.stop->load()) opt->force_stop();
    return last;
  }
};

double ObjectiveCallback(const std::vector<double>& u, std::vector<double>& gradient, void* data) {
  if (!gradient.empty()) std::fill(gradient.begin(), gradient.end(), 0.0);  // derivative-free only
  return static_cast<Stage*>(data)->EvaluateAt(u).cost;
}

struct ConstraintData {
  Stage* stage;
  std::size_t index;
};
double ConstraintCallback(const std::vector<double>& u, std::vector<double>& gradient, void* data) {
  if (!gradient.empty()) std::fill(gradient.begin(), gradient.end(), 0.0);
  const auto* c = static_cast<ConstraintData*>(data);
  const Evaluation& e = c->stage->EvaluateAt(u);
  return c->index < e.constraints.size() && std::isfinite(e.constraints[c->index]) ? e.constraints[c->index] : 0.0;
}

StageSummary RunStage(const SearchProblem& problem, const TunerOptions& options, const StageOptions& s,
                      const char* name, Eigen::VectorXd& u) {
  const unsigned n = static_cast<unsigned>(problem.parameters.size());
  nlopt::opt opt(AlgorithmByName(s.algorithm, name), n);
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_maxeval(s.max_evaluations);
  if (s.max_time_s > 0.0) opt.set_maxtime(s.max_time_s);
  opt.set_xtol_rel(s.relative_x_tolerance);
  opt.set_ftol_rel(s.relative_f_tolerance);
  if (s.population > 0) opt.set_population(static_cast<unsigned>(s.population));
  if (NeedsLocalOptimizer(s.algorithm)) {
    nlopt::opt local(AlgorithmByName(s.local_algorithm, name), n);
    local.set_xtol_rel(s.relative_x_tolerance);
    local.set_ftol_rel(s.relative_f_tolerance);
    opt.set_local_optimizer(local);
  }
  Stage stage{.problem = problem, .options = options, .name = name, .max_evaluations = s.max_evaluations, .opt = &opt,
              .start = Clock::now(), .evaluations = 0, .cached = 0, .best_cost = INFINITY,
              .best_violation = INFINITY, .best_u = u, .last_u = u, .last = Evaluation{}};
  opt.set_min_objective(ObjectiveCallback, &stage);
  // Constraints g(x) ≤ 0 where the algorithm takes them (for an Objective they are also penalties).
  std::vector<ConstraintData> constraints;
  if (TakesConstraints(s.algorithm)) {
    for (int index : problem.constraints) constraints.push_back({&stage, static_cast<std::size_t>(index)});
    for (ConstraintData& c : constraints) opt.add_inequality_constraint(ConstraintCallback, &c, 1e-6);
  }

  StageSummary summary;
  summary.algorithm = s.algorithm;
  nlopt::srand(s.seed);
  std::vector<double> x(u.data(), u.data() + u.size());
  summary.initial_cost = stage.EvaluateAt(x).cost;
  try {
    double value = 0.0;
    summary.termination = FromNlopt(opt.optimize(x, value));
  } catch (const nlopt::forced_stop&) {
    summary.termination = TerminationReason::kStopped;
  } catch (const std::exception& e) {
    summary.termination = TerminationReason::kFailure;
    summary.message = e.what();
  }
  if (options.stop && options.stop->load()) summary.termination = TerminationReason::kStopped;
  if (summary.message.empty()) summary.message = ToString(summary.termination);
  summary.best_cost = stage.best_cost;
  summary.best_violation = stage.best_violation;
  summary.evaluations = stage.evaluations;
  summary.cached_evaluations = stage.cached;
  summary.wall_time_s = std::chrono::duration<double>(Clock::now() - stage.start).count();
  u = stage.best_u;
  return summary;
}

}  // namespace

const char* ToString(TerminationReason reason) {
  switch (reason) {
    case TerminationReason::kConverged: return "converged (tolerance reached)";
    case TerminationReason::kMaxEvaluations: return "evaluation budget used";
    case TerminationReason::kMaxTime: return "time limit reached";
    case TerminationReason::kStopped: return "stopped by the user";
    case TerminationReason::kSkipped: return "skipped";
    case TerminationReason::kFailure: return "failed";
  }
  return "unknown";
}

std::vector<std::string> TunerAlgorithms() {
  std::vector<std::string> names;
  for (const auto& [name, algorithm] : Algorithms()) names.push_back(name);
  return names;
}

void TunerOptions::Validate() const {
  if (run_global) ValidateStage(global, "global");
  if (run_local) ValidateStage(local, "local");
  if (threads < 1 || threads > 256) throw std::invalid_argument("threads: expected 1..256, found " + std::to_string(threads));
}

namespace {
bool IsLog(const ParameterInfo& p) { return p.log_scale && p.lower > 0.0; }
}  // namespace

Eigen::VectorXd ToUnit(const std::vector<ParameterInfo>& parameters, const Eigen::VectorXd& x) {
  Eigen::VectorXd u(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const ParameterInfo& p = parameters[static_cast<std::size_t>(i)];
    const double v = std::clamp(x[i], p.lower, p.upper);
    if (p.upper == p.lower) {
      u[i] = 0.0;
    } else if (IsLog(p)) {
      u[i] = std::log(v / p.lower) / std::log(p.upper / p.lower);
    } else {
      u[i] = (v - p.lower) / (p.upper - p.lower);
    }
  }
  return u;
}

Eigen::VectorXd FromUnit(const std::vector<ParameterInfo>& parameters, const Eigen::VectorXd& u) {
  Eigen::VectorXd x(u.size());
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    const ParameterInfo& p = parameters[static_cast<std::size_t>(i)];
    const double t = std::clamp(u[i], 0.0, 1.0);
    x[i] = IsLog(p) ? p.lower * std::pow(p.upper / p.lower, t) : p.lower + t * (p.upper - p.lower);
    x[i] = std::clamp(x[i], p.lower, p.upper);  // round-off must not leave the bounds
  }
  return x;
}

TunerSummary Search(const SearchProblem& problem, const TunerOptions& options) {
  options.Validate();
  if (problem.parameters.empty()) throw std::invalid_argument("tune: the problem has no parameters to tune");
  for (const ParameterInfo& p : problem.parameters) {
    if (!(p.lower <= p.upper)) {
      throw std::invalid_argument("bounds." + p.name + ": expected lower <= upper, found [" + std::to_string(p.lower) +
                                  ", " + std::to_string(p.upper) + "]");
    }
  }
  const Clock::time_point start = Clock::now();
  TunerSummary summary;
  summary.initial_x = problem.initial_x;
  Eigen::VectorXd u = ToUnit(problem.parameters, problem.initial_x);
  const Evaluation initial = problem.evaluate(FromUnit(problem.parameters, u), options.threads);
  summary.initial_cost = initial.cost;
  summary.best_cost = summary.initial_cost;
  double best_violation = Violation(problem, initial);
  Eigen::VectorXd best_u = u;
  auto keep = [&](const StageSummary& stage) {
    if (Better(stage.best_cost, stage.best_violation, summary.best_cost, best_violation)) {
      summary.best_cost = stage.best_cost, best_violation = stage.best_violation, best_u = u;
    }
  };
  auto stopped = [&] { return options.stop && options.stop->load(); };
  if (options.run_global && !stopped()) {
    summary.global = RunStage(problem, options, options.global, "global", u);
    keep(summary.global);
    summary.termination = summary.global.termination;
  }
  u = best_u;
  if (options.run_local && !stopped()) {
    summary.local = RunStage(problem, options, options.local, "local", u);
    keep(summary.local);
    summary.termination = summary.local.termination;
  }
  if (stopped()) summary.termination = TerminationReason::kStopped;
  summary.best_x = FromUnit(problem.parameters, best_u);
  summary.best_violation = best_violation;
  summary.evaluations = 1 + summary.global.evaluations + summary.local.evaluations;
  summary.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
  return summary;
}

TunerSummary Tune(const Objective& objective, const TunerOptions& options) {
  SearchProblem problem{objective.parameters(), objective.InitialVector(),
                        [&objective](const Eigen::VectorXd& x, int threads) { return objective.EvaluateDetailed(x, threads); },
                        objective.active_constraints()};  // every limit of the problem, margins included
  return Search(problem, options);
}

std::string TunerSummary::BriefReport() const {
  std::ostringstream out;
  auto stage = [&](const char* name, const StageSummary& s) {
    if (s.termination == TerminationReason::kSkipped) return;
    char line[256];
    std::snprintf(line, sizeof line, "%s %s: %d evaluations in %.1f s, best %.6g (%s)\n", name, s.algorithm.c_str(),
                  s.evaluations, s.wall_time_s, s.best_cost, s.message.c_str());
    out << line;
  };
  stage("global", global);
  stage("local ", local);
  char line[256];
  std::snprintf(line, sizeof line, "cost %.6g -> %.6g (%s), %d evaluations, %.1f s\n", initial_cost, best_cost,
                PercentChange(initial_cost, best_cost).c_str(), evaluations, wall_time_s);
  out << line;
  return out.str();
}

std::string TunerSummary::FullReport(const std::vector<ParameterInfo>& parameters) const {
  std::ostringstream out;
  out << BriefReport();
  char line[256];
  std::snprintf(line, sizeof line, "%-34s %12s %12s %12s %12s\n", "parameter", "lower", "upper", "initial", "tuned");
  out << line;
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const ParameterInfo& p = parameters[i];
    const Eigen::Index k = static_cast<Eigen::Index>(i);
    std::snprintf(line, sizeof line, "%-34s %12.5g %12.5g %12.5g %12.5g%s\n", p.name.c_str(), p.lower, p.upper,
                  initial_x.size() > k ? initial_x[k] : NAN, best_x.size() > k ? best_x[k] : NAN,
                  p.log_scale && p.lower > 0.0 ? "  (log)" : "");
    out << line;
  }
  return out.str();
}

}  // namespace quadtune
