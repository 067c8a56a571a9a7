#include "core/airframe.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/mixer.hpp"

namespace quadtune {
namespace {

void Require(bool ok, const std::string& field, const std::string& expected, double found) {
  if (!ok) {
    std::ostringstream msg;
    msg << field << ": expected " << expected << ", found " << found;
    throw std::invalid_argument(msg.str());
  }
}

// An identified 95 % interval, where there is one: finite, lo <= hi, and lo >= 0 (lo > 0 for `positive`).
void RequireInterval(const std::optional<Interval>& ci, const std::string& field, bool positive) {
  if (!ci) return;
  const bool lo_ok = positive ? ci->lo > 0.0 : ci->lo >= 0.0;
  Require(std::isfinite(ci->lo) && std::isfinite(ci->hi) && lo_ok && ci->lo <= ci->hi, field,
          positive ? "an interval [lo, hi] with 0 < lo <= hi" : "an interval [lo, hi] with 0 <= lo <= hi", ci->hi);
}

}  // namespace

void Airframe::Validate() const {
  // Upper limits far above any multirotor: an absurd value (1e308 kg) is refused here, by name, instead of
  // surfacing as an infinite hover speed blamed on another key.
  Require(std::isfinite(mass_kg) && mass_kg > 0.0, "mass_kg", "a positive mass", mass_kg);
  Require(mass_kg <= 1e4, "mass_kg", "a mass up to 10000 kg", mass_kg);
  Require(std::isfinite(gravity_m_s2) && gravity_m_s2 > 0.0, "gravity_m_s2", "a positive value",
          gravity_m_s2);
  const char* axes[] = {"inertia_kg_m2.x", "inertia_kg_m2.y", "inertia_kg_m2.z"};
  for (int i = 0; i < 3; ++i) {
    Require(std::isfinite(inertia_kg_m2[i]) && inertia_kg_m2[i] > 0.0, axes[i],
            "a positive principal inertia", inertia_kg_m2[i]);
  }
  // A rigid body's principal moments obey the triangle inequality.
  const Eigen::Vector3d& J = inertia_kg_m2;
  Require(J.x() + J.y() >= J.z() && J.y() + J.z() >= J.x() && J.z() + J.x() >= J.y(),
          "inertia_kg_m2", "principal moments satisfying Jx+Jy >= Jz (and cyclic)", J.z());
  Require(std::isfinite(thrust_coefficient_N_per_rad2_s2) && thrust_coefficient_N_per_rad2_s2 > 0.0,
          "thrust_coefficient_N_per_rad2_s2", "a positive value", thrust_coefficient_N_per_rad2_s2);
  Require(std::isfinite(torque_coefficient_Nm_per_rad2_s2) && torque_coefficient_Nm_per_rad2_s2 > 0.0,
          "torque_coefficient_Nm_per_rad2_s2", "a positive value", torque_coefficient_Nm_per_rad2_s2);
  Require(std::isfinite(rotor_inertia_kg_m2) && rotor_inertia_kg_m2 >= 0.0, "rotor_inertia_kg_m2",
          "a value >= 0", rotor_inertia_kg_m2);
  for (std::size_t i = 0; i < rotors.size(); ++i) {
    const std::string prefix = "rotors[" + std::to_string(i) + "]";
    Require(rotors[i].spin_direction == 1 || rotors[i].spin_direction == -1, prefix + ".spin",
            "+1 (CCW seen from above) or -1 (CW)", rotors[i].spin_direction);
    Require(rotors[i].position_B_m.allFinite(), prefix + ".position_m", "finite numbers", 0.0);
  }
  const MotorModel& m = motor;
  Require(std::isfinite(m.time_constant_s) && m.time_constant_s >= 0.0, "motor.time_constant_s",
          "a value >= 0", m.time_constant_s);
  Require(m.time_constant_s <= 10.0 && m.time_constant_fall_s <= 10.0, "motor.time_constant_s",
          "a motor time constant up to 10 s", std::max(m.time_constant_s, m.time_constant_fall_s));
  Require(std::isfinite(m.time_constant_fall_s) && m.time_constant_fall_s >= 0.0,
          "motor.time_constant_fall_s", "a value >= 0", m.time_constant_fall_s);
  Require(std::isfinite(m.delay_s) && m.delay_s >= 0.0 && m.delay_s <= 1.0, "motor.delay_s",
          "a delay in [0, 1] s", m.delay_s);
  Require(std::isfinite(m.speed_min_rad_s) && m.speed_min_rad_s >= 0.0, "motor.speed_min_rad_s",
          "a value >= 0", m.speed_min_rad_s);
  Require(std::isfinite(m.speed_max_rad_s) && m.speed_max_rad_s > m.speed_min_rad_s,
          "motor.speed_max_rad_s", "a value greater than motor.speed_min_rad_s", m.speed_max_rad_s);
  Require(std::isfinite(m.throttle_slope_rad_s) && m.throttle_slope_rad_s >= 0.0,
          "motor.throttle_slope_rad_s", "a value >= 0 (0 = no throttle map)", m.throttle_slope_rad_s);
  Require(std::isfinite(aero.linear_drag_xy_1_s) && aero.linear_drag_xy_1_s >= 0.0, "aero.linear_drag_xy_1_s",
          "a value >= 0", aero.linear_drag_xy_1_s);
  Require(std::isfinite(aero.linear_drag_z_1_s) && aero.linear_drag_z_1_s >= 0.0, "aero.linear_drag_z_1_s",
          "a value >= 0", aero.linear_drag_z_1_s);
  Require(std::isfinite(aero.quadratic_drag_N_per_m2_s2) && aero.quadratic_drag_N_per_m2_s2 >= 0.0,
          "aero.quadratic_drag_N_per_m2_s2", "a value >= 0", aero.quadratic_drag_N_per_m2_s2);
  Require(std::isfinite(aero.centre_offset_m), "aero.centre_offset_m", "a finite value", aero.centre_offset_m);
  RequireInterval(m.time_constant_ci95_s, "motor.time_constant_s_ci95", false);
  RequireInterval(m.delay_ci95_s, "motor.delay_s_ci95", false);
  if (inertia_ci95_kg_m2) {
    const char* interval_axes[] = {"inertia_ci95_kg_m2.x", "inertia_ci95_kg_m2.y", "inertia_ci95_kg_m2.z"};
    for (std::size_t i = 0; i < 3; ++i) RequireInterval((*inertia_ci95_kg_m2)[i], interval_axes[i], true);
  }
  RequireInterval(thrust_coefficient_ci95_N_per_rad2_s2, "thrust_coefficient_ci95_N_per_rad2_s2", true);
  RequireInterval(torque_coefficient_ci95_Nm_per_rad2_s2, "torque_coefficient_ci95_Nm_per_rad2_s2", true);
  const double hover = HoverSpeed();
  Require(hover < m.speed_max_rad_s, "motor.speed_max_rad_s",
          "a maximum above the hover speed sqrt(m g / 4 c_T) = " + std::to_string(hover) + " rad/s",
          m.speed_max_rad_s);
  // The rotor geometry must give independent control of thrust and the three torques.
  const Mixer mixer(*this);
  Require(mixer.IsInvertible(), "rotors",
          "a rotor geometry whose mixer is invertible (thrust, roll, pitch and yaw independent)",
          mixer.ConditionNumber());
}

double Airframe::HoverSpeed() const {
  return std::sqrt(mass_kg * gravity_m_s2 / (4.0 * thrust_coefficient_N_per_rad2_s2));
}

std::array<Rotor, 4> SquareXRotors(double arm_length_m) {
  const double L = arm_length_m * std::sin(M_PI / 4.0);  // paper Eq. 8: L = l·sin(π/4)
  return {{
      {Eigen::Vector3d(-L, -L, 0.0), -1},  // M1 rear-right, CW
      {Eigen::Vector3d(+L, +L, 0.0), -1},  // M2 front-left, CW
      {Eigen::Vector3d(-L, +L, 0.0), +1},  // M3 rear-left, CCW
      {Eigen::Vector3d(+L, -L, 0.0), +1},  // M4 front-right, CCW
  }};
}

}  // namespace quadtune
