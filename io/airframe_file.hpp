// Airframe YAML files (configs/airframes/*.yaml): load with full checking, save in the same schema.
//   name (letters, digits, . _ - in ASCII), description?, mass_kg, gravity_m_s2, inertia_kg_m2: {x, y, z},
//   inertia_ci95_kg_m2?: {x: [lo, hi], y: [lo, hi], z: [lo, hi]} (all three when given),
//   thrust_coefficient_N_per_rad2_s2, thrust_coefficient_ci95_N_per_rad2_s2?: [lo, hi],
//   torque_coefficient_Nm_per_rad2_s2, torque_coefficient_ci95_Nm_per_rad2_s2?: [lo, hi], rotor_inertia_kg_m2,
//   rotors: 4 × {name?, position_m: [x, y, z] (FLU body axes), spin: cw|ccw (seen from above)},
//   motor: {time_constant_s, time_constant_fall_s?, delay_s, speed_min_rad_s, speed_max_rad_s,
//           throttle_slope_rad_s?, throttle_offset_rad_s?, time_constant_ci95_s?: [lo, hi],
//           delay_ci95_s?: [lo, hi]},
//   aero?: {linear_drag_xy_1_s?, linear_drag_z_1_s?, quadratic_drag_N_per_m2_s2?, centre_offset_m?}
//          (each 0 when left out; no aero map = no drag),
//   sources?: {key: text}
// The *_ci95 keys are identified 95 % intervals (`quadtune identify`; the body ones with 0 < lo <= hi).
// Every other key is an error; every error is an InputError "FILE:LINE: KEY: expected …, found …".
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/airframe.hpp"

namespace quadtune {

/// An airframe with the file's text that the model does not need.
struct AirframeFile {
  Airframe airframe;
  std::string description;
  std::array<std::string, 4> rotor_names{};
  std::vector<std::pair<std::string, std::string>> sources;  ///< key → where the number comes from
};

/// Reads and checks `path` (including Airframe::Validate()). Throws InputError.
AirframeFile ReadAirframeFile(const std::filesystem::path& path);
Airframe LoadAirframe(const std::filesystem::path& path);

/// The YAML text Save writes.
std::string AirframeYaml(const AirframeFile& file);
/// Writes atomically; an existing `path` is replaced only with `overwrite`. Throws InputError.
void SaveAirframe(const std::filesystem::path& path, const AirframeFile& file, bool overwrite = false);
void SaveAirframe(const std::filesystem::path& path, const Airframe& airframe, bool overwrite = false);

}  // namespace quadtune
