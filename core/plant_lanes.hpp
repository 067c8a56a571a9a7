// kLanes plants stepped together, one vehicle per SIMD lane: the same equations, the same operations in
// the same order as Plant::Step (core/plant.hpp), so every lane's trajectory is bit-identical to a Plant
// flying that lane's airframe (tests/core/plant_lanes_test.cpp checks it). The state is kept as
// structure of arrays, element [i][lane], so that each arithmetic operation of the RK4 stages acts on all
// lanes at once (SSE2 pairs, AVX2 quads or one AVX-512 octet of all eight lanes: the step is compiled for
// each and the best the CPU has is chosen at run time, core/lane_isa.hpp; none with FMA, so no multiply-add
// is fused and the bits do not change).
// Why: one closed-loop step is bound by its chain of dependent operations, not by the instruction count;
// independent vehicles interleaved operation by operation fill the idle slots (bench/README.md).
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "core/airframe.hpp"
#include "core/plant.hpp"

namespace quadtune {

inline constexpr int kLanes = 8;

/// The rigid-body and rotor states of kLanes vehicles, element [i][lane] (units as PlantState).
struct LaneStates {
  alignas(64) double position_W_m[3][kLanes];
  alignas(64) double velocity_W_m_s[3][kLanes];
  alignas(64) double attitude_WB[4][kLanes];  ///< unit quaternion (w, x, y, z), body→world
  alignas(64) double rate_B_rad_s[3][kLanes];
  alignas(64) double rotor_speed_rad_s[4][kLanes];

  /// Lane `lane` as a PlantState, and back.
  [[nodiscard]] PlantState Lane(int lane) const;
  void SetLane(int lane, const PlantState& state);
};

class PlantLanes {
 public:
  /// Every lane starts hovering at the origin in `airframe` (which must outlive the plant, as every
  /// airframe given to ResetLane); all lanes share the fixed integration step `step_s`.
  PlantLanes(const Airframe& airframe, double step_s);

  /// Lane `lane` flies `airframe` from `state`, as Plant(airframe, step).Reset(state) would.
  void ResetLane(int lane, const Airframe& airframe, const PlantState& state);
  /// As Plant::ResetToHover for lane `lane`.
  void ResetLaneToHover(int lane, const Airframe& airframe, const Eigen::Vector3d& position_W_m);

  /// Advances every lane one step, as Plant::Step(command of the lane, disturbance of the lane).
  /// `speed_command_rad_s[rotor][lane]`; `disturbances`: kLanes of them, or nullptr for none.
  void Step(const double (&speed_command_rad_s)[4][kLanes], const Disturbance* disturbances = nullptr);

  [[nodiscard]] const LaneStates& states() const { return states_; }
  /// The state of one lane, as Plant::state() would hold it.
  [[nodiscard]] PlantState LaneState(int lane) const;
  /// As Plant::delayed_command_rad_s() for one lane.
  [[nodiscard]] Eigen::Vector4d DelayedCommand(int lane) const;
  [[nodiscard]] const Airframe& airframe(int lane) const { return *airframes_[lane]; }

 private:
  using Lanes13 = double[13][kLanes];  // the rigid-body states (p, v, q, ω) of every lane
  /// RotorForcing (core/rigid_body.hpp) of every lane.
  struct LaneForcing {
    alignas(64) double specific_thrust_m_s2[kLanes];
    alignas(64) double torque_B_Nm[3][kLanes];
    alignas(64) double rotor_momentum[kLanes];
    alignas(64) double rotor_drag_scale[kLanes];
    [[nodiscard]] RotorForcing Lane(int lane) const;
  };
  void Forcing(const double (&speed_rad_s)[4][kLanes], LaneForcing& forcing) const;
  /// RigidBodyDerivative (with AddDrag in the lanes that have drag; core/rigid_body.hpp), every lane at once.
  void Derivative(const Lanes13& x, const LaneForcing& forcing, Lanes13& dx) const;
  void AddDrag(const Lanes13& x, const LaneForcing& forcing, Lanes13& dx) const;
  using LaneSpeeds = double[4][kLanes];  // rotor speeds, [rotor][lane]
  /// The rigid-body step of all lanes from the rotor speeds at the three stage times (the hot loops), on
  /// the active instruction set (core/lane_isa.hpp): one compiled body per set.
  void IntegrateLanes(const LaneSpeeds& start, const LaneSpeeds& half, const LaneSpeeds& end);
  void IntegrateLanesAvx512(const LaneSpeeds& start, const LaneSpeeds& half, const LaneSpeeds& end);
  void IntegrateLanesAvx2(const LaneSpeeds& start, const LaneSpeeds& half, const LaneSpeeds& end);
  void IntegrateLanesBaseline(const LaneSpeeds& start, const LaneSpeeds& half, const LaneSpeeds& end);
  void IntegrateLanesBody(const LaneSpeeds& start, const LaneSpeeds& half, const LaneSpeeds& end);

  double step_s_;
  const Airframe* airframes_[kLanes] = {};
  LaneStates states_{};
  // Per lane, as Plant holds them: the motor timing and the delay line of clamped commands.
  MotorTiming motor_timing_[kLanes];
  CommandDelayLine command_history_[kLanes];
  // Constants of the derivative, per lane (as Plant's, [..][lane]).
  alignas(64) double torque_from_speed_squared_[3][4][kLanes] = {};
  alignas(64) double spin_[4][kLanes] = {};
  alignas(64) double inertia_[3][kLanes] = {};
  alignas(64) double inverse_inertia_[3][kLanes] = {};
  alignas(64) double thrust_over_mass_[kLanes] = {};  // c_T / m
  alignas(64) double rotor_inertia_[kLanes] = {};
  alignas(64) double gravity_m_s2_[kLanes] = {};
  alignas(64) double mass_kg_[kLanes] = {};
  alignas(64) double inverse_four_hover_speed_[kLanes] = {};
  // The AeroModel per lane; drag_mask_ is all ones where the lane has drag: a bitwise select keeps the
  // drag arithmetic out of the other lanes.
  alignas(64) std::uint64_t drag_mask_[kLanes] = {};
  alignas(64) double linear_drag_xy_1_s_[kLanes] = {};
  alignas(64) double linear_drag_z_1_s_[kLanes] = {};
  alignas(64) double quadratic_drag_N_per_m2_s2_[kLanes] = {};
  alignas(64) double centre_offset_m_[kLanes] = {};
  bool any_drag_ = false;  // lets the drag loops be skipped when no lane has drag
  // The disturbance of the current step, per lane.
  alignas(64) double wind_velocity_W_m_s_[3][kLanes] = {};
  alignas(64) double external_acceleration_[3][kLanes] = {};
  alignas(64) double torque_B_Nm_[3][kLanes] = {};
};

}  // namespace quadtune
