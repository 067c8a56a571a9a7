// The objective the optimiser minimises: double Evaluate(const Eigen::VectorXd&) over the tuned
// parameters. Thread-safe (no mutable state: every evaluation builds its own plants and controllers),
// deterministic, and never throws: a diverged run costs a large finite penalty that ranks an earlier
// crash worse than a later one.
//
// Cost of one run (lower is better), by scenario kind:
//   step      Σ_axes ITAE [m·s²]                      (docs/controllers.md §3.4 suggestion)
//   sine      Σ_axes max |r − y| [m] × 10
//   waypoint  Σ_axes IAE [m·s] / |amplitude|
//   hover     Σ_levels Σ_axes max |e| [m] × 10
// plus 1 per oscillation beyond the first on a stepped axis, plus penalties for hard-limit violations
// (100 × the relative excess); the scenario weight multiplies it; spreads are averaged.
//
// Margin limits (HardLimits::margins, when any is on): every evaluation also measures a coarse
// estimate of the margins of each of HardLimits::margin_loops on the nominal airframe at hover
// (CoarseMarginOptions, ≈ 10 ms per rate loop, ≈ 80 ms per position loop, flown in the same thread
// pool as the runs), checks it against the limits made stricter by HardLimits::margin_guard, and adds
// 100 × the margin violation (MarginViolationOf: the largest relative shortfall; 10 for a loop that
// could not be measured) to the cost, and the violation as constraint 2. The coarse estimate is an
// estimate: `quadtune tune` re-checks the final gains with the full sweep.
#pragma once

#include <functional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/parameter_space.hpp"
#include "cost/problem.hpp"

namespace quadtune {

/// A diverged run: kDivergencePenalty·(2 − t_end/duration), so in [1, 2]·kDivergencePenalty.
inline constexpr double kDivergencePenalty = 1e6;

struct RunCost {
  std::string scenario;
  int spread_index = 0;  ///< 0 = nominal when included
  double cost = 0.0;     ///< weighted
  double overshoot_percent = 0.0;
  double saturated_fraction = 0.0;
  bool diverged = false;
};

struct Evaluation {
  double cost = 0.0;
  std::vector<RunCost> runs;
  /// Hard limits as g(x) ≤ 0 (max over runs): overshoot − limit [%], saturation − limit, and, only
  /// when the problem has margin limits, the margin violation (max over the loops).
  std::vector<double> constraints;
};

/// Index of the margin constraint in Evaluation::constraints.
inline constexpr int kMarginConstraint = 2;

/// What one process computed of an evaluation shared out over several (`mpirun … quadtune tune`): the
/// results of its work items, in item order (Objective::set_sharing says which items are whose).
struct EvaluationShare {
  std::vector<double> margin_violations{};  ///< MarginViolationOf of each of its margin loops
  std::vector<RunCost> runs{};              ///< each of its runs
};

/// Every part passes its own share and gets every part's, in part order (its own included). Called by
/// each part once per evaluation, from the thread that evaluates; each part must get the same shares.
using ShareExchange = std::function<std::vector<EvaluationShare>(const EvaluationShare& mine)>;

class Objective {
 public:
  /// Validates the problem (throws std::invalid_argument for a bad one).
  explicit Objective(Problem problem);

  [[nodiscard]] int dimension() const { return static_cast<int>(tuned_.size()); }
  /// The tuned parameters with their (possibly overridden) bounds, in vector order.
  [[nodiscard]] const std::vector<ParameterInfo>& parameters() const { return tuned_; }
  [[nodiscard]] Eigen::VectorXd InitialVector() const;
  [[nodiscard]] ControllerParams ParamsFromVector(const Eigen::VectorXd& x) const;
  [[nodiscard]] const Problem& problem() const { return problem_; }

