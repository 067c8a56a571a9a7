#include "optimize/tuned_check.hpp"

#include <algorithm>
#include <chrono>
#include <functional>
#include <stdexcept>

#include "core/parallel.hpp"

namespace quadtune {
namespace {

LoopMargins Sweep(const Problem& problem, const ControllerParams& params, const LoopId& loop, bool full) {
  const double rate_hz = problem.simulation.physics_rate_hz;
  try {
    return MeasureLoopMargins(problem.airframe, params, loop,
                              full ? FullMarginOptions(params, rate_hz) : CoarseMarginOptions(params, rate_hz));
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
    tasks.emplace_back([&problem, &c] { c.initial = Sweep(problem, problem.initial, c.loop, true); });
    tasks.emplace_back([&problem, &c, &tuned] { c.tuned = Sweep(problem, tuned, c.loop, true); });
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

std::vector<LoopResponses> MeasureResponses(const Objective& objective, const ControllerParams& tuned,
                                            const MarginCheck& check, int threads) {
  const Problem& problem = objective.problem();
  std::vector<LoopResponses> responses;
  for (const auto kind : {LoopId::Kind::kRate, LoopId::Kind::kPosition}) {
    for (int axis = 0; axis < 3; ++axis) responses.push_back({.loop = {kind, axis}, .initial = {}, .tuned = {}});
  }
  std::vector<std::function<void()>> tasks;
  for (LoopResponses& r : responses) {
    const auto measured = std::find_if(check.loops.begin(), check.loops.end(),
                                       [&](const LoopMarginCheck& c) { return c.loop == r.loop; });
    if (measured != check.loops.end()) {
      r.initial = measured->initial;
      r.tuned = measured->tuned;
      r.full_sweep = true;
      continue;
    }
    tasks.emplace_back([&problem, &r] { r.initial = Sweep(problem, problem.initial, r.loop, false); });
    tasks.emplace_back([&problem, &tuned, &r] { r.tuned = Sweep(problem, tuned, r.loop, false); });
  }
  RunTasks(tasks, threads);
  return responses;
}

TunedGainsCheck CheckTunedGains(const Objective& objective, const Eigen::VectorXd& tuned_x, int threads) {
  TunedGainsCheck check;
  check.evaluation = objective.EvaluateDetailed(tuned_x, threads);
  const ControllerParams tuned = objective.ParamsFromVector(tuned_x);
  check.margins = CheckMargins(objective, tuned, threads);
  check.responses = MeasureResponses(objective, tuned, check.margins, threads);
  for (const RunCost& run : check.evaluation.runs) {
    if (run.diverged) check.diverged.push_back(RunLabel(run, objective.problem().spread));
  }
  return check;
}

}  // namespace quadtune
