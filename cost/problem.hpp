// A tuning problem: which airframe, which controller and parameters, judged by which scenarios with
// which weights, over which perturbed airframes, under which hard limits (docs/architecture.md "Data flow").
// Built by the front end from configs/problems/*.yaml; immutable while an Objective uses it.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/airframe.hpp"
#include "analysis/margins.hpp"
#include "cost/run.hpp"
#include "cost/scenario.hpp"

namespace quadtune {

struct ScenarioTerm {
  Scenario scenario;
  double weight = 1.0;  ///< 0..kMaxScenarioWeight
};
/// Only the ratios of the weights matter; far larger ones would overflow the cost (a crash costs up to
/// 2·kDivergencePenalty per run before weighting, cost/objective.hpp). Problem::Validate also refuses all 0.
inline constexpr double kMaxScenarioWeight = 1e6;

/// What a dispersed case changes in the world of every scenario it flies (quadtune validate's
/// dispersions, optimize/dispersions.hpp): extra gyro noise (added in quadrature to the scenario's σ),
/// extra sensor latency (added to the scenario's, then rounded to whole physics steps as every latency
/// is), a factor on the scenario's mean wind and gusts (turbulence follows the mean wind), and the
/// seed of its turbulence and sensor noise (none: the scenario's own), so that cases differ in those too.
struct CaseWorld {
  double extra_gyro_noise_rad_s = 0.0;
  double extra_latency_s = 0.0;
  double wind_factor = 1.0;
  std::optional<std::uint64_t> environment_seed{};
  [[nodiscard]] bool IsNominal() const {
    return extra_gyro_noise_rad_s == 0.0 && extra_latency_s == 0.0 && wind_factor == 1.0 && !environment_seed;
  }
};

/// One dispersed case given whole rather than drawn by the spread: the airframe flown and its world.
struct GivenCase {
  Airframe airframe;
  CaseWorld world;
};

/// The scenario as case `world` changes it.
Scenario ScenarioInWorld(const Scenario& scenario, const CaseWorld& world);

/// Robustness spread: the plant of every scenario is also flown with `samples` perturbed airframes
/// (the controller keeps the nominal model). Each quantity is scaled by (1 + δ), δ uniform in
/// [−f, +f] or normal with σ = f. T_m and τ may instead be drawn from the airframe's identified 95 %
/// intervals (uniform inside, or normal with σ = half-width/1.96), and so may Jx, Jy, Jz, c_T and c_Q
/// (c_Q is spread only that way); a quantity without an interval keeps its fraction. The body draws
/// come after all the others, so turning them on leaves every other quantity's draw as it was.
struct Spread {
  enum class Distribution { kUniform, kNormal };
  int samples = 0;  ///< 0: nominal airframe only
  Distribution distribution = Distribution::kUniform;
  double mass_fraction = 0.0;
  double inertia_fraction = 0.0;
  double thrust_coefficient_fraction = 0.0;
  double motor_time_constant_fraction = 0.0;
  double motor_delay_fraction = 0.0;
  bool motor_from_identified_intervals = false;
  bool airframe_from_identified_intervals = false;  ///< inertia, c_T, c_Q from the airframe's *_ci95
  std::uint64_t seed = 1;
  bool include_nominal = true;  ///< fly the nominal airframe too
  /// Index of the first perturbed airframe: sample k draws from its own stream (seed, k), so samples
  /// first_sample .. first_sample + samples − 1 are the same whatever the batch they are drawn in.
  int first_sample = 0;
  /// When not empty, the perturbed airframes are these (after the nominal one if included), each with
  /// its world; samples, distribution, fractions and seed are then not used.
  std::vector<GivenCase> given{};
};

/// Limits a tuning must respect; violated limits add a penalty (and are reported as constraints).
struct HardLimits {
  double max_overshoot_percent = std::numeric_limits<double>::infinity();
  double max_saturated_fraction = 1.0;
  /// Loop-margin limits (GM ≥, PM ≥, Ms ≤; ±∞ = off), on the nominal airframe at hover, for each of
  /// `margin_loops`. The objective checks them on a coarse sweep (CoarseMarginOptions) made stricter
  /// by `margin_guard`; `quadtune tune` re-checks the result with the full sweep.
  MarginLimits margins = MarginLimits::None();
  std::vector<LoopId> margin_loops;
  /// How much stricter the coarse estimate must be than the limits: a few times the largest
  /// disagreement with the full sweep measured (CoarseMarginOptions).
  MarginLimits margin_guard{.min_gain_margin_db = 0.5,
                            .min_phase_margin_deg = 1.5,
                            .max_peak_sensitivity_db = 0.5,
                            .max_lower_gain_margin_db = 0.5};
  [[nodiscard]] bool HasMarginLimits() const { return margins.Any(); }
};

/// The firmware tuned gains are for (docs/firmware.md). kNone: the simulator's own gains, no firmware's
/// ranges; otherwise firmware/search_space.hpp makes the search keep to what that firmware can hold.
enum class Firmware { kNone, kPx4, kArduPilot, kBetaflight };
/// "none", "px4", "ardupilot", "betaflight" (as problem files and --firmware spell them).
const char* FirmwareKey(Firmware firmware);
/// The firmware a key names; false if it names none of them.
bool ParseFirmware(const std::string& key, Firmware& firmware);
inline constexpr const char* kFirmwareKeys = "px4, ardupilot, betaflight or none";

struct Problem {
  std::string name = "unnamed";
  Firmware firmware = Firmware::kNone;  ///< what the gains are for (firmware/search_space.hpp applies it)
  Airframe airframe;
  ControllerParams initial;                   ///< the starting gains (and the values of untuned fields)
  std::vector<std::string> tuned_parameters;  ///< names from the parameter space; empty = all tunable
  /// Tied parameters: (follower, leader) — the follower takes the leader's value (e.g. y gains = x gains
  /// on a symmetric airframe). Followers are not searched.
  std::vector<std::pair<std::string, std::string>> ties;
  /// Overrides of the parameter space's search bounds: name → (lower, upper).
  std::vector<std::pair<std::string, std::pair<double, double>>> bounds;
  std::vector<ScenarioTerm> scenarios;
  Spread spread;
  HardLimits limits;
  SimulationOptions simulation;  ///< physics rate and divergence limits (durations come from scenarios)

  /// Throws std::invalid_argument naming the field: unknown parameter, lower > upper, weight < 0, …
  void Validate() const;
};

/// The perturbed airframes of a spread (deterministic for the seed, or the given ones), nominal first if
/// included.
std::vector<Airframe> SpreadAirframes(const Airframe& nominal, const Spread& spread);

}  // namespace quadtune
