#include "optimize/tuned_check.hpp"

#include <chrono>
#include <functional>
#include <stdexcept>

#include "core/parallel.hpp"

namespace quadtune {
namespace {

LoopMargins FullSweep(const Problem& problem, const ControllerParams& params, const LoopId& loop) {
  try {
    return MeasureLoopMargins(problem.airframe, params, loop,
                              FullMarginOptions(params, problem.simulation.physics_rate_hz));
  } catch (const std::invalid_argument& e) {  // options the controller's loop rates do not allow
    LoopMargins m;
    m.loop = LoopName(loop);
    m.note = e.what();
    return m;
  }
}

std::vector<std::string> Violations(const MarginCheck& check, LoopMargins LoopMarginCheck::*which) {
  std::vector<std::string> out;
  for (const LoopMarginCheck& c : check.loops) {
    for (const MarginViolation& v : CheckMarginLimits(c.*which, check.limits)) out.push_back(v.message);
  }
  return out;
}

}  // namespace

MarginCheck CheckMargins(const Objective& objective, const ControllerParams& tuned, int threads) {
  const Problem& problem = objective.problem();
  MarginCheck check;
  check.enabled = problem.limits.HasMarginLimits();
  if (!check.enabled) return check;
  const auto start = std::chrono::steady_clock::now();
  check.limits = problem.limits.margins;
  check.guard = problem.limits.margin_guard;
  check.loops.resize(problem.limits.margin_loops.size());
  std::vector<std::function<void()>> tasks;
  for (std::size_t i = 0; i < check.loops.size(); ++i) {
    LoopMarginCheck& c = check.loops[i];
    c.loop = problem.limits.margin_loops[i];
    tasks.emplace_back([&problem, &c] { c.initial = FullSweep(problem, problem.initial, c.loop); });
    tasks.emplace_back([&problem, &c, &tuned] { c.tuned = FullSweep(problem, tuned, c.loop); });
    tasks.emplace_back([&objective, &c, &tuned] { c.tuned_coarse = objective.EstimateMargins(&tuned, c.loop); });
  }
  RunTasks(tasks, threads);
  check.violations = Violations(check, &LoopMarginCheck::tuned);
  check.initial_violations = Violations(check, &LoopMarginCheck::initial);
  check.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return check;
}

std::string RunLabel(const RunCost& run, const Spread& spread) {
  // Without the nominal airframe, run index 0 is the first spread airframe.
  const bool nominal = run.spread_index == 0 && (spread.include_nominal || spread.samples == 0);
  const int sample = run.spread_index + (spread.include_nominal ? 0 : 1);
  return run.scenario + (nominal ? " (nominal airframe)" : " (spread airframe " + std::to_string(sample) + ")");
}

TunedGainsCheck CheckTunedGains(const Objective& objective, const Eigen::VectorXd& tuned_x, int threads) {
  TunedGainsCheck check;
  check.evaluation = objective.EvaluateDetailed(tuned_x, threads);
  check.margins = CheckMargins(objective, objective.ParamsFromVector(tuned_x), threads);
  for (const RunCost& run : check.evaluation.runs) {
    if (run.diverged) check.diverged.push_back(RunLabel(run, objective.problem().spread));
  }
  return check;
}

}  // namespace quadtune
