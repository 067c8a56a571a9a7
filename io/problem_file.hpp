// Problem YAML files (configs/problems/*.yaml): what `quadtune tune` (and `compare`) tunes, judged by
// what, searched how. Paths are relative to the problem file.
//   name: <letters, digits, . _ - in ASCII>   description?: <text>
//   airframe: A.yaml                          gains: G.yaml (the start; untuned fields keep its values)
//   controller?: pid|cascade|dclipid          (then the gains file must be for that family)
//   tune?: [parameter, …]                     (default: every tunable parameter of the family)
//   tie?: {follower: leader}                  (the follower takes the leader's value; not searched)
//   bounds?: {parameter: [lower, upper]}      (file units, as in gains files; overrides the search range)
//   scenarios: [{name: step|sine|waypoint|wind-hover, label?, weight? (1), duration_s?,
//                amplitude_m?: [x, y, z] (step, sine, waypoint), start_m?: [x, y, z],
//                angular_frequency_rad_s?: [x, y, z] (sine), arrival_radius_m? (waypoint),
//                seed? (waypoint, wind-hover: turbulence), sensors? (as below, this scenario's)}, …]
//   sensors?: {gyro_noise_rad_s, position_noise_m, velocity_noise_m_s (σ per physics step), latency_s,
//              gyro_cutoff_hz}   (what every scenario's controller sees; default ideal sensors)
//   spread?: {samples, distribution: uniform|normal, mass_fraction, inertia_fraction,
//             thrust_coefficient_fraction, motor_time_constant_fraction, motor_delay_fraction,
//             motor_from_identified_intervals: true|false, airframe_from_identified_intervals: true|false,
//             include_nominal: true|false, seed}
//   limits?: {max_overshoot_percent, max_saturated_fraction, min_gain_margin_db, min_phase_margin_deg,
//             max_peak_sensitivity_db, margin_loops: [rate|rate_roll|rate_pitch|rate_yaw|position|
//             position_x|position_y|position_z, …] (default when a margin limit is given: rate)}
//   simulation?: {physics_rate_hz, max_distance_m, max_body_rate_rad_s, max_tilt_deg}
//   validation?: {QUANTITY: {distribution: uniform|normal, min, max (uniform: the range; normal: the
//                truncation), mean, sigma (normal), from_identified: true|false}, …,
//                correlations?: {QUANTITY: {QUANTITY: rho}}}   (quadtune validate's dispersions;
//                QUANTITY from optimize/dispersions.hpp: mass_factor, cog_x_m, battery_sag, latency_s, …)
//   optimizer?: {threads, global: STAGE, local: STAGE}
//     STAGE = {enabled?: true|false, algorithm, local_algorithm, max_evaluations, max_time_s,
//              relative_x_tolerance, relative_f_tolerance, seed, population} (each optional; defaults
//              are TunerOptions'; the global stage spends its whole budget unless tolerances are given)
// Every other key is an error; every error is one InputError line "FILE:LINE: KEY: expected …, found …".
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cost/problem.hpp"
#include "optimize/dispersions.hpp"
#include "optimize/tuner.hpp"

namespace quadtune {

struct ProblemFile {
  Problem problem;
  TunerOptions options;  ///< as in the file (no callbacks); the command line may override budgets etc.
  std::string description;
  std::filesystem::path path;           ///< the problem file, as given
  std::filesystem::path airframe_path;  ///< resolved against the problem file's folder
  std::filesystem::path gains_path;
  /// firmware_gyro_cutoff_hz: the vehicle's gyro low-pass for problem.firmware (< 0: not given, the
  /// firmware's default; 0: off).
  double firmware_gyro_cutoff_hz = -1.0;
  /// Things worth saying that are not errors (an initial value outside its search bounds, gains made
  /// for another airframe), one line each.
  std::vector<std::string> notes;
  /// The validation: section: what `quadtune validate` disperses (none: the spread).
  std::optional<Dispersions> validation;
};

/// Reads and checks `path`, its airframe and its gains file, including Problem::Validate() and
/// TunerOptions::Validate() (their messages located at the key's line). Throws InputError.
ProblemFile ReadProblemFile(const std::filesystem::path& path);

/// A file whose one key is `validation:`, read as that section of a problem on `airframe` (validate
/// --dispersions). Throws InputError.
Dispersions ReadDispersionsFile(const std::filesystem::path& path, const Airframe& airframe);

/// configs/problems/dclipid_paper.yaml of the bundled configs: the default problem.
std::filesystem::path DefaultProblemPath();
/// `argument` as a path if it names a file; else, when it is a bare name ("cascade_paper"), the
/// bundled configs/problems/<name>.yaml if that exists; else `argument` unchanged.
std::filesystem::path ResolveProblemPath(std::string_view argument);

}  // namespace quadtune
