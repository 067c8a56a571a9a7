// The rigid-body quadrotor with motor lag and pure delay (docs/model.md §1.3–§1.6, paper Eqs. 1–13):
//   ṗ_W = v_W
//   v̇_W = −g e3 + R_WB(q)·(0, 0, F/m) + (F_drag_W + F_ext_W)/m
//   q̇   = ½ q ⊗ (0, ω_B)
//   J ω̇_B = τ_B − ω_B × (J ω_B) − ω_B × (J_r Ω_r e3) + τ_ext_B,   Ω_r = Σ s_i Ω_i
//   Ω̇_i = (Ω_cmd,i(t − τ) − Ω_i) / T_m
// The rigid body is integrated with classical RK4 at a fixed step (quaternion renormalised after every
// step). The motor equation is linear with the delayed command held over the step, so it is solved
// exactly, Ω(t+s) = c + (Ω(t) − c)·e^(−s/T_m), and RK4 reads Ω at its stage times from that solution
// (the error never changes sign within a step, so the rise/fall constant is fixed per step too).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "core/airframe.hpp"
#include "core/mixer.hpp"
#include "core/rigid_body.hpp"

namespace quadtune {

struct PlantState {
  Eigen::Vector3d position_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_W_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector4d attitude_WB = Eigen::Vector4d(1.0, 0.0, 0.0, 0.0);  ///< unit quaternion (w, x, y, z), body→world
  Eigen::Vector3d rate_B_rad_s = Eigen::Vector3d::Zero();             ///< body rates (p, q, r)
  Eigen::Vector4d rotor_speed_rad_s = Eigen::Vector4d::Zero();        ///< actual rotor speeds Ω_i (> 0)
};

/// What the world does to the vehicle over one integration step, held constant over it: the wind
/// (which enters the airframe's drag model, evaluated at every RK4 stage) and any other force in world
/// axes and torque in body axes (contact, a test push).
struct Disturbance {
  Eigen::Vector3d wind_velocity_W_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_W_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_B_Nm = Eigen::Vector3d::Zero();
};

/// The motor model over one fixed step, shared by Plant and PlantLanes: the delay τ split into whole
/// steps and a fraction of a step, and the exact lag solution read at the RK4 stage times.
class MotorTiming {
 public:
  MotorTiming() = default;  // ideal motors, no delay
  MotorTiming(const MotorModel& motor, double step_s);

  /// τ = (delay_steps() + delay_fraction())·step.
  [[nodiscard]] int delay_steps() const { return delay_steps_; }
  [[nodiscard]] double delay_fraction() const { return delay_fraction_; }
  [[nodiscard]] bool ideal() const { return ideal_; }

  /// One rotor's speeds at the stage times t, t + h/2, t + h from `start` (its speed at t). Over the
  /// step the delayed zero-order-hold command is `older` for the first delay_fraction() of the step and
  /// `newer` after it; the motor lag is solved exactly on both pieces, so the delay is exact for any τ.
  void StageSpeeds(double start, double older, double newer, double& at_start, double& at_half,
                   double& at_end) const {
    if (ideal_) {  // Ω = Ω_cmd(t − τ): the delayed command itself, piece by piece
      at_start = older;
      at_half = delay_fraction_ >= 0.5 ? older : newer;
      at_end = newer;
      return;
    }
    at_start = start;
    at_half = SpeedAt(false, start, older, newer);
    at_end = SpeedAt(true, start, older, newer);
  }

 private:
  /// Rotor speed at `s` ∈ {step/2, step} into the step, from `start` under the piecewise command.
  [[nodiscard]] double SpeedAt(bool at_end, double start, double older, double newer) const {
    // First piece: s ∈ [0, f·h) under `older`; second piece: s ∈ [f·h, h) under `newer`. On each piece
    // Ω(s) = c + (Ω(s0) − c)·e^(−(s − s0)/T), with T the rise or fall constant (the sign of Ω − c
    // cannot change within a piece).
    const double fh = delay_fraction_ * step_s_;
    auto decays = [&](double speed, double command) -> const Decays& { return decay_[speed > command ? 1 : 0]; };
    if (!at_end && fh >= 0.5 * step_s_) {  // mid-step is still on the first piece
      return older + (start - older) * decays(start, older).to_half;
    }
    double at_switch = start;
    if (fh > 0.0) at_switch = older + (start - older) * decays(start, older).to_switch;
    const Decays& d = decays(at_switch, newer);
    return newer + (at_switch - newer) * (at_end ? d.switch_to_end : (fh > 0.0 ? d.switch_to_half : d.to_half));
  }

