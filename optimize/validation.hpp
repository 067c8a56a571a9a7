// Monte-Carlo validation of one gain set (`quadtune validate`, docs/validation.md): N dispersed cases,
// drawn from the problem's validation: dispersions (optimize/dispersions.hpp) or, without them, from its
// spread, each flying every scenario of the problem; a case fails when a run diverges or breaks a hard
// limit of the problem, or (when asked) when its loop margins break the margin limits. The failure
// probability comes with its exact (Clopper–Pearson) 95 % interval. Sample k is drawn from its own random
// stream (seed, k), so it is the same case for any N, any batch and any thread count.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <optional>

#include "analysis/margins.hpp"
#include "core/airframe.hpp"
#include "cost/objective.hpp"
#include "cost/problem.hpp"
#include "optimize/dispersions.hpp"

namespace quadtune {

struct ValidationOptions {
  int samples = 1000;
  int first_sample = 0;       ///< cases first_sample .. first_sample + samples − 1
  std::uint64_t seed = 1000;  ///< not the problem's: its spread's airframes are what tune saw
  double widen = 1.0;  ///< every spread fraction, or every dispersion's width, × this
  /// The cases' distributions; none: the problem's spread (as tune saw it, widened and with its own seed).
  std::optional<Dispersions> dispersions{};
  /// Measure each case's loop margins (the coarse sweep of tune's margin estimate) and fail the case
  /// when they break `margin_limits` on `margin_loops`.
  bool margins = false;
  MarginLimits margin_limits{};
  std::vector<LoopId> margin_loops{};
  int threads = 1;
  int batch = 1000;  ///< cases flown per spread (at most 1000, Problem::Validate); the result does not depend on it
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

/// The margins of one loop of one case (what the failure check and the tables use).
struct CaseMargin {
  LoopId loop{};
  bool valid = false;  ///< false: the loop diverged or did not respond periodically
  double gain_margin_db = kNoMargin, phase_margin_deg = kNoMargin, peak_sensitivity_db = 0.0;
};

struct ValidationCase {
  int sample = 0;
  std::vector<double> quantities;  ///< the drawn values, named by ValidationResult::quantity_names
  std::vector<RunCost> runs;  ///< one per scenario, in the problem's order
  std::vector<CaseMargin> margins;  ///< one per margin loop when margins were asked for
  double cost = 0.0;          ///< sum of the runs' weighted costs
  bool failed = false;
  std::string why;  ///< the first reason it failed ("step: diverged", "sine: overshoot 31 % > 20 %")
};

struct ValidationResult {
  /// What the values of ValidationCase::quantities are ("mass_factor", "motor_delay_s", …).
  std::vector<std::string> quantity_names;
  std::vector<ValidationCase> cases;  ///< in sample order
  int failures = 0;
  double failure_probability = 0.0;  ///< failures / cases
  double lower_95 = 0.0, upper_95 = 1.0;  ///< Clopper–Pearson
  double wall_time_s = 0.0;
};

/// The failure rate in each tenth of quantity `quantity`'s drawn values (equal counts, lowest first), to
/// show what drives the failures; `upper_edges` gets each tenth's largest value.
std::vector<double> FailureRateByTenth(const ValidationResult& result, std::size_t quantity,
                                       std::vector<double>& upper_edges);

/// The exact two-sided 95 % interval of a binomial proportion with `failures` of `n` (Clopper–Pearson).
void ClopperPearson95(int failures, int n, double& lower, double& upper);

/// The result of `cases` (in sample order, however they were flown: one call of ValidateGains or blocks
/// flown apart and put back in order) with their quantities' names: the failures, their share and its
/// interval; wall_time_s is 0.
[[nodiscard]] ValidationResult SummarizeValidation(std::vector<std::string> quantity_names,
                                                   std::vector<ValidationCase> cases);

/// Flies `gains` on the dispersed cases of `problem` (its scenarios and limits; its dispersions from the
/// options or its spread). Throws std::invalid_argument for bad options or gains the problem's controller
/// family cannot take.
ValidationResult ValidateGains(const Problem& problem, const ControllerParams& gains, const ValidationOptions& options);

}  // namespace quadtune
