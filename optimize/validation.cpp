#include "optimize/validation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <boost/math/special_functions/beta.hpp>

#include "core/format.hpp"
#include "core/parallel.hpp"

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
  if (margins && (!margin_limits.Any() || margin_loops.empty())) {
    throw std::invalid_argument("margins: expected margin limits and at least one loop to check them on");
  }
}

std::vector<double> FailureRateByTenth(const ValidationResult& r, std::size_t quantity, std::vector<double>& edges) {
  std::vector<std::pair<double, bool>> drawn;
  for (const ValidationCase& c : r.cases) drawn.emplace_back(c.quantities[quantity], c.failed);
  std::stable_sort(drawn.begin(), drawn.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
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

void ClopperPearson95(int failures, int n, double& lower, double& upper) {
  const double x = failures, alpha = 0.05;
  lower = failures == 0 ? 0.0 : boost::math::ibeta_inv(x, n - x + 1.0, alpha / 2.0);
  upper = failures == n ? 1.0 : boost::math::ibeta_inv(x + 1.0, n - x, 1.0 - alpha / 2.0);
}

ValidationResult SummarizeValidation(std::vector<std::string> quantity_names, std::vector<ValidationCase> cases) {
  ValidationResult result;
  result.quantity_names = std::move(quantity_names);
  result.cases = std::move(cases);
  for (const ValidationCase& c : result.cases) result.failures += c.failed ? 1 : 0;
  const int n = static_cast<int>(result.cases.size());
  result.failure_probability = n > 0 ? static_cast<double>(result.failures) / n : 0.0;
  if (n > 0) ClopperPearson95(result.failures, n, result.lower_95, result.upper_95);
  return result;
}

namespace {

// The problem flown for validation: the gains as they are (nothing searched, tied or bounded), no
// margin estimate inside the objective (ValidateGains measures each case's margins itself when asked).
Problem ProblemOfGains(const Problem& problem, const ControllerParams& gains) {
  Problem p = problem;
  p.initial = gains;
  p.tuned_parameters.clear();
  p.ties.clear();
  p.bounds.clear();
  p.limits.margins = MarginLimits::None();
  p.limits.margin_loops.clear();
  p.spread.include_nominal = false;
  return p;
}

// The quantities of a spread's case, as factors of the nominal or values (the spread's own draws).
const std::vector<std::string> kSpreadQuantities = {"mass_factor", "inertia_x_factor", "thrust_coefficient_factor",
                                                    "motor_time_constant_s", "motor_delay_s"};
std::vector<double> SpreadQuantities(const Airframe& a, const Airframe& nominal) {
  return {a.mass_kg / nominal.mass_kg, a.inertia_kg_m2.x() / nominal.inertia_kg_m2.x(),
          a.thrust_coefficient_N_per_rad2_s2 / nominal.thrust_coefficient_N_per_rad2_s2, a.motor.time_constant_s,
          a.motor.delay_s};
}

// Why a case's margins break the limits ("" when they do not).
std::string MarginFailure(const LoopMargins& m, const MarginLimits& limits) {
  const std::vector<MarginViolation> broken = CheckMarginLimits(m, limits);
  return broken.empty() ? "" : "margins " + broken.front().message;
}

}  // namespace

ValidationResult ValidateGains(const Problem& problem, const ControllerParams& gains, const ValidationOptions& o) {
  o.Validate();
  const auto start = std::chrono::steady_clock::now();
  Problem p = ProblemOfGains(problem, gains);
  Spread& s = p.spread;
  s.seed = o.seed;
  std::optional<Dispersions> dispersions;
  if (o.dispersions) {
    o.dispersions->Validate(p.airframe);
    dispersions = o.dispersions->Resolved(p.airframe, o.widen);
  } else {
    for (double* f : {&s.mass_fraction, &s.inertia_fraction, &s.thrust_coefficient_fraction,
                      &s.motor_time_constant_fraction, &s.motor_delay_fraction}) {
      *f = std::min(*f * o.widen, 0.95);  // Problem::Validate: fractions below 1
    }
  }
  const MarginOptions margin_options = CoarseMarginOptions(gains, p.simulation.physics_rate_hz);

  ValidationResult result;
  if (dispersions) {
    for (const DispersedQuantity& q : dispersions->quantities) {
      result.quantity_names.emplace_back(DispersibleQuantities()[static_cast<std::size_t>(q.kind)].key);
    }
  } else {
    result.quantity_names = kSpreadQuantities;
  }
  result.cases.reserve(static_cast<std::size_t>(o.samples));
  for (int done = 0; done < o.samples; done += o.batch) {
    const int first_sample = o.first_sample + done, count = std::min(o.batch, o.samples - done);
    const std::size_t first = result.cases.size();
    if (dispersions) {
      s.given.clear();
      for (int k = 0; k < count; ++k) {
        ValidationCase c;
        c.sample = first_sample + k;
        c.quantities = DrawCase(*dispersions, o.seed, c.sample);
        s.given.push_back(MakeCase(*dispersions, c.quantities, p.airframe, o.seed, c.sample));
        result.cases.push_back(std::move(c));
      }
    } else {
      s.first_sample = first_sample;
      s.samples = count;
      for (const Airframe& a : SpreadAirframes(p.airframe, s)) {
        ValidationCase c;
        c.sample = first_sample + static_cast<int>(result.cases.size() - first);
        c.quantities = SpreadQuantities(a, p.airframe);
        result.cases.push_back(std::move(c));
      }
    }
    const Objective objective(p);
    const Evaluation e = objective.EvaluateDetailed(objective.InitialVector(), o.threads);
    for (const RunCost& r : e.runs) {  // in run order: scenario-major, so each case gets its runs in order
      ValidationCase& c = result.cases[first + static_cast<std::size_t>(r.spread_index)];
      c.runs.push_back(r);
      c.cost += r.cost;
      if (!c.failed) {
        c.why = Failure(r, p.limits);
        c.failed = !c.why.empty();
      }
    }
    if (o.margins) {  // each loop of each case on its own: the coarse sweep of tune's estimate
      const std::vector<Airframe> plants = SpreadAirframes(p.airframe, s);
      const std::size_t loops = o.margin_loops.size();
      std::vector<LoopMargins> measured(static_cast<std::size_t>(count) * loops);
      ForEachInParallel(measured.size(), o.threads, [&](std::size_t i) {
        MarginOptions options = margin_options;
        options.plant_airframe = &plants[i / loops];
        try {
          measured[i] = MeasureLoopMargins(p.airframe, gains, o.margin_loops[i % loops], options);
        } catch (const std::exception& error) {
          measured[i].loop = LoopName(o.margin_loops[i % loops]);
          measured[i].note = std::string("measurement failed: ") + error.what();
        }
      });
      for (std::size_t i = 0; i < measured.size(); ++i) {
        ValidationCase& c = result.cases[first + i / loops];
        const LoopMargins& m = measured[i];
        c.margins.push_back({.loop = o.margin_loops[i % loops],
                             .valid = m.valid,
                             .gain_margin_db = m.gain_margin_db,
                             .phase_margin_deg = m.phase_margin_deg,
                             .peak_sensitivity_db = m.peak_sensitivity_db});
        if (!c.failed) {
          c.why = MarginFailure(m, o.margin_limits);
          c.failed = !c.why.empty();
        }
      }
    }
  }
  result = SummarizeValidation(std::move(result.quantity_names), std::move(result.cases));
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace quadtune
