#include "optimize/validation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <boost/math/special_functions/beta.hpp>

#include "core/format.hpp"

namespace quadtune {
namespace {

// Why a run fails the problem's hard limits ("" when it does not).
std::string Failure(const RunCost& r, const HardLimits& limits) {
  if (r.diverged) return r.scenario + ": diverged";
  if (r.overshoot_percent > limits.max_overshoot_percent) {
    return r.scenario + Format(": overshoot %.3g %% > %.3g %%", r.overshoot_percent, limits.max_overshoot_percent);
  }
  if (r.saturated_fraction > limits.max_saturated_fraction) {
    return r.scenario + Format(": saturated %.3g %% of the time > %.3g %%", 100.0 * r.saturated_fraction,
                               100.0 * limits.max_saturated_fraction);
  }
  return "";
}

}  // namespace

void ValidationOptions::Validate() const {
  if (samples < 1 || samples > 10'000'000) throw std::invalid_argument("samples: expected 1..10000000");
  if (first_sample < 0) throw std::invalid_argument("first sample: expected 0 or more");
  if (!(widen > 0.0 && widen <= 20.0)) {
    throw std::invalid_argument("widen: expected a factor in (0, 20], found " + Format("%g", widen));
  }
  if (threads < 1 || threads > 256) throw std::invalid_argument("threads: expected 1..256");
  // Problem::Validate allows at most 1000 airframes in one spread: the cases are flown in batches.
  if (batch < 1 || batch > 1000) throw std::invalid_argument("batch: expected 1..1000");
}

std::vector<std::pair<std::string, double>> Named(const DispersedQuantities& q) {
  return {{"mass_factor", q.mass_factor},
          {"inertia_x_factor", q.inertia_x_factor},
          {"thrust_coefficient_factor", q.thrust_coefficient_factor},
          {"motor_time_constant_s", q.motor_time_constant_s},
          {"motor_delay_s", q.motor_delay_s}};
}

void ClopperPearson95(int failures, int n, double& lower, double& upper) {
  const double x = failures, alpha = 0.05;
  lower = failures == 0 ? 0.0 : boost::math::ibeta_inv(x, n - x + 1.0, alpha / 2.0);
  upper = failures == n ? 1.0 : boost::math::ibeta_inv(x + 1.0, n - x, 1.0 - alpha / 2.0);
}

ValidationResult SummarizeValidation(std::vector<ValidationCase> cases) {
  ValidationResult result;
  result.cases = std::move(cases);
  for (const ValidationCase& c : result.cases) result.failures += c.failed ? 1 : 0;
  const int n = static_cast<int>(result.cases.size());
  result.failure_probability = n > 0 ? static_cast<double>(result.failures) / n : 0.0;
  if (n > 0) ClopperPearson95(result.failures, n, result.lower_95, result.upper_95);
  return result;
}

ValidationResult ValidateGains(const Problem& problem, const ControllerParams& gains, const ValidationOptions& o) {
  o.Validate();
  const auto start = std::chrono::steady_clock::now();
  // The gains as they are: nothing searched, tied or bounded; no margin sweep per case.
  Problem p = problem;
  p.initial = gains;
  p.tuned_parameters.clear();
  p.ties.clear();
  p.bounds.clear();
  p.limits.margins = MarginLimits::None();
  p.limits.margin_loops.clear();
  Spread& s = p.spread;
  s.include_nominal = false;
  s.seed = o.seed;
  for (double* f : {&s.mass_fraction, &s.inertia_fraction, &s.thrust_coefficient_fraction,
                    &s.motor_time_constant_fraction, &s.motor_delay_fraction}) {
    *f = std::min(*f * o.widen, 0.95);  // Problem::Validate: fractions below 1
  }

  ValidationResult result;
  result.cases.reserve(static_cast<std::size_t>(o.samples));
  for (int done = 0; done < o.samples; done += o.batch) {
    s.first_sample = o.first_sample + done;
    s.samples = std::min(o.batch, o.samples - done);
    const Objective objective(p);
    const Evaluation e = objective.EvaluateDetailed(objective.InitialVector(), o.threads);
    const std::vector<Airframe> airframes = SpreadAirframes(p.airframe, s);
    const std::size_t first = result.cases.size();
    for (int k = 0; k < s.samples; ++k) {
      ValidationCase c;
      c.sample = s.first_sample + k;
      const Airframe& a = airframes[static_cast<std::size_t>(k)];
      c.quantities = {.mass_factor = a.mass_kg / p.airframe.mass_kg,
                      .inertia_x_factor = a.inertia_kg_m2.x() / p.airframe.inertia_kg_m2.x(),
                      .thrust_coefficient_factor =
                          a.thrust_coefficient_N_per_rad2_s2 / p.airframe.thrust_coefficient_N_per_rad2_s2,
                      .motor_time_constant_s = a.motor.time_constant_s,
                      .motor_delay_s = a.motor.delay_s};
      result.cases.push_back(std::move(c));
    }
    for (const RunCost& r : e.runs) {  // in run order: scenario-major, so each case gets its runs in order
      ValidationCase& c = result.cases[first + static_cast<std::size_t>(r.spread_index)];
      c.runs.push_back(r);
      c.cost += r.cost;
      if (!c.failed) {
        c.why = Failure(r, p.limits);
        c.failed = !c.why.empty();
      }
    }
  }
  result = SummarizeValidation(std::move(result.cases));
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace quadtune
