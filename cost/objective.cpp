#include "cost/objective.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <numeric>
#include <optional>
#include <span>
#include <stdexcept>

#include "core/parallel.hpp"
#include "core/plant_lanes.hpp"
#include "cost/run_lanes.hpp"

namespace quadtune {
namespace {

double Sum3(const double v[3]) { return v[0] + v[1] + v[2]; }

}  // namespace

Objective::Objective(Problem problem) : problem_(std::move(problem)) {
  problem_.Validate();
  plants_ = SpreadAirframes(problem_.airframe, problem_.spread);
  const std::vector<GivenCase>& given = problem_.spread.given;
  if (std::any_of(given.begin(), given.end(), [](const GivenCase& g) { return !g.world.IsNominal(); })) {
    const std::size_t nominal = plants_.size() - given.size();  // 1 when the nominal airframe flies first
    for (const ScenarioTerm& term : problem_.scenarios) {
      for (std::size_t k = 0; k < plants_.size(); ++k) {
        worlds_.push_back(k < nominal ? term.scenario : ScenarioInWorld(term.scenario, given[k - nominal].world));
      }
    }
  }
  full_ = std::visit([](const auto& p) { return ParameterSpace(p); }, problem_.initial);
  full_initial_ = std::visit([](const auto& p) { return ToVector(p); }, problem_.initial);
  for (int i = 0; i < static_cast<int>(full_.size()); ++i) {
    const ParameterInfo& info = full_[static_cast<std::size_t>(i)];
    const auto& names = problem_.tuned_parameters;
    if (!names.empty() && std::find(names.begin(), names.end(), info.name) == names.end()) continue;
    const bool follower = std::any_of(problem_.ties.begin(), problem_.ties.end(),
                                      [&](const auto& tie) { return tie.first == info.name; });
    if (follower) continue;
    ParameterInfo tuned = info;
    for (const auto& [name, range] : problem_.bounds) {
      if (name == info.name) tuned.lower = range.first, tuned.upper = range.second;
    }
    tuned_.push_back(tuned);
    tuned_index_.push_back(i);
  }
  auto index_of = [&](const std::string& name) {
    return static_cast<int>(std::find_if(full_.begin(), full_.end(), [&](const ParameterInfo& p) { return p.name == name; }) -
                            full_.begin());
  };
  for (const auto& [follower, leader] : problem_.ties) tie_index_.emplace_back(index_of(follower), index_of(leader));
  // The runs, longest scenario first (balances the threads; in lanes, batches runs of similar length).
  run_order_.resize(problem_.scenarios.size() * plants_.size());
  std::iota(run_order_.begin(), run_order_.end(), 0);
  std::stable_sort(run_order_.begin(), run_order_.end(), [&](std::size_t a, std::size_t b) {
    return problem_.scenarios[a / plants_.size()].scenario.duration_s >
           problem_.scenarios[b / plants_.size()].scenario.duration_s;
  });
  if (problem_.limits.HasMarginLimits()) {
    margin_options_ = CoarseMarginOptions(problem_.initial, problem_.simulation.physics_rate_hz);
    margin_check_ = problem_.limits.margins.Tightened(problem_.limits.margin_guard);
    margin_options_.Validate();
  }
}

int Objective::runs_per_evaluation() const {
  return static_cast<int>(problem_.scenarios.size() * plants_.size());
}

std::vector<int> Objective::active_constraints() const {
  std::vector<int> on;
  if (std::isfinite(problem_.limits.max_overshoot_percent)) on.push_back(0);
  if (problem_.limits.max_saturated_fraction < 1.0) on.push_back(1);
  if (problem_.limits.HasMarginLimits()) on.push_back(kMarginConstraint);
  return on;
}

LoopMargins Objective::EstimateMargins(const ControllerParams* params, const LoopId& loop) const noexcept {
  LoopMargins m;
  try {
    m.loop = LoopName(loop);
    if (params == nullptr) {
      m.note = "gains the controller rejects";
      return m;
    }
    m = MeasureLoopMargins(problem_.airframe, *params, loop, margin_options_);
  } catch (const std::exception& e) {
    m.valid = false;
    m.note = std::string("measurement failed: ") + e.what();
  }
  return m;
}

Eigen::VectorXd Objective::InitialVector() const {
  Eigen::VectorXd x(dimension());
  for (int i = 0; i < dimension(); ++i) x[i] = full_initial_[tuned_index_[static_cast<std::size_t>(i)]];
  return x;
}

ControllerParams Objective::ParamsFromVector(const Eigen::VectorXd& x) const {
  Eigen::VectorXd full = full_initial_;
  for (int i = 0; i < dimension(); ++i) full[tuned_index_[static_cast<std::size_t>(i)]] = x[i];
  for (const auto& [follower, leader] : tie_index_) full[follower] = full[leader];
  return std::visit([&](const auto& p) -> ControllerParams { return FromVector(p, full); }, problem_.initial);
}

double Objective::RunCostOf(const Scenario& scenario, const ScenarioFigures& f, const HardLimits& limits) {
  if (f.result.diverged()) {
    return kDivergencePenalty * (2.0 - f.result.end_time_s / scenario.duration_s);
  }
  double cost = 0.0;
  double overshoot = 0.0;
  switch (scenario.kind) {
    case ScenarioKind::kStep:
    case ScenarioKind::kWaypoint:
      for (int i = 0; i < 3; ++i) {
        if (scenario.amplitude_m[i] == 0.0) continue;
        const StepMetrics& m = (*f.step)[i];
        cost += scenario.kind == ScenarioKind::kStep ? m.itae_m_s2 : m.iae_m_s / std::fabs(scenario.amplitude_m[i]);
        cost += std::max(0, m.oscillation_count - 1);
        overshoot = std::max(overshoot, m.overshoot_percent);
      }
      break;
    case ScenarioKind::kSine:
      for (const SineMetrics& m : *f.sine) cost += 10.0 * m.max_error_m;
      break;
    case ScenarioKind::kHover:
      for (const HoverLevelMetrics& level : *f.hover) cost += 10.0 * Sum3(level.max_error_m);
      break;
  }
  if (overshoot > limits.max_overshoot_percent) {
    cost += 100.0 * (overshoot - limits.max_overshoot_percent) / std::max(limits.max_overshoot_percent, 1.0);
  }
  if (f.saturated_fraction > limits.max_saturated_fraction) {
    cost += 100.0 * (f.saturated_fraction - limits.max_saturated_fraction) / std::max(limits.max_saturated_fraction, 0.01);
  }
  return std::isfinite(cost) ? cost : kDivergencePenalty;
}

const Scenario& Objective::ScenarioOf(std::size_t term, std::size_t plant) const {
  return worlds_.empty() ? problem_.scenarios[term].scenario : worlds_[term * plants_.size() + plant];
}

RunCost Objective::CostOfRun(std::size_t term_index, std::size_t k, const ScenarioFigures& f) const {
  const ScenarioTerm& term = problem_.scenarios[term_index];
  RunCost run{.scenario = term.scenario.name, .spread_index = static_cast<int>(k), .cost = 0.0,
              .overshoot_percent = 0.0, .saturated_fraction = 0.0, .diverged = true};
  run.cost = term.weight * RunCostOf(ScenarioOf(term_index, k), f, problem_.limits);
  run.diverged = f.result.diverged();
  run.saturated_fraction = f.saturated_fraction;
  if (f.step) {
    for (const StepMetrics& m : *f.step) {
      if (std::isfinite(m.overshoot_percent)) run.overshoot_percent = std::max(run.overshoot_percent, m.overshoot_percent);
    }
  }
  return run;
}

RunCost Objective::Fly(const ControllerParams* params, std::size_t term_index, std::size_t k) const noexcept {
  const ScenarioTerm& term = problem_.scenarios[term_index];
  RunCost crash{.scenario = term.scenario.name, .spread_index = static_cast<int>(k),
                .cost = term.weight * 2.0 * kDivergencePenalty, .overshoot_percent = 0.0, .saturated_fraction = 0.0,
                .diverged = true};
  if (params == nullptr) return crash;  // a vector the controller cannot take ranks as the worst crash
  try {
    return CostOfRun(term_index, k,
                     RunScenario(plants_[k], problem_.airframe, *params, ScenarioOf(term_index, k), problem_.simulation, [](const Sample&) {}));
  } catch (const std::exception&) {
    // Parameters the controller rejects (e.g. outside their valid range): the worst crash.
  }
  return crash;
}

void Objective::FlyInLanes(const ControllerParams& params, std::span<const std::size_t> run_tasks,
                           std::vector<RunCost>& runs) const noexcept {
  const std::size_t spread = plants_.size();
  try {
    std::vector<LaneRun> lanes;
    for (const std::size_t task : run_tasks) {
      lanes.push_back({&plants_[task % spread], &problem_.airframe, &ScenarioOf(task / spread, task % spread)});
    }
    const std::vector<ScenarioFigures> figures =
        RunScenariosInLanes(lanes, params, problem_.simulation);
    for (std::size_t j = 0; j < run_tasks.size(); ++j) {
      runs[run_tasks[j]] = CostOfRun(run_tasks[j] / spread, run_tasks[j] % spread, figures[j]);
    }
  } catch (const std::exception&) {
    // What RunScenario would throw (rejected parameters): fly them one by one, which ranks them as it does.
    for (const std::size_t task : run_tasks) runs[task] = Fly(&params, task / spread, task % spread);
  }
}

Evaluation Objective::EvaluateDetailed(const Eigen::VectorXd& x, int threads) const noexcept {
  std::optional<ControllerParams> params;
  if (x.size() == dimension() && x.allFinite()) {
    try {
      params = ParamsFromVector(x);
    } catch (const std::exception&) {
    }
  }
  const std::size_t run_count = problem_.scenarios.size() * plants_.size();
  std::vector<RunCost> runs(run_count);
  // The margin loops are measured first: the position loops' dwells are the longest tasks.
  const std::size_t margin_loops = problem_.limits.HasMarginLimits() ? problem_.limits.margin_loops.size() : 0;
  std::vector<double> violations(margin_loops);
  // This process's work items (set_sharing): item i of the margin loops, then the runs longest first, is
  // part i mod parts's; alone, all of them.
  const bool shared = parts_ > 1 && exchange_;
  const std::size_t parts = shared ? static_cast<std::size_t>(parts_) : 1, items = margin_loops + run_order_.size();
  std::vector<std::size_t> my_loops, my_runs;
  for (std::size_t i = shared ? static_cast<std::size_t>(part_) : 0; i < items; i += parts) {
    if (i < margin_loops) my_loops.push_back(i);
    else my_runs.push_back(run_order_[i - margin_loops]);
  }
  // Work items: the margin loops, then the runs (longest first) one by one, or in batches flown as SIMD
  // lanes where the controller has a lane form (the same figures to the bit, faster).
  const ControllerParams* p = params ? &*params : nullptr;
  // An eight-lane step costs about 2.3 one-vehicle steps whether its lanes are full or not (bench/README.md),
  // so the runs are split evenly over the threads, at most kLanes per batch, and flown as lanes when each
  // batch holds three runs or more; fewer fly faster one by one.
  const std::size_t lane_threads = static_cast<std::size_t>(std::max(threads, 1));
  const std::size_t per_thread = std::min<std::size_t>(kLanes, (my_runs.size() + lane_threads - 1) / lane_threads);
  const bool lanes = use_lanes_ && p != nullptr && CanRunInLanes(*p) && per_thread >= 3;
  const std::size_t width = lanes ? per_thread : 1;
  const std::size_t batches = (my_runs.size() + width - 1) / width;
  ForEachInParallel(my_loops.size() + batches, threads, [&](std::size_t i) {
    if (i < my_loops.size()) {
      const std::size_t loop = my_loops[i];
      violations[loop] = MarginViolationOf(EstimateMargins(p, problem_.limits.margin_loops[loop]), margin_check_);
      return;
    }
    const std::size_t first = (i - my_loops.size()) * width;
    const std::span<const std::size_t> batch(my_runs.data() + first, std::min(width, my_runs.size() - first));
    if (lanes) {
      FlyInLanes(*p, batch, runs);
    } else {
      runs[batch[0]] = Fly(p, batch[0] / plants_.size(), batch[0] % plants_.size());
    }
  });
  if (shared) {  // every part's results, item i the next of part i mod parts's
    EvaluationShare mine;
    for (const std::size_t loop : my_loops) mine.margin_violations.push_back(violations[loop]);
    for (const std::size_t run : my_runs) mine.runs.push_back(runs[run]);
    const std::vector<EvaluationShare> all = exchange_(mine);
    if (all.size() != parts) std::terminate();
    std::vector<std::size_t> next_loop(parts, 0), next_run(parts, 0);
    for (std::size_t i = 0; i < items; ++i) {
      const EvaluationShare& share = all[i % parts];
      std::size_t& next = i < margin_loops ? next_loop[i % parts] : next_run[i % parts];
      if (next >= (i < margin_loops ? share.margin_violations.size() : share.runs.size())) std::terminate();
      if (i < margin_loops) violations[i] = share.margin_violations[next++];
      else runs[run_order_[i - margin_loops]] = share.runs[next++];
    }
    for (std::size_t k = 0; k < parts; ++k) {
      if (next_loop[k] != all[k].margin_violations.size() || next_run[k] != all[k].runs.size()) std::terminate();
    }
  }

  // Fixed-order reduction: the same sum for any thread count.
  Evaluation e;
  e.constraints.assign(2, -INFINITY);
  for (std::size_t term = 0; term < problem_.scenarios.size(); ++term) {
    double sum = 0.0;
    for (std::size_t k = 0; k < plants_.size(); ++k) {
      const RunCost& run = runs[term * plants_.size() + k];
      e.constraints[0] = std::max(e.constraints[0], run.overshoot_percent - problem_.limits.max_overshoot_percent);
      e.constraints[1] = std::max(e.constraints[1], run.saturated_fraction - problem_.limits.max_saturated_fraction);
      sum += run.cost;
    }
    e.cost += sum / static_cast<double>(plants_.size());
  }
  e.runs = std::move(runs);
  if (!violations.empty()) {
    double violation = -INFINITY;
    for (const double v : violations) violation = std::max(violation, v);
    e.constraints.push_back(violation);
    if (violation > 0.0) e.cost += 100.0 * violation;
  }
  return e;
}

double Objective::Evaluate(const Eigen::VectorXd& x, int threads) const noexcept {
  return EvaluateDetailed(x, threads).cost;
}

}  // namespace quadtune
