// The paper's airframe (docs/model.md §1.2, the same numbers as docs/golden.md §2), built in code so that the
// tests do not depend on a config file. Also used by bench/.
#pragma once

#include <Eigen/Core>

#include "core/airframe.hpp"

namespace quadtune::test {

/// m 2 kg, g 9.8, J diag(0.0108634, 0.0108634, 0.0124605), c_T 3.13e-5, c_Q 7.5e-7, J_r 6e-5,
/// square X with l = 0.2 m, Ω in [0, 800] rad/s. Ideal motors unless `time_constant_s` > 0.
inline Airframe PaperAirframe(double time_constant_s = 0.0, double delay_s = 0.0) {
  Airframe a;
  a.name = "paper";
  a.mass_kg = 2.0;
  a.gravity_m_s2 = 9.8;
  a.inertia_kg_m2 = Eigen::Vector3d(0.0108634, 0.0108634, 0.0124605);
  a.thrust_coefficient_N_per_rad2_s2 = 3.13e-5;
  a.torque_coefficient_Nm_per_rad2_s2 = 7.5e-7;
  a.rotor_inertia_kg_m2 = 6e-5;
  a.rotors = SquareXRotors(0.2);
  a.motor.time_constant_s = time_constant_s;
  a.motor.delay_s = delay_s;
  a.motor.speed_min_rad_s = 0.0;
  a.motor.speed_max_rad_s = 800.0;
  return a;
}

/// The golden trajectory's airframe (docs/golden.md §2): the paper airframe with T_m 0.02 s, τ 0.004 s.
inline Airframe GoldenAirframe() { return PaperAirframe(0.02, 0.004); }

}  // namespace quadtune::test