  /// `threads` > 1 flies the runs (scenario × spread airframe) in parallel; the sum is taken in a fixed
  /// order, so the result is bit-identical for any thread count.
  [[nodiscard]] double Evaluate(const Eigen::VectorXd& x, int threads = 1) const noexcept;
  [[nodiscard]] Evaluation EvaluateDetailed(const Eigen::VectorXd& x, int threads = 1) const noexcept;
  /// Number of independent runs per evaluation (scenarios × spread airframes).
  [[nodiscard]] int runs_per_evaluation() const;
  /// The indices of Evaluation::constraints whose limit is on (what a search should impose).
  [[nodiscard]] std::vector<int> active_constraints() const;
  /// The sweep of the coarse margin estimate, and the limits it is checked against (tightened by the guard).
  [[nodiscard]] const MarginOptions& margin_options() const { return margin_options_; }
  [[nodiscard]] const MarginLimits& margin_check() const { return margin_check_; }
  /// The coarse margin estimate of loop `loop` on the nominal airframe, as an evaluation measures it
  /// (never throws: a failure or a null `params` is an invalid measurement).
  [[nodiscard]] LoopMargins EstimateMargins(const ControllerParams* params, const LoopId& loop) const noexcept;
  /// Whether evaluations may fly the runs of a controller that has a lane form (cascade and DCLIPID in the
  /// paper thrust form) as SIMD lanes, kLanes at a time (on by default; the results are the same to the
  /// bit either way). They do when that is faster: when the runs split over T threads give each thread
  /// three or more (batches of at most kLanes).
  void set_use_lanes(bool on) { use_lanes_ = on; }
  /// Shares every evaluation out over `parts` processes, of which this is `part`: the work items (the
  /// margin loops, then the runs longest first) go round in turn, item i to part i mod parts, so each part
  /// gets long and short ones alike; each part computes its own (in lanes and threads as alone), `exchange`
  /// brings the others' and every part takes the same fixed-order sum: the same cost, to the bit, as one
  /// process, on every part. parts = 1 (or no exchange) is one process. An exchange that returns shares of
  /// another shape than the parts computed ends the process (std::terminate: the parts cannot agree).
  void set_sharing(int part, int parts, ShareExchange exchange) {
    part_ = part, parts_ = parts, exchange_ = std::move(exchange);
  }
  /// The cost of the scenario figures of one run (exposed for reports and tests).
  [[nodiscard]] static double RunCostOf(const Scenario& scenario, const ScenarioFigures& figures,
                                        const HardLimits& limits);

 private:
  [[nodiscard]] RunCost Fly(const ControllerParams* params, std::size_t term, std::size_t plant) const noexcept;
  /// Flies the runs `run_tasks` (term × spread + plant) together in lanes into `runs`.
  void FlyInLanes(const ControllerParams& params, std::span<const std::size_t> run_tasks,
                  std::vector<RunCost>& runs) const noexcept;
  [[nodiscard]] RunCost CostOfRun(std::size_t term, std::size_t plant, const ScenarioFigures& figures) const;
  /// The scenario of term `term` as flown by plant `plant` (in that plant's world when it has one).
  [[nodiscard]] const Scenario& ScenarioOf(std::size_t term, std::size_t plant) const;

  Problem problem_;
  std::vector<Airframe> plants_;        // spread airframes
  std::vector<Scenario> worlds_;        // term × spread + plant: the scenarios in the given cases' worlds (or none)
  std::vector<ParameterInfo> full_;     // the whole parameter space of the family
  std::vector<ParameterInfo> tuned_;
  std::vector<int> tuned_index_;        // position of each tuned parameter in full_
  std::vector<std::pair<int, int>> tie_index_;  // (follower, leader) positions in full_
  Eigen::VectorXd full_initial_;
  std::vector<std::size_t> run_order_;     // the runs (term × spread + plant), longest scenario first
  bool use_lanes_ = true;
  int part_ = 0, parts_ = 1;
  ShareExchange exchange_{};
  MarginOptions margin_options_;
  MarginLimits margin_check_;
};

}  // namespace quadtune