  // e^(−s/T) for the durations the stage times need, for rising [0] and falling [1] speed.
  struct Decays {
    double to_switch;         // s = f·h (the command switch within the step)
    double to_half;           // s = h/2 from the start
    double switch_to_half;    // h/2 − f·h (when the switch comes before mid-step)
    double switch_to_end;     // h − f·h
  };
  double step_s_ = 0.0;
  int delay_steps_ = 0;
  double delay_fraction_ = 0.0;
  bool ideal_ = true;
  Decays decay_[2] = {};
};

/// The clamped rotor commands of the last delay_steps + 2 steps (ring buffer, newest at the head),
/// shared by Plant and PlantLanes.
class CommandDelayLine {
 public:
  /// Fills the line with `command` (the command that held before t = 0).
  void Reset(int delay_steps, const Eigen::Vector4d& command) {
    delay_steps_ = static_cast<std::size_t>(delay_steps);
    history_.assign(delay_steps_ + 2, command);
    head_ = 0;
    newer_index_ = 0;
  }
  /// Stores the command issued now; Newer() is then the one issued delay_steps ago and Older() the one
  /// issued a step before that.
  void Push(const Eigen::Vector4d& command) {
    const std::size_t history = history_.size();
    head_ = head_ + 1 == history ? 0 : head_ + 1;
    history_[head_] = command;
    newer_index_ = head_ >= delay_steps_ ? head_ - delay_steps_ : head_ + history - delay_steps_;
  }
  [[nodiscard]] const Eigen::Vector4d& Newer() const { return history_[newer_index_]; }
  [[nodiscard]] const Eigen::Vector4d& Older() const {
    return history_[newer_index_ == 0 ? history_.size() - 1 : newer_index_ - 1];
  }

 private:
  std::vector<Eigen::Vector4d> history_;
  std::size_t head_ = 0;
  std::size_t newer_index_ = 0;
  std::size_t delay_steps_ = 0;
};

/// Rotation matrix body→world of paper Eq. 1 (= Rz(ψ)·Ry(θ)·Rx(φ)) from a unit quaternion (w, x, y, z).
Eigen::Matrix3d RotationFromQuaternion(const Eigen::Vector4d& q);

class Plant {
 public:
  /// `step_s`: the fixed integration step. The airframe must outlive the plant.
  Plant(const Airframe& airframe, double step_s);

  /// Resets the state; the delay line is filled with the rotor speeds of `state` (the command that
  /// held before t = 0).
  void Reset(const PlantState& state);
  /// A hover at rest at `position_W_m`, rotors at the exact hover speed.
  void ResetToHover(const Eigen::Vector3d& position_W_m);

  /// Advances one step. `speed_command_rad_s` is the rotor-speed command issued at the start of the
  /// step (clamped to [Ω_min, Ω_max]); it reaches the motors after the delay τ.
  void Step(const Eigen::Vector4d& speed_command_rad_s, const Disturbance& disturbance = {});

  [[nodiscard]] const PlantState& state() const { return state_; }
  [[nodiscard]] double time_s() const { return static_cast<double>(steps_) * step_s_; }
  [[nodiscard]] double step_s() const { return step_s_; }
  [[nodiscard]] const Airframe& airframe() const { return airframe_; }
  [[nodiscard]] const Mixer& mixer() const { return mixer_; }
  /// The delayed command acting at the end of the last step, for logging.
  [[nodiscard]] const Eigen::Vector4d& delayed_command_rad_s() const { return command_history_.Newer(); }

  /// The state packed as (p, v, q, ω, Ω), for comparisons and tests.
  using Vector17 = Eigen::Matrix<double, 17, 1>;

 private:
  /// The forcing of the rotors at `speed_rad_s` (core/rigid_body.hpp RotorForcingOf) with this airframe's
  /// constants and the current step's external torque.
  [[nodiscard]] RotorForcing Forcing(const double (&speed_rad_s)[4]) const;
  /// dx = f(x) of the 13 rigid-body states (p, v, q, ω) under `forcing`, drag included when the airframe has it
  /// (core/rigid_body.hpp; the hot path: plain arrays).
  void Derivative(const double (&x)[13], const RotorForcing& forcing, double (&dx)[13]) const;

  const Airframe& airframe_;
  Mixer mixer_;
  double step_s_;
  MotorTiming motor_timing_;
  CommandDelayLine command_history_;
  // Constants of Derivative(), precomputed from the airframe.
  double torque_from_speed_squared_[3][4] = {};
  double spin_[4] = {};
  double inertia_[3] = {}, inverse_inertia_[3] = {};
  double thrust_over_mass_ = 0.0;  // c_T / m
  double rotor_inertia_ = 0.0;
  double inverse_four_hover_speed_ = 0.0;
  bool has_drag_ = false;
  DragConstants drag_{};
  // The disturbance of the current step.
  double wind_velocity_W_m_s_[3] = {};
  double external_acceleration_[3] = {};
  double external_torque_B_Nm_[3] = {};

  PlantState state_;
  long steps_ = 0;
};

}  // namespace quadtune
