// kLanes plants stepped together, one vehicle per SIMD lane: the same equations, the same operations in
// the same order as Plant::Step (core/plant.hpp), so every lane's trajectory is bit-identical to a Plant
// flying that lane's airframe (tests/core/plant_lanes_test.cpp checks it). The state is kept as
// structure of arrays, element [i][lane], so that each arithmetic operation of the RK4 stages acts on all
// lanes at once (SSE2 pairs, or AVX2 quads where the CPU has them: the step is compiled for both and
// chosen at run time; AVX2 without FMA, so no multiply-add is fused and the bits do not change).
// Why: one closed-loop step is bound by its chain of dependent operations, not by the instruction count;
// independent vehicles interleaved operation by operation fill the idle slots (bench/README.md).
#pragma once

#include <Eigen/Core>

#include "core/airframe.hpp"
#include "core/plant.hpp"

namespace quadtune {

inline constexpr int kLanes = 4;

/// kLanes values of one quantity, one per lane.
using LaneDoubles = double[kLanes];

/// The rigid-body and rotor states of kLanes vehicles, element [i][lane] (units as PlantState).
struct LaneStates {
  alignas(32) double position_W_m[3][kLanes];
  alignas(32) double velocity_W_m_s[3][kLanes];
  alignas(32) double attitude_WB[4][kLanes];  ///< unit quaternion (w, x, y, z), body→world
  alignas(32) double rate_B_rad_s[3][kLanes];
  alignas(32) double rotor_speed_rad_s[4][kLanes];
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
  [[nodiscard]] double step_s() const { return step_s_; }
  [[nodiscard]] const Airframe& airframe(int lane) const { return *airframes_[lane]; }

 private:
  // (The helper fills the private part: per-lane constants in [..][kLanes] arrays, per-lane delay lines.)
  double step_s_;
  const Airframe* airframes_[kLanes] = {};
  LaneStates states_{};
};

}  // namespace quadtune
