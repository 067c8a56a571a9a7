// Mixer and allocation derived from rotor geometry (paper Eqs. 5–10, corrected in docs/model.md §1.4).
// Each rotor i at r_i = (x_i, y_i, z_i) in FLU pushes f_i = c_T·Ω_i² along +z_B, so
//   F = Σ f_i,  τ_x = Σ y_i f_i,  τ_y = −Σ x_i f_i,  τ_z = −Σ s_i c_Q Ω_i²
// (s_i = +1 for a rotor spinning about +z_B). For the paper's square X this is exactly Eqs. 8–9 with
// the yaw row c_Q(+1, +1, −1, −1).
#pragma once

#include <Eigen/Core>

namespace quadtune {

struct Airframe;

/// Collective thrust [N] along +z_B and body torque [N·m] in FLU.
struct Wrench {
  double thrust_N = 0.0;
  Eigen::Vector3d torque_B_Nm = Eigen::Vector3d::Zero();
};

class Mixer {
 public:
  explicit Mixer(const Airframe& airframe);

  /// Ω² (per rotor, [rad²/s²]) → (F, τ).
  [[nodiscard]] Wrench Forward(const Eigen::Vector4d& speed_squared) const;
  /// (F, τ) → Ω² without limits (exact inverse of Forward).
  [[nodiscard]] Eigen::Vector4d InverseSquared(const Wrench& wrench) const;
  /// (F, τ) → rotor speed commands [rad/s] within [Ω_min, Ω_max]. When the exact inverse does not fit,
  /// authority is given up in this order (as PX4's and Betaflight's mixers do): first the yaw torque is
  /// scaled down (the weakest axis, slow to matter), then the collective thrust is shifted to keep the
  /// roll and pitch torques, and only then is Ω² clipped.
  [[nodiscard]] Eigen::Vector4d Allocate(const Wrench& wrench) const;

  [[nodiscard]] const Eigen::Matrix4d& matrix() const { return forward_; }
  /// The exact inverse, columns per unit of F, τ_x, τ_y, τ_z (what Allocate starts from).
  [[nodiscard]] const Eigen::Matrix4d& inverse() const { return inverse_; }
  [[nodiscard]] double speed_squared_min() const { return speed_squared_min_; }
  [[nodiscard]] double speed_squared_max() const { return speed_squared_max_; }
  [[nodiscard]] bool IsInvertible() const;
  [[nodiscard]] double ConditionNumber() const;

 private:
  Eigen::Matrix4d forward_;  // rows F, τ_x, τ_y, τ_z; columns rotors
  Eigen::Matrix4d inverse_;
  double speed_squared_min_;
  double speed_squared_max_;
};

}  // namespace quadtune
