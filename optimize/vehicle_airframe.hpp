// The simulator's airframe (core/airframe.hpp) from an identified vehicle (vehicle_identification.hpp): the
// log determines accelerations per Ω², not kilograms and metres, so a mass and an arm length are inputs, and
// every number that comes from an assumption says so.
//
//   VehicleAirframeOptions o;  o.mass_kg = 0.42;  o.arm_length_m = 0.11;   // or leave them: normalised form
//   VehicleAirframe a = AirframeFromVehicle(summary, o);                     // a.airframe, a.sources, a.notes
//
// With G1 the per-rotor effectiveness and a = c_T/m the (shared) specific thrust (FLU axes, docs/model.md
// §1.4–§1.5: G1 = (y_i c_T/J_x, −x_i c_T/J_y, −s_i c_Q/J_z), G2 = −s_i J_r/J_z):
//   c_T = m a;
//   J_x = c_T d_y / mean_i |G1_roll,i|,  J_y = c_T d_x / mean_i |G1_pitch,i|  (d_x, d_y the hubs' mean |x|, |y|:
//        given; or from the arm length L = √(d_x² + d_y²) and the aspect d_x/d_y = (J_y/J_x) mean|G1_pitch| /
//        mean|G1_roll| where the tumbling determines J_y/J_x; else a square X, d_x = d_y = L/√2);
//   y_i = G1_roll,i J_x / c_T,  x_i = −G1_pitch,i J_y / c_T  (so the airframe reproduces each rotor's G1 exactly;
//        mean |y_i| = d_y, mean |x_i| = d_x);
//   J_z = J_x (J_z/J_x) from the gyroscopic term where the log determines it, else J_x + J_y (a flat plate);
//   c_Q = J_z mean_i |G1_yaw,i|,  J_r = J_z mean_i |G2_i|,  spins from the signs of the yaw effectiveness.
// What the rate loops and the hover see (G1, G2, c_T/m, the motors) is then what the log says, for any mass and
// arm length; those two only scale kilograms, newtons and metres.
//
// Intervals (the *_ci95 keys a tuning spread can draw from), by the delta method with the estimates taken as
// independent: c_T from c_T/m's (mass exact); J_x, J_y from those of c_T/m, the mean |G1| and the aspect;
// J_z from J_x's and J_z/J_x's; c_Q from J_z's and the mean |G1_yaw|'s. A spread draws them independently,
// so its rate-loop gains c_T d/J vary more than the log says (a conservative spread).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/airframe.hpp"
#include "optimize/vehicle_identification.hpp"

namespace quadtune {

struct VehicleAirframeOptions {
  std::string name = "identified";
  std::optional<double> mass_kg;       ///< none: normalised form (1 kg, stated)
  std::optional<double> arm_length_m;  ///< centre to rotor hub of a square X; none: 0.1 m (stated)
  /// The hubs' mean |x| and |y| [m] for a frame that is not square (wins over arm_length_m).
  std::optional<Eigen::Vector2d> rotor_offset_m;
  std::optional<MotorModel> motor;     ///< from the motor identification; none: an ideal motor (stated)
  /// The fastest rotor speed the whole log shows [rad/s] (0: unknown): raises the motor's speed_max_rad_s
  /// where the motor fit's window saw less.
  double observed_speed_max_rad_s = 0.0;
  double gravity_m_s2 = 9.80665;
};

struct VehicleAirframe {
  Airframe airframe;
  std::array<std::string, 4> rotor_names{};               ///< "rear-right" etc. from the position's quadrant
  std::vector<std::pair<std::string, std::string>> sources;  ///< key → how the number was obtained
  std::vector<std::string> notes;                           ///< assumptions and what was left out, one line each
  bool normalised = false;                                  ///< no mass given
};

/// Throws std::invalid_argument (one line) when the summary does not determine what an airframe needs: the
/// specific thrust and every rotor's roll and pitch effectiveness.
VehicleAirframe AirframeFromVehicle(const VehicleIdentificationSummary& summary, const VehicleAirframeOptions& options);

}  // namespace quadtune
