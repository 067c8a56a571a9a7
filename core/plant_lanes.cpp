// Each lane applies the laws of core/rigid_body.hpp as Plant does, and the RK4 step of Plant::Step in its
// order (no reassociation: this file is compiled with -ffp-contract=off and without FMA), so each lane is
// bit-identical to its Plant; core/CMakeLists.txt sets the flags.
#include "core/plant_lanes.hpp"

#include <bit>
#include <cmath>
#include <cstdint>

#include "core/lane_isa.hpp"
#include "core/mixer.hpp"

namespace quadtune {
namespace {

// `if_set` where `mask` is all ones, `if_clear` where it is zero, bit for bit. A select, not "+ 0"
// (which can turn −0 into +0); and one the vectoriser keeps as a blend, where a conditional
// assignment becomes a conditional store that stops it.
[[gnu::always_inline]] inline double SelectBits(std::uint64_t mask, double if_set, double if_clear) {
  return std::bit_cast<double>((std::bit_cast<std::uint64_t>(if_set) & mask) |
                               (std::bit_cast<std::uint64_t>(if_clear) & ~mask));
}

}  // namespace

PlantLanes::PlantLanes(const Airframe& airframe, double step_s) : step_s_(step_s) {
  for (int v = 0; v < kLanes; ++v) ResetLaneToHover(v, airframe, Eigen::Vector3d::Zero());
}

void PlantLanes::ResetLane(int lane, const Airframe& airframe, const PlantState& state) {
  const int v = lane;
  airframes_[v] = &airframe;
  motor_timing_[v] = MotorTiming(airframe.motor, step_s_);
  const Mixer mixer(airframe);
  for (int r = 0; r < 3; ++r) {
    for (int i = 0; i < 4; ++i) torque_from_speed_squared_[r][i][v] = mixer.matrix()(r + 1, i);
  }
  for (int i = 0; i < 4; ++i) spin_[i][v] = airframe.rotors[i].spin_direction;
  for (int i = 0; i < 3; ++i) {
    inertia_[i][v] = airframe.inertia_kg_m2[i];
    inverse_inertia_[i][v] = 1.0 / inertia_[i][v];
  }
  thrust_over_mass_[v] = airframe.thrust_coefficient_N_per_rad2_s2 / airframe.mass_kg;
  rotor_inertia_[v] = airframe.rotor_inertia_kg_m2;
  gravity_m_s2_[v] = airframe.gravity_m_s2;
  mass_kg_[v] = airframe.mass_kg;
  inverse_four_hover_speed_[v] = 1.0 / (4.0 * airframe.HoverSpeed());
  const AeroModel& aero = airframe.aero;
  drag_mask_[v] = aero.HasDrag() ? ~std::uint64_t{0} : 0;
  linear_drag_xy_1_s_[v] = aero.linear_drag_xy_1_s;
  linear_drag_z_1_s_[v] = aero.linear_drag_z_1_s;
  quadratic_drag_N_per_m2_s2_[v] = aero.quadratic_drag_N_per_m2_s2;
  centre_offset_m_[v] = aero.centre_offset_m;
  any_drag_ = false;
  for (int w = 0; w < kLanes; ++w) any_drag_ = any_drag_ || drag_mask_[w] != 0;

  states_.SetLane(v, state);
  command_history_[v].Reset(motor_timing_[v].delay_steps(), state.rotor_speed_rad_s);
}

void PlantLanes::ResetLaneToHover(int lane, const Airframe& airframe, const Eigen::Vector3d& position_W_m) {
  PlantState hover;
  hover.position_W_m = position_W_m;
  hover.rotor_speed_rad_s.setConstant(airframe.HoverSpeed());
  ResetLane(lane, airframe, hover);
}

PlantState LaneStates::Lane(int lane) const {
  PlantState s;
  for (int i = 0; i < 3; ++i) {
    s.position_W_m[i] = position_W_m[i][lane];
    s.velocity_W_m_s[i] = velocity_W_m_s[i][lane];
    s.rate_B_rad_s[i] = rate_B_rad_s[i][lane];
  }
  for (int i = 0; i < 4; ++i) {
    s.attitude_WB[i] = attitude_WB[i][lane];
    s.rotor_speed_rad_s[i] = rotor_speed_rad_s[i][lane];
  }
  return s;
}

void LaneStates::SetLane(int lane, const PlantState& s) {
  for (int i = 0; i < 3; ++i) {
    position_W_m[i][lane] = s.position_W_m[i];
    velocity_W_m_s[i][lane] = s.velocity_W_m_s[i];
    rate_B_rad_s[i][lane] = s.rate_B_rad_s[i];
  }
  for (int i = 0; i < 4; ++i) {
    attitude_WB[i][lane] = s.attitude_WB[i];
    rotor_speed_rad_s[i][lane] = s.rotor_speed_rad_s[i];
  }
}

PlantState PlantLanes::LaneState(int lane) const { return states_.Lane(lane); }

Eigen::Vector4d PlantLanes::DelayedCommand(int lane) const { return command_history_[lane].Newer(); }

void PlantLanes::Step(const double (&speed_command_rad_s)[4][kLanes], const Disturbance* disturbances) {
  // The per-lane, branchy part (delay line, motor lag), as Plant::Step.
  alignas(64) double speed_start[4][kLanes], speed_half[4][kLanes], speed_end[4][kLanes];
  for (int v = 0; v < kLanes; ++v) {
    const MotorModel& motor = airframes_[v]->motor;
    const MotorTiming& timing = motor_timing_[v];
    CommandDelayLine& line = command_history_[v];
    const Eigen::Vector4d command(speed_command_rad_s[0][v], speed_command_rad_s[1][v], speed_command_rad_s[2][v],
                                  speed_command_rad_s[3][v]);
    line.Push(command.cwiseMax(motor.speed_min_rad_s).cwiseMin(motor.speed_max_rad_s));
    const Eigen::Vector4d& newer = line.Newer();
    const Eigen::Vector4d& older = timing.delay_fraction() > 0.0 ? line.Older() : newer;
    for (int i = 0; i < 4; ++i) {
      timing.StageSpeeds(states_.rotor_speed_rad_s[i][v], older[i], newer[i], speed_start[i][v], speed_half[i][v],
                         speed_end[i][v]);
    }
    const Disturbance disturbance = disturbances != nullptr ? disturbances[v] : Disturbance{};
    for (int i = 0; i < 3; ++i) {
      wind_velocity_W_m_s_[i][v] = disturbance.wind_velocity_W_m_s[i];
      external_acceleration_[i][v] = disturbance.force_W_N[i] / mass_kg_[v];
      torque_B_Nm_[i][v] = disturbance.torque_B_Nm[i];
    }
  }
  IntegrateLanes(speed_start, speed_half, speed_end);
}

// The laws of core/rigid_body.hpp for each lane: its constants and state gathered from the [..][lane] arrays,
// its results scattered back (the vectoriser keeps the lanes side by side).
[[gnu::always_inline]] inline void PlantLanes::Forcing(const double (&speed)[4][kLanes], LaneForcing& f) const {
  for (int v = 0; v < kLanes; ++v) {
    const double lane_speed[4] = {speed[0][v], speed[1][v], speed[2][v], speed[3][v]};
    const double spin[4] = {spin_[0][v], spin_[1][v], spin_[2][v], spin_[3][v]};
    double rows[3][4];
    for (int k = 0; k < 3; ++k) {
      for (int i = 0; i < 4; ++i) rows[k][i] = torque_from_speed_squared_[k][i][v];
    }
    const double torque[3] = {torque_B_Nm_[0][v], torque_B_Nm_[1][v], torque_B_Nm_[2][v]};
    const RotorForcing lane = RotorForcingOf(lane_speed, spin, rows, torque, thrust_over_mass_[v], rotor_inertia_[v],
                                             inverse_four_hover_speed_[v]);
    f.specific_thrust_m_s2[v] = lane.specific_thrust_m_s2;
    for (int k = 0; k < 3; ++k) f.torque_B_Nm[k][v] = lane.torque_B_Nm[k];
    f.rotor_momentum[v] = lane.rotor_momentum;
    f.rotor_drag_scale[v] = lane.rotor_drag_scale;
  }
}

[[gnu::always_inline]] inline RotorForcing PlantLanes::LaneForcing::Lane(int v) const {
  return {.specific_thrust_m_s2 = specific_thrust_m_s2[v],
          .torque_B_Nm = {torque_B_Nm[0][v], torque_B_Nm[1][v], torque_B_Nm[2][v]},
          .rotor_momentum = rotor_momentum[v],
          .rotor_drag_scale = rotor_drag_scale[v]};
}

[[gnu::always_inline]] inline void PlantLanes::Derivative(const Lanes13& x, const LaneForcing& f, Lanes13& dx) const {
  for (int v = 0; v < kLanes; ++v) {
    double lane_x[13], lane_dx[13];
    for (int i = 0; i < 13; ++i) lane_x[i] = x[i][v];
    const double external[3] = {external_acceleration_[0][v], external_acceleration_[1][v],
                                external_acceleration_[2][v]};
    const double inertia[3] = {inertia_[0][v], inertia_[1][v], inertia_[2][v]};
    const double inverse_inertia[3] = {inverse_inertia_[0][v], inverse_inertia_[1][v], inverse_inertia_[2][v]};
    RigidBodyDerivative(lane_x, f.Lane(v), external, gravity_m_s2_[v], inertia, inverse_inertia, lane_dx);
    for (int i = 0; i < 13; ++i) dx[i][v] = lane_dx[i];
  }
  if (any_drag_) AddDrag(x, f, dx);
}

[[gnu::always_inline]] inline void PlantLanes::AddDrag(const Lanes13& x, const LaneForcing& f, Lanes13& dx) const {
  for (int v = 0; v < kLanes; ++v) {
    double lane_x[13], lane_dx[13];
    for (int i = 0; i < 13; ++i) lane_x[i] = x[i][v], lane_dx[i] = dx[i][v];
    const DragConstants drag{.mass_kg = mass_kg_[v], .linear_drag_xy_1_s = linear_drag_xy_1_s_[v],
                             .linear_drag_z_1_s = linear_drag_z_1_s_[v],
                             .quadratic_drag_N_per_m2_s2 = quadratic_drag_N_per_m2_s2_[v],
                             .centre_offset_m = centre_offset_m_[v]};
    const double wind[3] = {wind_velocity_W_m_s_[0][v], wind_velocity_W_m_s_[1][v], wind_velocity_W_m_s_[2][v]};
    const double inverse_inertia[3] = {inverse_inertia_[0][v], inverse_inertia_[1][v], inverse_inertia_[2][v]};
    quadtune::AddDrag(lane_x, f.Lane(v), drag, wind, inverse_inertia, lane_dx);
    // Only the lanes with drag take it (a select, so that the other lanes' bits stay as they are).
    const std::uint64_t on = drag_mask_[v];
    for (const int i : {3, 4, 5, 10, 11}) dx[i][v] = SelectBits(on, lane_dx[i], dx[i][v]);
  }
}

[[gnu::always_inline]] inline void PlantLanes::IntegrateLanesBody(const double (&speed_start)[4][kLanes],
                                                                 const double (&speed_half)[4][kLanes],
                                                                 const double (&speed_end)[4][kLanes]) {
  LaneForcing f_start, f_half, f_end;
  Forcing(speed_start, f_start);
  Forcing(speed_half, f_half);
  Forcing(speed_end, f_end);

  constexpr int n = 13;
  alignas(64) Lanes13 x, k1, k2, k3, k4, stage;
  for (int v = 0; v < kLanes; ++v) {
    for (int i = 0; i < 3; ++i) {
      x[i][v] = states_.position_W_m[i][v];
      x[3 + i][v] = states_.velocity_W_m_s[i][v];
      x[10 + i][v] = states_.rate_B_rad_s[i][v];
    }
    for (int i = 0; i < 4; ++i) x[6 + i][v] = states_.attitude_WB[i][v];
  }
  const double h = step_s_;
  Derivative(x, f_start, k1);
  for (int i = 0; i < n; ++i) {
    for (int v = 0; v < kLanes; ++v) stage[i][v] = x[i][v] + 0.5 * h * k1[i][v];
  }
  Derivative(stage, f_half, k2);
  for (int i = 0; i < n; ++i) {
    for (int v = 0; v < kLanes; ++v) stage[i][v] = x[i][v] + 0.5 * h * k2[i][v];
  }
  Derivative(stage, f_half, k3);
  for (int i = 0; i < n; ++i) {
    for (int v = 0; v < kLanes; ++v) stage[i][v] = x[i][v] + h * k3[i][v];
  }
  Derivative(stage, f_end, k4);
  const double sixth = h / 6.0;
  for (int i = 0; i < n; ++i) {
    for (int v = 0; v < kLanes; ++v) x[i][v] += sixth * (k1[i][v] + 2.0 * k2[i][v] + 2.0 * k3[i][v] + k4[i][v]);
  }
  for (int v = 0; v < kLanes; ++v) {
    const double inverse_norm =
        1.0 / std::sqrt(x[6][v] * x[6][v] + x[7][v] * x[7][v] + x[8][v] * x[8][v] + x[9][v] * x[9][v]);
    for (int i = 6; i < 10; ++i) x[i][v] *= inverse_norm;
  }
  for (int v = 0; v < kLanes; ++v) {
    for (int i = 0; i < 3; ++i) {
      states_.position_W_m[i][v] = x[i][v];
      states_.velocity_W_m_s[i][v] = x[3 + i][v];
      states_.rate_B_rad_s[i][v] = x[10 + i][v];
    }
    for (int i = 0; i < 4; ++i) {
      states_.attitude_WB[i][v] = x[6 + i][v];
      states_.rotor_speed_rad_s[i][v] = speed_end[i][v];
    }
  }
}

// The same body compiled for each instruction set (core/lane_isa.hpp), none with fused multiply-adds.
__attribute__((target("avx512f"))) void PlantLanes::IntegrateLanesAvx512(const LaneSpeeds& start,
                                                                        const LaneSpeeds& half,
                                                                        const LaneSpeeds& end) {
  IntegrateLanesBody(start, half, end);
}
__attribute__((target("avx2"))) void PlantLanes::IntegrateLanesAvx2(const LaneSpeeds& start, const LaneSpeeds& half,
                                                                   const LaneSpeeds& end) {
  IntegrateLanesBody(start, half, end);
}
void PlantLanes::IntegrateLanesBaseline(const LaneSpeeds& start, const LaneSpeeds& half, const LaneSpeeds& end) {
  IntegrateLanesBody(start, half, end);
}

void PlantLanes::IntegrateLanes(const LaneSpeeds& start, const LaneSpeeds& half, const LaneSpeeds& end) {
  switch (ActiveLaneIsa()) {
    case LaneIsa::kAvx512: IntegrateLanesAvx512(start, half, end); return;
    case LaneIsa::kAvx2: IntegrateLanesAvx2(start, half, end); return;
    case LaneIsa::kBaseline: IntegrateLanesBaseline(start, half, end); return;
  }
}

}  // namespace quadtune
