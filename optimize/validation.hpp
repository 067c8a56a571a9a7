// Monte-Carlo validation of one gain set (`quadtune validate`): N dispersed airframes drawn from a
// problem's spread (its distribution and fractions, or its identified intervals), each flying every
// scenario of the problem; a case fails when a run diverges or breaks a hard limit of the problem. The
// failure probability comes with its exact (Clopper–Pearson) 95 % interval. Sample k is drawn from its
// own random stream (seed, k), so it is the same case for any N, any batch and any thread count.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/airframe.hpp"
#include "cost/objective.hpp"
#include "cost/problem.hpp"

namespace quadtune {

struct ValidationOptions {
  int samples = 1000;
  int first_sample = 0;       ///< cases first_sample .. first_sample + samples − 1
  std::uint64_t seed = 1000;  ///< not the problem's: its spread's airframes are what tune saw
  double widen = 1.0;         ///< every spread fraction × this (intervals stay as identified)
  int threads = 1;
  int batch = 1000;  ///< cases flown per spread (at most 1000, Problem::Validate); the result does not depend on it
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

/// The dispersed quantities of one case, as factors of the nominal (1 = nominal) or values.
struct DispersedQuantities {
  double mass_factor = 1.0, inertia_x_factor = 1.0, thrust_coefficient_factor = 1.0;
  double motor_time_constant_s = 0.0, motor_delay_s = 0.0;
};
/// Names and values in a fixed order, for tables and the drivers of failures.
std::vector<std::pair<std::string, double>> Named(const DispersedQuantities& q);

struct ValidationCase {
  int sample = 0;
  DispersedQuantities quantities;
  std::vector<RunCost> runs;  ///< one per scenario, in the problem's order
  double cost = 0.0;          ///< sum of the runs' weighted costs
  bool failed = false;
  std::string why;  ///< the first reason it failed ("step: diverged", "sine: overshoot 31 % > 20 %")
};

struct ValidationResult {
  std::vector<ValidationCase> cases;  ///< in sample order
  int failures = 0;
  double failure_probability = 0.0;  ///< failures / cases
  double lower_95 = 0.0, upper_95 = 1.0;  ///< Clopper–Pearson
  double wall_time_s = 0.0;
};

/// The exact two-sided 95 % interval of a binomial proportion with `failures` of `n` (Clopper–Pearson).
void ClopperPearson95(int failures, int n, double& lower, double& upper);

/// The result of `cases` (in sample order, however they were flown: one call of ValidateGains or blocks
/// flown apart and put back in order): the failures, their share and its interval; wall_time_s is 0.
[[nodiscard]] ValidationResult SummarizeValidation(std::vector<ValidationCase> cases);

/// Flies `gains` on the dispersed cases of `problem` (its scenarios, limits and spread; its margin limits
/// are not checked per case). Throws std::invalid_argument for bad options or gains the problem's
/// controller family cannot take.
ValidationResult ValidateGains(const Problem& problem, const ControllerParams& gains, const ValidationOptions& options);

}  // namespace quadtune
