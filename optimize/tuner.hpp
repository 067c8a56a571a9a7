// The tuner: a global NLopt search over the objective's parameters, then a local refinement
// (docs/architecture.md "Tuner"; options in, summary out, as Ceres does). The search runs in a normalised
// space u ∈ [0, 1]ⁿ, logarithmic where the parameter space says so, so the bounds always hold.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cost/objective.hpp"

namespace quadtune {

enum class TerminationReason { kConverged, kMaxEvaluations, kMaxTime, kStopped, kSkipped, kFailure };
const char* ToString(TerminationReason reason);

struct StageOptions {
  /// NLopt algorithm name without the NLOPT_ prefix, e.g. GN_DIRECT_L, GN_CRS2_LM, GN_ISRES, GN_ESCH,
  /// GN_MLSL_LDS (global), LN_BOBYQA, LN_SBPLX, LN_NELDERMEAD, LN_COBYLA, AUGLAG (local).
  std::string algorithm;
  /// The subsidiary local optimiser of GN_MLSL_LDS and AUGLAG.
  std::string local_algorithm = "LN_BOBYQA";
  int max_evaluations = 500;            ///< > 0
  double max_time_s = 0.0;              ///< 0 = no time limit (a time limit makes results machine-dependent)
  double relative_x_tolerance = 1e-4;   ///< on the normalised parameters
  double relative_f_tolerance = 1e-6;
  std::uint64_t seed = 1;               ///< NLopt's random seed for stochastic algorithms
  int population = 0;                   ///< 0 = NLopt's default
};

/// What a checkpoint keeps of one evaluation.
struct StoredEvaluation {
  double cost = 0.0;
  std::vector<double> constraints;
};

struct TuneProgress {
  const char* stage;  ///< "global" or "local"
  int evaluations;    ///< in this stage
  int max_evaluations;
  double best_cost;
  double elapsed_s;   ///< in this stage
};

struct TunerOptions {
  /// The global stage spends its budget (no tolerance stop): DIRECT and friends otherwise stop early.
  StageOptions global{.algorithm = "GN_DIRECT_L", .max_evaluations = 600, .relative_x_tolerance = 0.0,
                      .relative_f_tolerance = 0.0};
  StageOptions local{.algorithm = "LN_BOBYQA", .max_evaluations = 300};
  bool run_global = true;
  bool run_local = true;
  int threads = 1;  ///< threads per evaluation (results do not depend on it)
  /// Called after every evaluation (from the search thread).
  std::function<void(const TuneProgress&)> progress;
  /// Set to true (e.g. from a SIGINT handler) to end the search; the best point so far is returned.
  const std::atomic<bool>* stop = nullptr;
  /// Checkpoint hooks: a stored result for a point (replayed on resume: the same seed asks for the
  /// same points, so the search fast-forwards to where it stopped), and every new evaluation.
  std::function<std::optional<StoredEvaluation>(const Eigen::VectorXd& x)> cached;
  std::function<void(const Eigen::VectorXd& x, const StoredEvaluation& result)> record;

  /// Throws std::invalid_argument naming the option: unknown algorithm, budget ≤ 0, …
  void Validate() const;
};

struct StageSummary {
  std::string algorithm;
  TerminationReason termination = TerminationReason::kSkipped;
  std::string message;
  double initial_cost = 0.0;  ///< the cost at the stage's starting point
  double best_cost = 0.0;
  double best_violation = 0.0;  ///< max constraint value at the best point (≤ 0: feasible)
  int evaluations = 0;
  int cached_evaluations = 0;  ///< answered from the checkpoint
  double wall_time_s = 0.0;
};

struct TunerSummary {
  StageSummary global, local;
  Eigen::VectorXd initial_x, best_x;  ///< in parameter units
  double initial_cost = 0.0, best_cost = 0.0;
  double best_violation = 0.0;  ///< max constraint value at the best point (≤ 0: feasible)
  int evaluations = 0;
  double wall_time_s = 0.0;
  TerminationReason termination = TerminationReason::kSkipped;
  [[nodiscard]] std::string BriefReport() const;
  [[nodiscard]] std::string FullReport(const std::vector<ParameterInfo>& parameters) const;
};

/// Normalised coordinates of the parameter space.
Eigen::VectorXd ToUnit(const std::vector<ParameterInfo>& parameters, const Eigen::VectorXd& x);
Eigen::VectorXd FromUnit(const std::vector<ParameterInfo>& parameters, const Eigen::VectorXd& u);

/// The algorithm names Tune() accepts.
std::vector<std::string> TunerAlgorithms();

/// What the search needs to know of a problem: the parameters with bounds, a start, and a function
/// returning the cost and the constraint values g ≤ 0 (`constraints` of them are used).
struct SearchProblem {
  std::vector<ParameterInfo> parameters;
  Eigen::VectorXd initial_x;
  std::function<Evaluation(const Eigen::VectorXd& x, int threads)> evaluate;
  std::vector<int> constraints;  ///< indices into Evaluation::constraints to impose where supported
};

/// Global stage, then local stage, from `problem.initial_x`.
TunerSummary Search(const SearchProblem& problem, const TunerOptions& options);

/// Search() over an Objective (its finite hard limits become constraints).
TunerSummary Tune(const Objective& objective, const TunerOptions& options);

}  // namespace quadtune
