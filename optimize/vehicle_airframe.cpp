#include "optimize/vehicle_airframe.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/format.hpp"

namespace quadtune {
namespace {

constexpr double kZ95 = 1.959963984540054;

/// A positive quantity and its relative standard error (0: none known).
struct Relative {
  double value = 0.0;
  double relative_se = 0.0;
  int distinct = 0;  ///< estimates it is the mean of
};

/// mean_i |p_i| over the parameters and its relative standard error (the estimates taken as independent).
/// Identical estimates (a shared parameter repeated per rotor) count once.
Relative MeanMagnitude(const std::vector<const VehicleParameter*>& parameters) {
  std::vector<const Estimate*> distinct;
  for (const VehicleParameter* p : parameters) {
    const bool repeated = std::any_of(distinct.begin(), distinct.end(), [&](const Estimate* e) {
      return e->value == p->estimate.value && e->standard_error == p->estimate.standard_error;
    });
    if (!repeated) distinct.push_back(&p->estimate);
  }
  double sum = 0.0, variance = 0.0;
  for (const Estimate* e : distinct) {
    sum += std::abs(e->value);
    variance += e->standard_error * e->standard_error;
  }
  const auto n = static_cast<double>(distinct.size());
  const double mean = sum / n;
  return {mean, std::sqrt(variance) / n / mean, static_cast<int>(distinct.size())};
}

/// value · (1 ± 1.96 r), kept positive.
Interval Interval95(double value, double relative_se) {
  return {.lo = value * std::max(1.0 - kZ95 * relative_se, 1e-3), .hi = value * (1.0 + kZ95 * relative_se)};
}

std::string IntervalText(double value, double relative_se, const char* unit) {
  const Interval ci = Interval95(value, relative_se);
  return Format("%.5g %s [%.5g, %.5g]", value, unit, ci.lo, ci.hi);
}

std::vector<const VehicleParameter*> Row(const std::array<VehicleParameter, 4>& row, const char* what) {
  std::vector<const VehicleParameter*> out;
  for (const VehicleParameter& p : row) {
    if (!p.determined) throw std::invalid_argument(std::string("the log does not determine ") + p.name + " (" + p.why_not + "); "
                                                   "an airframe needs every rotor's " + what);
    out.push_back(&p);
  }
  return out;
}

std::vector<const VehicleParameter*> Determined(const std::array<VehicleParameter, 4>& row) {
  std::vector<const VehicleParameter*> out;
  for (const VehicleParameter& p : row) {
    if (p.determined) out.push_back(&p);
  }
  return out;
}

const char* Quadrant(const Eigen::Vector3d& position_B_m) {
  if (position_B_m.x() >= 0.0) return position_B_m.y() >= 0.0 ? "front-left" : "front-right";
  return position_B_m.y() >= 0.0 ? "rear-left" : "rear-right";
}

/// The hubs' mean |x| and |y|, and their relative standard errors where they come from the log.
struct RotorOffsets {
  double x_m = 0.0, y_m = 0.0;
  double x_relative_se = 0.0, y_relative_se = 0.0;
};

RotorOffsets Offsets(const VehicleIdentificationSummary& s, const VehicleAirframeOptions& options, const Relative& roll,
                     const Relative& pitch, std::vector<std::pair<std::string, std::string>>& sources) {
  if (options.rotor_offset_m) {
    const Eigen::Vector2d& d = *options.rotor_offset_m;
    if (!(d.minCoeff() > 0.0 && d.allFinite())) {
      throw std::invalid_argument(Format("rotor offsets: expected positive |x|, |y| in m, found %g, %g", d.x(), d.y()));
    }
    sources.emplace_back("rotor_offsets", Format("given: mean |x| %.4g m, mean |y| %.4g m", d.x(), d.y()));
    return {.x_m = d.x(), .y_m = d.y()};
  }
  const double arm_m = options.arm_length_m.value_or(0.1);
  const std::string arm = options.arm_length_m ? Format("given arm length %.4g m", arm_m)
                                               : std::string("ASSUMED arm length 0.1 m (no --arm-length): positions and "
                                                             "inertias scale with it, the effectiveness does not");
  const VehicleParameter& ratio = s.inertia_ratio[0];  // J_y/J_x from the tumbling body
  if (ratio.determined && ratio.estimate.value > 0.0) {
    // J_y/J_x = (d_x/d_y)(mean|G1_roll|/mean|G1_pitch|): the aspect d_x/d_y the tumbling and the effectiveness give.
    const double rho = ratio.estimate.value * pitch.value / roll.value;
    const double r_rho = std::hypot(ratio.estimate.standard_error / ratio.estimate.value, roll.relative_se, pitch.relative_se);
    const double norm = std::sqrt(1.0 + rho * rho);
    sources.emplace_back("rotor_offsets", arm + Format("; aspect |x|/|y| = %.3f (+-%.3f) from J_y/J_x of the gyroscopic "
                                                       "term and the effectiveness: |x| = %.4g m, |y| = %.4g m",
                                                       rho, rho * r_rho, arm_m * rho / norm, arm_m / norm));
    return {.x_m = arm_m * rho / norm,
            .y_m = arm_m / norm,
            .x_relative_se = r_rho / (norm * norm),
            .y_relative_se = r_rho * rho * rho / (norm * norm)};
  }
  const double d = arm_m / std::sqrt(2.0);
  sources.emplace_back("rotor_offsets", arm + Format("; ASSUMED square X (the log does not determine J_y/J_x): |x| = |y| = %.4g m", d));
  return {.x_m = d, .y_m = d};
}

}  // namespace

VehicleAirframe AirframeFromVehicle(const VehicleIdentificationSummary& s, const VehicleAirframeOptions& options) {
  if (!s.usable()) throw std::invalid_argument("the vehicle identification gave no usable model");
  if (options.mass_kg && !(*options.mass_kg > 0.0 && std::isfinite(*options.mass_kg))) {
    throw std::invalid_argument(Format("mass: expected a positive mass in kg, found %g", *options.mass_kg));
  }
  if (options.arm_length_m && !(*options.arm_length_m > 0.0 && std::isfinite(*options.arm_length_m))) {
    throw std::invalid_argument(Format("arm length: expected a positive length in m, found %g", *options.arm_length_m));
  }
  VehicleAirframe out;
  Airframe& a = out.airframe;
  a.name = options.name;
  a.gravity_m_s2 = options.gravity_m_s2;
  out.normalised = !options.mass_kg;
  a.mass_kg = options.mass_kg.value_or(1.0);
  out.sources.emplace_back("mass_kg", options.mass_kg ? "given (--mass)"
                                                      : "ASSUMED 1 kg: normalised form (no --mass); rate loops and hover "
                                                        "are exact, kilograms, newtons and kg m^2 are per kg of vehicle");

  // c_T from the specific thrust.
  const std::vector<const VehicleParameter*> thrust = Determined(s.specific_thrust);
  if (thrust.empty()) {
    throw std::invalid_argument("the log does not determine the specific thrust c_T/m (no accelerometer z, or the "
                                "thrust axis was not fitted); an airframe needs it for the hover");
  }
  const Relative specific_thrust = MeanMagnitude(thrust);
  a.thrust_coefficient_N_per_rad2_s2 = a.mass_kg * specific_thrust.value;
  a.thrust_coefficient_ci95_N_per_rad2_s2 = Interval95(a.thrust_coefficient_N_per_rad2_s2, specific_thrust.relative_se);
  out.sources.emplace_back("thrust_coefficient_N_per_rad2_s2",
                           "m c_T/m, c_T/m = " + IntervalText(specific_thrust.value, specific_thrust.relative_se, "m/s^2 per (rad/s)^2") +
                               (specific_thrust.distinct == 1 ? " (one for all rotors)" : " (mean of the rotors')"));

  // J_x, J_y from the roll and pitch effectiveness, and the positions that reproduce each rotor's G1.
  const Relative roll = MeanMagnitude(Row(s.effectiveness[0], "roll and pitch effectiveness"));
  const Relative pitch = MeanMagnitude(Row(s.effectiveness[1], "roll and pitch effectiveness"));
  const RotorOffsets offsets = Offsets(s, options, roll, pitch, out.sources);
  const double d_x = offsets.x_m, d_y = offsets.y_m;
  const double c_T = a.thrust_coefficient_N_per_rad2_s2;
  const double J_x = c_T * d_y / roll.value, J_y = c_T * d_x / pitch.value;
  // J = c_T d/mean|G1| = m (c_T/m) d/mean|G1|: the intervals hold the specific thrust's uncertainty too.
  const double r_x = std::hypot(roll.relative_se, offsets.y_relative_se, specific_thrust.relative_se);
  const double r_y = std::hypot(pitch.relative_se, offsets.x_relative_se, specific_thrust.relative_se);
  for (std::size_t i = 0; i < 4; ++i) {
    const double y = s.effectiveness[0][i].estimate.value * J_x / c_T;
    const double x = -s.effectiveness[1][i].estimate.value * J_y / c_T;
    a.rotors[i].position_B_m = Eigen::Vector3d(x, y, 0.0);
    out.rotor_names[i] = Quadrant(a.rotors[i].position_B_m);
  }
  out.sources.emplace_back("rotors.position_m", "x_i = -G1_pitch,i J_y/c_T, y_i = G1_roll,i J_x/c_T (each rotor's "
                                                "identified effectiveness reproduced exactly; mean |x_i|, |y_i| as given "
                                                "or assumed), z_i = 0 (not identified)");

  // J_z from the inertia ratio of the gyroscopic term where determined.
  const VehicleParameter& z_ratio = s.inertia_ratio[1];
  double J_z = 0.0, r_z = 0.0;
  if (z_ratio.determined && z_ratio.estimate.value > 0.0) {
    J_z = J_x * z_ratio.estimate.value;
    r_z = std::hypot(r_x, z_ratio.estimate.standard_error / z_ratio.estimate.value);
    out.sources.emplace_back("inertia_kg_m2.z", "J_x J_z/J_x, J_z/J_x = " +
                                                    IntervalText(z_ratio.estimate.value, z_ratio.estimate.standard_error / z_ratio.estimate.value, "") +
                                                    " from the gyroscopic term");
  } else {
    J_z = J_x + J_y;
    r_z = std::hypot(r_x, r_y) / std::sqrt(2.0);
    out.sources.emplace_back("inertia_kg_m2.z", "ASSUMED J_x + J_y (a flat plate): the log does not determine J_z/J_x (" +
                                                    z_ratio.why_not + "); its interval holds J_x's and J_y's only");
  }
  // A rigid body's principal moments obey the triangle inequality; noise can cross it.
  const double J_z_max = J_x + J_y, J_z_min = std::abs(J_x - J_y);
  if (J_z > J_z_max || J_z < J_z_min) {
    const double clamped = std::clamp(J_z, J_z_min, J_z_max);
    out.notes.push_back(Format("J_z %.4g kg m^2 breaks the triangle inequality with J_x %.4g, J_y %.4g: set to %.4g",
                               J_z, J_x, J_y, clamped));
    J_z = clamped;
  }
  a.inertia_kg_m2 = Eigen::Vector3d(J_x, J_y, J_z);
  a.inertia_ci95_kg_m2 = std::array<Interval, 3>{Interval95(J_x, r_x), Interval95(J_y, r_y), Interval95(J_z, r_z)};
  out.sources.emplace_back("inertia_kg_m2", Format("J_x = c_T mean|y_i|/mean|G1_roll| (mean %.4g, rel. SE %.3g), J_y = "
                                                   "c_T mean|x_i|/mean|G1_pitch| (mean %.4g, rel. SE %.3g)",
                                                   roll.value, roll.relative_se, pitch.value, pitch.relative_se));
  const VehicleParameter& y_ratio = s.inertia_ratio[0];
  if (y_ratio.determined && options.rotor_offset_m) {  // (else the aspect came from this ratio)
    out.notes.push_back(Format("check: J_y/J_x = %.3f from the effectiveness and the rotor offsets, %.3f [%.3f, %.3f] from "
                               "the gyroscopic term",
                               J_y / J_x, y_ratio.estimate.value, y_ratio.estimate.lower_95, y_ratio.estimate.upper_95));
  }
  for (int k = 2; k < 5; ++k) {
    const VehicleParameter& product = s.inertia_ratio[static_cast<std::size_t>(k)];
    if (product.determined && std::abs(product.estimate.value) > 0.05) {
      out.notes.push_back(Format("%s = %.3f [%.3f, %.3f]: the airframe has principal inertia only, this product is "
                                 "left out",
                                 product.name.c_str(), product.estimate.value, product.estimate.lower_95,
                                 product.estimate.upper_95));
    }
  }

  // Yaw: c_Q and the spins from G1_yaw = -s_i c_Q/J_z, J_r from G2 = -s_i J_r/J_z.
  const std::vector<const VehicleParameter*> yaw = Determined(s.effectiveness[2]);
  if (yaw.empty()) {
    a.torque_coefficient_Nm_per_rad2_s2 = 0.016 * c_T;
    out.sources.emplace_back("torque_coefficient_Nm_per_rad2_s2", "ASSUMED 0.016 m c_T: the log determines no yaw effectiveness");
  } else {
    const Relative yaw_mean = MeanMagnitude(yaw);
    a.torque_coefficient_Nm_per_rad2_s2 = J_z * yaw_mean.value;
    const double r_q = std::hypot(r_z, yaw_mean.relative_se);
    a.torque_coefficient_ci95_Nm_per_rad2_s2 = Interval95(a.torque_coefficient_Nm_per_rad2_s2, r_q);
    out.sources.emplace_back("torque_coefficient_Nm_per_rad2_s2",
                             Format("J_z mean|G1_yaw| (mean %.4g, rel. SE %.3g; %zu rotors)", yaw_mean.value,
                                    yaw_mean.relative_se, yaw.size()));
  }
  for (std::size_t i = 0; i < 4; ++i) {
    int spin = s.spin_directions[i];
    if (spin == 0 && s.effectiveness[2][i].determined) spin = s.effectiveness[2][i].estimate.value > 0.0 ? -1 : 1;
    if (spin == 0) {
      spin = (i == 0 || i == 3) ? 1 : -1;
      out.notes.push_back(Format("rotor %zu: spin not determined by the log, ASSUMED %s", i, spin > 0 ? "ccw" : "cw"));
    }
    a.rotors[i].spin_direction = spin;
  }
  const std::vector<const VehicleParameter*> g2 = Determined(s.yaw_rotor_acceleration);
  if (g2.empty()) {
    a.rotor_inertia_kg_m2 = 0.0;
    out.sources.emplace_back("rotor_inertia_kg_m2", "0: the log does not determine the rotor-acceleration term G2");
  } else {
    const Relative g2_mean = MeanMagnitude(g2);
    a.rotor_inertia_kg_m2 = J_z * g2_mean.value;
    out.sources.emplace_back("rotor_inertia_kg_m2", "J_z mean|G2| = " + IntervalText(a.rotor_inertia_kg_m2, std::hypot(r_z, g2_mean.relative_se), "kg m^2"));
  }

  // Motors: the motor identification's model, else an ideal motor up to the fastest rotor seen.
  if (options.motor) {
    a.motor = *options.motor;
    out.sources.emplace_back("motor", "the motor identification of the same log (command -> rotor speed)");
  } else {
    double fastest = 0.0;
    for (std::size_t i = 0; i < 4; ++i) fastest = std::max(fastest, s.rotor_speed_mean_rad_s[i] + s.rotor_speed_range_rad_s[i]);
    a.motor = MotorModel{};
    a.motor.speed_max_rad_s = 1.2 * fastest;
    out.sources.emplace_back("motor", Format("ASSUMED ideal motor (no motor identification), speed limit 1.2 x the "
                                             "fastest rotor seen, %.0f rad/s", a.motor.speed_max_rad_s));
  }
  if (options.observed_speed_max_rad_s > a.motor.speed_max_rad_s) {
    out.notes.push_back(Format("motor.speed_max_rad_s %.0f -> %.0f rad/s: the fastest rotor speed of the whole log (the "
                               "motor fit's window saw less)", a.motor.speed_max_rad_s, options.observed_speed_max_rad_s));
    a.motor.speed_max_rad_s = options.observed_speed_max_rad_s;
  }
  out.notes.push_back(Format("hover: Omega = sqrt(g/(4 c_T/m)) = %.0f rad/s", std::sqrt(a.gravity_m_s2 / (4.0 * specific_thrust.value))));
  a.Validate();
  return out;
}

}  // namespace quadtune
