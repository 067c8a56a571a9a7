// The cascade PID of core/cascade_controller and DCLIPID of core/dclipid_controller for kLanes vehicles
// at once, one per SIMD lane, in the paper form (velocity_pid.thrust_form paper_eq20): the same
// operations in the same order as CascadeController::Update / DclipidController::Update, so every lane's
// commands are bit-identical to the scalar controller's for that lane's airframe
// (tests/core/cascade_lanes_test.cpp flies both). The two share everything but the outer laws (P, or
// DCLIPID's V·tanh(K·e/V)) and the rate loop (PID, or HSIC-PID). The lanes share the gains and the loop
// schedule (the runs of one evaluation of the objective), each has its own controller model (spread
// airframes). Rare branches (libm's atan2 on an axis, gimbal lock, angle wrapping, the mixer's
// desaturation, tanh's exponential) are taken lane by lane with the scalar code itself. Why lanes: see
// core/plant_lanes.hpp.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "core/airframe.hpp"
#include "core/cascade_controller.hpp"
#include "core/control_common.hpp"
#include "core/dclipid_controller.hpp"
#include "core/hsic.hpp"
#include "core/mixer.hpp"
#include "core/plant_lanes.hpp"

namespace quadtune {

class CascadeLanes {
 public:
  /// True for the form the lanes implement (velocity_pid.thrust_form paper_eq20).
  static bool Supports(const CascadeParams& params) { return params.velocity.thrust_form == ThrustForm::kPaperEq20; }
  static bool Supports(const DclipidParams& params) { return params.velocity.thrust_form == ThrustForm::kPaperEq20; }

  /// Every lane is built for `controller_model` (which must outlive this, as every airframe given to
  /// SetLaneAirframe). Throws std::invalid_argument as CascadeController (DclipidController) does, or for
  /// another thrust form.
  CascadeLanes(const Airframe& controller_model, const CascadeParams& params);
  CascadeLanes(const Airframe& controller_model, const DclipidParams& params);

  /// Lane `lane`'s controller is built for `controller_model`; then call Reset().
  void SetLaneAirframe(int lane, const Airframe& controller_model);
  /// All lanes as after CascadeController::Reset() (DclipidController::Reset()).
  void Reset();
  /// Clears lane `lane`'s memory (integrators, filters, setpoints; last command at hover) without touching
  /// the other lanes. The schedule stays shared, so the lane no longer matches a fresh controller: for a
  /// lane whose run has ended and that only has to stay finite.
  void ParkLane(int lane);

  /// CascadeController::Update (DclipidController::Update), without loop injection, for every lane:
  /// `measured` the states the controllers see, `setpoints` one per lane; writes `command_rad_s[rotor][lane]`.
  void Update(const LaneStates& measured, const Setpoint (&setpoints)[kLanes], double (&command_rad_s)[4][kLanes]);

  [[nodiscard]] double update_rate_hz() const { return rates_.rate_hz; }
  /// DCLIPID: how often each HSIC state λ1..λ7 was active in lane `lane`, per body axis (Hsic::state_counts).
  [[nodiscard]] std::array<std::array<std::uint64_t, 7>, 3> HsicStateCounts(int lane) const;

 private:
  // One PID law for all lanes (gains and step shared) with a memory per lane.
  struct PidLanes {
    PidGains gains;
    PidLimits limits;
    double dt_s = 0.0, inverse_dt = 0.0, alpha = 0.0;
    alignas(64) double integral[kLanes] = {}, derivative[kLanes] = {}, previous_measurement[kLanes] = {};
    void Configure(const Pid& pid);
    /// Pid::Update of every lane (`first`: the first call since Reset) plus the zero loop injection.
    void Update(const double (&setpoint)[kLanes], const double (&measurement)[kLanes], bool first,
                double (&output)[kLanes]);
    void ClearLane(int lane);
  };
  // HSIC-PID (core/hsic) for all lanes of one body axis: the rule table evaluated as selects.
  struct HsicLanes {
    HsicParams params;
    double dt_s = 0.0;
    alignas(64) double u[kLanes] = {}, e1[kLanes] = {}, e2[kLanes] = {}, de1[kLanes] = {}, extremum[kLanes] = {};
    std::array<std::uint64_t, 7> state_counts[kLanes] = {};
    void Update(const double (&error)[kLanes], double (&output)[kLanes]);
    void ClearLane(int lane);
  };
  // The outer loops' proportional laws: gain·e (cascade) or limit·tanh(gain·e/limit) (DCLIPID).
  struct OuterLaw {
    Eigen::Vector3d gain, limit;
    bool saturated = false;
    void Apply(int axis, const double (&error)[kLanes], double (&output)[kLanes]) const;
  };
  CascadeLanes(const Airframe& controller_model, const LoopRates& rates, const VelocityLoopParams& velocity);
  void Attitude(const LaneStates& measured, const Setpoint (&setpoints)[kLanes], bool position_due);
  void Actuate(const LaneStates& measured, double (&command_rad_s)[4][kLanes]);
  // Update's body, compiled once per instruction set (core/lane_isa.hpp); Update picks the active one.
  void UpdateBody(const LaneStates& measured, const Setpoint (&setpoints)[kLanes], double (&command_rad_s)[4][kLanes]);
  void UpdateAvx512(const LaneStates& measured, const Setpoint (&setpoints)[kLanes], double (&command_rad_s)[4][kLanes]);
  void UpdateAvx2(const LaneStates& measured, const Setpoint (&setpoints)[kLanes], double (&command_rad_s)[4][kLanes]);
  void UpdateBaseline(const LaneStates& measured, const Setpoint (&setpoints)[kLanes],
                      double (&command_rad_s)[4][kLanes]);

  LoopRates rates_;
  double tilt_limit_rad_;  // velocity_pid.tilt_limit_rad
  OuterLaw position_law_, attitude_law_;
  std::optional<HsicLanes> hsic_[3];  // DCLIPID's rate loop instead of rate_pid_
  CascadeSchedule schedule_;
  long tick_ = 0;
  PidLanes velocity_pid_[3], rate_pid_[3];
  bool velocity_first_ = true, rate_first_ = true;  // no derivative kick on the first call (Pid::Update)

  // Per-lane constants of the controller model.
  const Airframe* airframes_[kLanes] = {};
  std::optional<Mixer> mixers_[kLanes];
  alignas(64) double mass_kg_[kLanes] = {}, gravity_m_s2_[kLanes] = {}, max_thrust_N_[kLanes] = {};
  alignas(64) double inertia_kg_m2_[3][kLanes] = {}, rotor_inertia_kg_m2_[kLanes] = {}, spin_[4][kLanes] = {};
  alignas(64) double inverse_mixer_[4][4][kLanes] = {};  // [wrench column][rotor][lane]
  alignas(64) double speed_squared_min_[kLanes] = {}, speed_squared_max_[kLanes] = {};

  // Per-lane memory: the held outer-loop outputs and the last command (for Eq. 20's gyroscopic term).
  alignas(64) double thrust_N_[kLanes] = {}, roll_sp_rad_[kLanes] = {}, pitch_sp_rad_[kLanes] = {};
  alignas(64) double rate_sp_B_rad_s_[3][kLanes] = {};
  alignas(64) double last_command_rad_s_[4][kLanes] = {};
};

}  // namespace quadtune
