#include "cost/problem.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/format.hpp"
#include "core/random.hpp"

namespace quadtune {
namespace {

std::vector<ParameterInfo> SpaceOf(const ControllerParams& params) {
  return std::visit([](const auto& p) { return ParameterSpace(p); }, params);
}

}  // namespace

const char* FirmwareKey(Firmware firmware) {
  switch (firmware) {
    case Firmware::kPx4: return "px4";
    case Firmware::kArduPilot: return "ardupilot";
    case Firmware::kBetaflight: return "betaflight";
    case Firmware::kNone: break;
  }
  return "none";
}

bool ParseFirmware(const std::string& key, Firmware& firmware) {
  for (const Firmware f : {Firmware::kNone, Firmware::kPx4, Firmware::kArduPilot, Firmware::kBetaflight}) {
    if (key == FirmwareKey(f)) {
      firmware = f;
      return true;
    }
  }
  return false;
}

void Problem::Validate() const {
  airframe.Validate();
  if (scenarios.empty()) throw std::invalid_argument("scenarios: expected at least one scenario");
  for (const ScenarioTerm& term : scenarios) {
    term.scenario.Validate();
    try {  // the sensors against the physics rate, here: inside a run it would rank as a crash
      term.scenario.environment.sensors.Validate(simulation.physics_rate_hz);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("scenarios." + term.scenario.name + "." + e.what());
    }
    // The controller sees the state a whole number of physics steps ago: a latency between steps would be
    // rounded without a word (0.4 ms at 1 kHz to none).
    const double latency_steps = term.scenario.environment.sensors.latency_s * simulation.physics_rate_hz;
    if (std::abs(latency_steps - std::round(latency_steps)) > 1e-6) {
      throw std::invalid_argument("scenarios." + term.scenario.name + ".sensors.latency_s: expected a whole number of " +
                                  Format("physics steps (%g ms at %g Hz), found %g ms", 1e3 / simulation.physics_rate_hz,
                                         simulation.physics_rate_hz, 1e3 * term.scenario.environment.sensors.latency_s));
    }
    if (!(term.weight >= 0.0 && term.weight <= kMaxScenarioWeight)) {
      throw std::invalid_argument("scenarios." + term.scenario.name + ".weight: expected a weight from 0 to " +
                                  Format("%g", kMaxScenarioWeight) +
                                  " (only ratios matter; far larger ones overflow the cost), found " +
                                  Format("%g", term.weight));
    }
  }
  if (std::none_of(scenarios.begin(), scenarios.end(), [](const ScenarioTerm& term) { return term.weight > 0.0; })) {
    throw std::invalid_argument(
        "scenarios: expected a scenario with a weight above 0 (all weights 0 make every cost 0), found all 0");
  }
  const std::vector<ParameterInfo> space = SpaceOf(initial);
  auto known = [&](const std::string& parameter) {
    return std::any_of(space.begin(), space.end(), [&](const ParameterInfo& p) { return p.name == parameter; });
  };
  for (const std::string& parameter : tuned_parameters) {
    if (!known(parameter)) {
      throw std::invalid_argument("tune: unknown parameter '" + parameter + "' for controller " + FamilyName(initial));
    }
  }
  for (const auto& [follower, leader] : ties) {
    if (!known(follower)) throw std::invalid_argument("tie: unknown parameter '" + follower + "'");
    if (!known(leader)) throw std::invalid_argument("tie." + follower + ": unknown parameter '" + leader + "'");
    if (std::find(tuned_parameters.begin(), tuned_parameters.end(), follower) != tuned_parameters.end()) {
      throw std::invalid_argument("tie." + follower + ": a tied parameter follows '" + leader +
                                  "' and cannot also be in tune");
    }
  }
  for (const auto& [parameter, range] : bounds) {
    if (!known(parameter)) throw std::invalid_argument("bounds: unknown parameter '" + parameter + "'");
    if (!(range.first <= range.second)) {
      throw std::invalid_argument("bounds." + parameter + ": expected lower <= upper, found [" +
                                  std::to_string(range.first) + ", " + std::to_string(range.second) + "]");
    }
  }
  const Spread& s = spread;
  if (s.samples < 0 || s.samples > 1000) throw std::invalid_argument("spread.samples: expected 0..1000");
  if (s.given.size() > 1000) throw std::invalid_argument("spread: expected at most 1000 given cases");
  for (const GivenCase& g : s.given) {
    g.airframe.Validate();
    const CaseWorld& w = g.world;
    if (!(w.extra_gyro_noise_rad_s >= 0.0 && w.extra_gyro_noise_rad_s <= 100.0) ||
        !(w.extra_latency_s >= 0.0 && w.extra_latency_s <= 1.0) || !(w.wind_factor >= 0.0 && w.wind_factor <= 100.0)) {
      throw std::invalid_argument("spread: a given case's world is out of range (gyro noise 0..100 rad/s, latency 0..1 s, "
                                  "wind factor 0..100)");
    }
  }
  if (s.first_sample < 0) throw std::invalid_argument("spread.first_sample: expected 0 or more");
  for (double f : {s.mass_fraction, s.inertia_fraction, s.thrust_coefficient_fraction,
                   s.motor_time_constant_fraction, s.motor_delay_fraction}) {
    if (!(f >= 0.0 && f < 1.0)) throw std::invalid_argument("spread: expected fractions in [0, 1)");
  }
  if (s.motor_from_identified_intervals &&
      !(airframe.motor.time_constant_ci95_s || airframe.motor.delay_ci95_s)) {
    throw std::invalid_argument(
        "spread.motor_from_identified_intervals: the airframe has no motor *_ci95 intervals (run quadtune identify)");
  }
  if (s.airframe_from_identified_intervals &&
      !(airframe.inertia_ci95_kg_m2 || airframe.thrust_coefficient_ci95_N_per_rad2_s2 ||
        airframe.torque_coefficient_ci95_Nm_per_rad2_s2)) {
    throw std::invalid_argument(
        "spread.airframe_from_identified_intervals: the airframe has no inertia/thrust/torque *_ci95 intervals "
        "(run quadtune identify --vehicle)");
  }
  if (!(limits.max_overshoot_percent >= 0.0) || !(limits.max_saturated_fraction >= 0.0)) {
    throw std::invalid_argument("limits: expected non-negative limits");
  }
  const MarginLimits& m = limits.margins;
  const struct {
    const char* key;
    double value, off, lower, upper;
    const char* unit;
  } margin_limits[] = {{"min_gain_margin_db", m.min_gain_margin_db, -kNoMargin, 0.0, 1e3, "dB"},
                       {"min_phase_margin_deg", m.min_phase_margin_deg, -kNoMargin, 0.0, 180.0, "deg"},
                       {"max_peak_sensitivity_db", m.max_peak_sensitivity_db, kNoMargin, 0.0, 1e3, "dB"},
                       {"max_lower_gain_margin_db", m.max_lower_gain_margin_db, kNoMargin, -1e3, 0.0, "dB"}};
  for (const auto& l : margin_limits) {
    if (l.value != l.off && !(l.value >= l.lower && l.value <= l.upper)) {
      throw std::invalid_argument(std::string("limits.") + l.key + ": expected a value in [" + std::to_string(l.lower) +
                                  ", " + std::to_string(l.upper) + "] " + l.unit + ", found " + std::to_string(l.value));
    }
  }
  if (limits.HasMarginLimits() && limits.margin_loops.empty()) {
    throw std::invalid_argument("limits.margin_loops: expected at least one loop for the margin limits");
  }
  for (std::size_t i = 0; i < limits.margin_loops.size(); ++i) {
    const LoopId& loop = limits.margin_loops[i];
    if (loop.axis < 0 || loop.axis > 2) {
      throw std::invalid_argument("limits.margin_loops: expected axes 0, 1 or 2, found " + std::to_string(loop.axis));
    }
    if (std::find(limits.margin_loops.begin(), limits.margin_loops.begin() + static_cast<long>(i), loop) !=
        limits.margin_loops.begin() + static_cast<long>(i)) {
      throw std::invalid_argument("limits.margin_loops: expected each loop once, found " + LoopKey(loop) + " again");
    }
  }
}

Scenario ScenarioInWorld(const Scenario& scenario, const CaseWorld& world) {
  Scenario s = scenario;
  SensorParams& sensors = s.environment.sensors;
  sensors.gyro_noise_rad_s = std::hypot(sensors.gyro_noise_rad_s, world.extra_gyro_noise_rad_s);
  sensors.latency_s += world.extra_latency_s;
  WindParams& wind = s.environment.wind;
  for (WindSegment& segment : wind.mean) segment.velocity_W_m_s *= world.wind_factor;
  for (Gust& gust : wind.gusts) gust.amplitude_W_m_s *= world.wind_factor;
  if (world.environment_seed) s.environment.seed = *world.environment_seed;
  return s;
}

std::vector<Airframe> SpreadAirframes(const Airframe& nominal, const Spread& spread) {
  std::vector<Airframe> airframes;
  if (!spread.given.empty()) {
    if (spread.include_nominal) airframes.push_back(nominal);
    for (const GivenCase& g : spread.given) airframes.push_back(g.airframe);
    return airframes;
  }
  if (spread.include_nominal || spread.samples == 0) airframes.push_back(nominal);
  for (int k = 0; k < spread.samples; ++k) {
    Random random(Random::Derive(spread.seed, static_cast<std::uint64_t>(spread.first_sample + k)));
    const bool normal = spread.distribution == Spread::Distribution::kNormal;
    auto factor = [&](double fraction) {
      const double delta = normal ? fraction * random.Normal() : random.Uniform(-fraction, fraction);
      return std::max(1.0 + delta, 0.05);  // a normal tail must not make a mass negative
    };
    auto from_interval = [&](const Interval& ci, double value) {
      const double centre = 0.5 * (ci.lo + ci.hi), half = 0.5 * (ci.hi - ci.lo);
      const double drawn = normal ? centre + half / 1.96 * random.Normal() : random.Uniform(ci.lo, ci.hi);
      return drawn > 0.0 ? drawn : value;
    };
    Airframe a = nominal;
    a.mass_kg *= factor(spread.mass_fraction);
    a.inertia_kg_m2 *= factor(spread.inertia_fraction);
    a.thrust_coefficient_N_per_rad2_s2 *= factor(spread.thrust_coefficient_fraction);
    if (spread.motor_from_identified_intervals && nominal.motor.time_constant_ci95_s) {
      a.motor.time_constant_s = from_interval(*nominal.motor.time_constant_ci95_s, a.motor.time_constant_s);
    } else {
      a.motor.time_constant_s *= factor(spread.motor_time_constant_fraction);
    }
    if (spread.motor_from_identified_intervals && nominal.motor.delay_ci95_s) {
      a.motor.delay_s = std::max(0.0, from_interval(*nominal.motor.delay_ci95_s, a.motor.delay_s));
    } else {
      a.motor.delay_s *= factor(spread.motor_delay_fraction);
    }
    // Last, so that the draws above are those of a spread without the body intervals.
    if (spread.airframe_from_identified_intervals) {
      if (nominal.inertia_ci95_kg_m2) {
        for (int i = 0; i < 3; ++i) {
          a.inertia_kg_m2[i] =
              from_interval((*nominal.inertia_ci95_kg_m2)[static_cast<std::size_t>(i)], a.inertia_kg_m2[i]);
        }
        // Drawn independently, J_z can leave the rigid body's range |J_x - J_y| <= J_z <= J_x + J_y.
        Eigen::Vector3d& J = a.inertia_kg_m2;
        J.z() = std::clamp(J.z(), std::abs(J.x() - J.y()), J.x() + J.y());
      }
      if (nominal.thrust_coefficient_ci95_N_per_rad2_s2) {
        a.thrust_coefficient_N_per_rad2_s2 =
            from_interval(*nominal.thrust_coefficient_ci95_N_per_rad2_s2, a.thrust_coefficient_N_per_rad2_s2);
      }
      if (nominal.torque_coefficient_ci95_Nm_per_rad2_s2) {
        a.torque_coefficient_Nm_per_rad2_s2 =
            from_interval(*nominal.torque_coefficient_ci95_Nm_per_rad2_s2, a.torque_coefficient_Nm_per_rad2_s2);
      }
    }
    airframes.push_back(a);
  }
  return airframes;
}

}  // namespace quadtune
