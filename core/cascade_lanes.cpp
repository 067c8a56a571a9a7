#include "core/cascade_lanes.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/elementary_functions.hpp"
#include "core/lane_isa.hpp"

namespace quadtune {
namespace {

// Each `for (v ...)` loop is over the lanes; GCC vectorises them (core/CMakeLists.txt: this file is compiled
// without fused multiply-adds, sqrt errno or FP traps, none of which changes a value).

// ZYX Euler angles of each lane, as EulerFromQuaternion (core/control_common).
struct EulerLanes {
  alignas(64) double roll[kLanes], pitch[kLanes], yaw[kLanes];
  alignas(64) double sin_roll[kLanes], cos_roll[kLanes], sin_pitch[kLanes], cos_pitch[kLanes];
  alignas(64) double sin_yaw[kLanes], cos_yaw[kLanes];
};

[[gnu::always_inline]] inline void EulerFromQuaternionLanes(const double (&q)[4][kLanes], EulerLanes& e) {
  alignas(64) double r11[kLanes], r21[kLanes], r32[kLanes], r33[kLanes];
  for (int v = 0; v < kLanes; ++v) {
    const EulerRotationElements r = EulerElementsFromQuaternion(q[0][v], q[1][v], q[2][v], q[3][v]);
    r11[v] = r.r11, r21[v] = r.r21, r32[v] = r.r32, r33[v] = r.r33;
    e.sin_pitch[v] = r.sin_pitch, e.cos_pitch[v] = r.cos_pitch;
    const EulerSinCos sc = EulerSinCosFromElements(r);  // replaced below in gimbal lock
    e.sin_roll[v] = sc.sin_roll, e.cos_roll[v] = sc.cos_roll, e.sin_yaw[v] = sc.sin_yaw, e.cos_yaw[v] = sc.cos_yaw;
  }
  Atan2Lanes<kLanes>(r32, r33, e.roll);
  Atan2Lanes<kLanes>(e.sin_pitch, e.cos_pitch, e.pitch);
  Atan2Lanes<kLanes>(r21, r11, e.yaw);
  for (int v = 0; v < kLanes; ++v) {
    if (e.cos_pitch[v] > kGimbalLockCosPitch) continue;
    const EulerAngles a = EulerFromQuaternion(Eigen::Vector4d(q[0][v], q[1][v], q[2][v], q[3][v]));
    e.sin_roll[v] = a.sin_roll, e.cos_roll[v] = a.cos_roll, e.sin_yaw[v] = a.sin_yaw, e.cos_yaw[v] = a.cos_yaw;
  }
}

}  // namespace

void CascadeLanes::PidLanes::Configure(const Pid& pid) {
  gains = pid.gains();
  limits = pid.limits();
  dt_s = pid.dt_s();
  inverse_dt = pid.inverse_dt();
  alpha = pid.alpha();
}

[[gnu::always_inline]] inline void CascadeLanes::PidLanes::Update(const double (&setpoint)[kLanes],
                                                                  const double (&measurement)[kLanes], bool first,
                                                                  double (&output)[kLanes]) {
  if (first) for (int v = 0; v < kLanes; ++v) previous_measurement[v] = measurement[v];
  for (int v = 0; v < kLanes; ++v) {
    // + 0.0: the (zero) loop injection CascadeController adds to the output, which turns −0 into +0.
    output[v] = PidStep(gains, limits, dt_s, inverse_dt, alpha, integral[v], derivative[v], previous_measurement[v],
                        setpoint[v], measurement[v]) +
                0.0;
  }
}

void CascadeLanes::PidLanes::ClearLane(int lane) { integral[lane] = derivative[lane] = previous_measurement[lane] = 0.0; }

// Tanh of each lane, as Tanh (core/elementary_functions): vectorised below |x| = 0.625, libm's exp above.
[[gnu::always_inline]] inline void CascadeLanes::OuterLaw::Apply(int axis, const double (&error)[kLanes],
                                                                 double (&output)[kLanes]) const {
  const double k = gain[axis], v_max = limit[axis];
  if (!saturated) {
    for (int v = 0; v < kLanes; ++v) output[v] = k * error[v];
    return;
  }
  alignas(64) double x[kLanes], tanh_x[kLanes];
  for (int v = 0; v < kLanes; ++v) x[v] = k * error[v] / v_max;
  TanhLanes<kLanes>(x, tanh_x);
  for (int v = 0; v < kLanes; ++v) output[v] = v_max * tanh_x[v];
}

// Hsic::Update for every lane: the one HsicStep (core/hsic.hpp) per lane, which selects instead of branching.
[[gnu::always_inline]] inline void CascadeLanes::HsicLanes::Update(const double (&error)[kLanes], double (&output)[kLanes]) {
  alignas(64) int state[kLanes];
  const HsicParams p = params;  // a local copy: the stores to the lane memory cannot alias it
  const double step_s = dt_s;
  for (int v = 0; v < kLanes; ++v) {
    state[v] = HsicStep(p, step_s, error[v], u[v], e1[v], e2[v], de1[v], extremum[v]);
    output[v] = u[v] + 0.0;  // + the zero loop injection, as DclipidController adds it
  }
  for (int v = 0; v < kLanes; ++v) ++state_counts[v][static_cast<std::size_t>(state[v])];
}

void CascadeLanes::HsicLanes::ClearLane(int lane) {
  u[lane] = e1[lane] = e2[lane] = de1[lane] = extremum[lane] = 0.0;
  state_counts[lane].fill(0);
}

CascadeLanes::CascadeLanes(const Airframe& controller_model, const LoopRates& rates, const VelocityLoopParams& velocity)
    : rates_(rates), tilt_limit_rad_(velocity.tilt_limit_rad), schedule_(rates) {
  if (velocity.thrust_form != ThrustForm::kPaperEq20) {
    throw std::invalid_argument("CascadeLanes: velocity_pid.thrust_form must be paper_eq20, not " +
                                std::string(ThrustFormName(velocity.thrust_form)));
  }
  const double dt_velocity = 1.0 / rates.position_hz;
  const PidGains* velocity_gains[] = {&velocity.x, &velocity.y, &velocity.z};
  for (int i = 0; i < 3; ++i) velocity_pid_[i].Configure(Pid(*velocity_gains[i], velocity.limits, dt_velocity));
  for (int lane = 0; lane < kLanes; ++lane) SetLaneAirframe(lane, controller_model);
}

CascadeLanes::CascadeLanes(const Airframe& controller_model, const CascadeParams& params)
    : CascadeLanes(controller_model, (ValidateFields(params), params.loop_rates_hz), params.velocity) {
  position_law_ = {.gain = params.position_p_1_s, .limit = Eigen::Vector3d::Ones(), .saturated = false};
  attitude_law_ = {.gain = params.attitude_p_1_s, .limit = Eigen::Vector3d::Ones(), .saturated = false};
  const PidGains* rate_gains[] = {&params.rate_roll, &params.rate_pitch, &params.rate_yaw};
  for (int i = 0; i < 3; ++i) rate_pid_[i].Configure(Pid(*rate_gains[i], params.rate_limits, 1.0 / rates_.rate_hz));
  Reset();
}

CascadeLanes::CascadeLanes(const Airframe& controller_model, const DclipidParams& params)
    : CascadeLanes(controller_model, (params.Validate(), params.loop_rates_hz), params.velocity) {
  position_law_ = {.gain = params.position_gain_1_s, .limit = params.position_speed_limit_m_s, .saturated = true};
  attitude_law_ = {.gain = params.attitude_gain_1_s, .limit = params.attitude_rate_limit_rad_s, .saturated = true};
  for (int i = 0; i < 3; ++i) hsic_[i] = HsicLanes{.params = params.Hsic(i), .dt_s = 1.0 / rates_.rate_hz};
  Reset();
}

std::array<std::array<std::uint64_t, 7>, 3> CascadeLanes::HsicStateCounts(int lane) const {
  std::array<std::array<std::uint64_t, 7>, 3> counts{};
  for (int axis = 0; axis < 3; ++axis) {
    if (hsic_[axis]) counts[axis] = hsic_[axis]->state_counts[lane];
  }
  return counts;
}

void CascadeLanes::SetLaneAirframe(int lane, const Airframe& a) {
  airframes_[lane] = &a;
  const Mixer& mixer = mixers_[lane].emplace(a);
  mass_kg_[lane] = a.mass_kg;
  gravity_m_s2_[lane] = a.gravity_m_s2;
  max_thrust_N_[lane] = a.MaxTotalThrust_N();
  for (int i = 0; i < 3; ++i) inertia_kg_m2_[i][lane] = a.inertia_kg_m2[i];
  rotor_inertia_kg_m2_[lane] = a.rotor_inertia_kg_m2;
  for (int r = 0; r < 4; ++r) spin_[r][lane] = a.rotors[r].spin_direction;
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) inverse_mixer_[c][r][lane] = mixer.inverse()(r, c);
  }
  speed_squared_min_[lane] = mixer.speed_squared_min();
  speed_squared_max_[lane] = mixer.speed_squared_max();
}

void CascadeLanes::Reset() {
  tick_ = 0;
  velocity_first_ = rate_first_ = true;
  for (int lane = 0; lane < kLanes; ++lane) ParkLane(lane);
}

void CascadeLanes::ParkLane(int lane) {
  for (int i = 0; i < 3; ++i) {
    velocity_pid_[i].ClearLane(lane);
    rate_pid_[i].ClearLane(lane);
    if (hsic_[i]) hsic_[i]->ClearLane(lane);
    rate_sp_B_rad_s_[i][lane] = 0.0;
  }
  thrust_N_[lane] = roll_sp_rad_[lane] = pitch_sp_rad_[lane] = 0.0;
  for (int r = 0; r < 4; ++r) last_command_rad_s_[r][lane] = airframes_[lane]->HoverSpeed();
}

// The attitude loop, and the position and velocity loops when due (CascadeController::Update's and
// DclipidController::Update's outer part, thrust_form paper_eq20): the position law, the velocity PIDs,
// ThrustAndTiltFromAcceleration, AttitudeError, the attitude law, BodyRatesFromEulerRates.
[[gnu::always_inline]] inline void CascadeLanes::Attitude(const LaneStates& s, const Setpoint (&sp)[kLanes], bool position_due) {
  EulerLanes e;
  EulerFromQuaternionLanes(s.attitude_WB, e);
  if (position_due) {
    alignas(64) double velocity_sp[3][kLanes], u[3][kLanes];
    for (int a = 0; a < 3; ++a) {
      alignas(64) double error[kLanes];
      for (int v = 0; v < kLanes; ++v) error[v] = sp[v].position_W_m[a] - s.position_W_m[a][v];
      position_law_.Apply(a, error, velocity_sp[a]);
    }
    for (int a = 0; a < 3; ++a) velocity_pid_[a].Update(velocity_sp[a], s.velocity_W_m_s[a], velocity_first_, u[a]);
    velocity_first_ = false;
    const double tilt_limit = tilt_limit_rad_;
    alignas(64) double forward[kLanes], lateral[kLanes], vertical[kLanes], horizontal[kLanes];
    for (int v = 0; v < kLanes; ++v) {
      const double g = gravity_m_s2_[v];
      thrust_N_[v] = AltitudePriorityThrustN(mass_kg_[v], g, u[2][v], e.cos_roll[v], e.cos_pitch[v], max_thrust_N_[v]);
      // TiltOfThrustAxis of (u_x, u_y, u_z + g); its atan2s below, on all lanes at once.
      const ThrustAxisInYawFrame axis = ThrustAxisInYawFrameOf(u[0][v], u[1][v], u[2][v] + g, e.sin_yaw[v], e.cos_yaw[v]);
      forward[v] = axis.forward, lateral[v] = axis.lateral, vertical[v] = axis.vertical;
      horizontal[v] = axis.forward_vertical;
    }
    Atan2Lanes<kLanes>(forward, vertical, pitch_sp_rad_);
    Atan2Lanes<kLanes>(lateral, horizontal, roll_sp_rad_);
    for (int v = 0; v < kLanes; ++v) {
      pitch_sp_rad_[v] = std::clamp(pitch_sp_rad_[v], -tilt_limit, tilt_limit);
      roll_sp_rad_[v] = std::clamp(roll_sp_rad_[v], -tilt_limit, tilt_limit);
    }
  }
  alignas(64) double error[3][kLanes], euler_rate[3][kLanes];
  for (int v = 0; v < kLanes; ++v) {
    error[0][v] = roll_sp_rad_[v] - e.roll[v];
    error[1][v] = pitch_sp_rad_[v] - e.pitch[v];
    error[2][v] = sp[v].yaw_rad - e.yaw[v];
  }
  for (int v = 0; v < kLanes; ++v) {
    if (!(error[2][v] > -M_PI && error[2][v] <= M_PI)) error[2][v] = WrapAngle(error[2][v]);
  }
  for (int a = 0; a < 3; ++a) attitude_law_.Apply(a, error[a], euler_rate[a]);
  for (int v = 0; v < kLanes; ++v) {
    const BodyRateElements w = BodyRatesFromEulerRateElements(e.sin_roll[v], e.cos_roll[v], e.sin_pitch[v],
                                                              e.cos_pitch[v], euler_rate[0][v], euler_rate[1][v],
                                                              euler_rate[2][v]);
    rate_sp_B_rad_s_[0][v] = w.p, rate_sp_B_rad_s_[1][v] = w.q, rate_sp_B_rad_s_[2][v] = w.r;
  }
}

// Corrected Eq. 20 (TorqueFromAngularAcceleration with the last command's gyroscopic term) and
// Mixer::Allocate: the exact inverse where it fits the speed limits, Mixer::Allocate itself where not.
[[gnu::always_inline]] inline void CascadeLanes::Actuate(const LaneStates& s, double (&command)[4][kLanes]) {
  alignas(64) double u[3][kLanes];
  for (int a = 0; a < 3; ++a) {
    if (hsic_[a]) {
      alignas(64) double error[kLanes];
      for (int v = 0; v < kLanes; ++v) error[v] = rate_sp_B_rad_s_[a][v] - s.rate_B_rad_s[a][v];
      hsic_[a]->Update(error, u[a]);
    } else {
      rate_pid_[a].Update(rate_sp_B_rad_s_[a], s.rate_B_rad_s[a], rate_first_, u[a]);
    }
  }
  rate_first_ = false;
  alignas(64) double torque[3][kLanes], squared[4][kLanes];
  alignas(64) bool fits[kLanes];
  for (int v = 0; v < kLanes; ++v) {
    double net_speed = 0.0;
    for (int r = 0; r < 4; ++r) net_speed += spin_[r][v] * last_command_rad_s_[r][v];
    const double h = rotor_inertia_kg_m2_[v] * net_speed;
    const TorqueElements t = TorqueFromAngularAccelerationElements(
        inertia_kg_m2_[0][v], inertia_kg_m2_[1][v], inertia_kg_m2_[2][v], s.rate_B_rad_s[0][v], s.rate_B_rad_s[1][v],
        s.rate_B_rad_s[2][v], u[0][v], u[1][v], u[2][v], h);
    torque[0][v] = t.x, torque[1][v] = t.y, torque[2][v] = t.z;
    bool in_range = true;
    for (int i = 0; i < 4; ++i) {
      const double thrust_part = inverse_mixer_[0][i][v] * thrust_N_[v];
      const double roll_pitch = inverse_mixer_[1][i][v] * torque[0][v] + inverse_mixer_[2][i][v] * torque[1][v];
      squared[i][v] = thrust_part + roll_pitch + inverse_mixer_[3][i][v] * torque[2][v];
      in_range = in_range & (squared[i][v] >= speed_squared_min_[v]) & (squared[i][v] <= speed_squared_max_[v]);
    }
    fits[v] = in_range;
  }
  for (int i = 0; i < 4; ++i) {
    for (int v = 0; v < kLanes; ++v) last_command_rad_s_[i][v] = std::sqrt(squared[i][v]);
  }
  for (int v = 0; v < kLanes; ++v) {
    if (fits[v]) continue;
    const Eigen::Vector4d speed =
        mixers_[v]->Allocate({thrust_N_[v], Eigen::Vector3d(torque[0][v], torque[1][v], torque[2][v])});
    for (int i = 0; i < 4; ++i) last_command_rad_s_[i][v] = speed[i];
  }
  for (int i = 0; i < 4; ++i) {
    for (int v = 0; v < kLanes; ++v) command[i][v] = last_command_rad_s_[i][v];
  }
}

[[gnu::always_inline]] inline void CascadeLanes::UpdateBody(const LaneStates& measured,
                                                            const Setpoint (&setpoints)[kLanes],
                                                            double (&command_rad_s)[4][kLanes]) {
  if (schedule_.AttitudeDue(tick_)) Attitude(measured, setpoints, schedule_.PositionDue(tick_));
  Actuate(measured, command_rad_s);
  ++tick_;
}

// The same body compiled for each instruction set (core/lane_isa.hpp), none with fused multiply-adds.
__attribute__((target("avx512f"))) void CascadeLanes::UpdateAvx512(const LaneStates& measured,
                                                                  const Setpoint (&setpoints)[kLanes],
                                                                  double (&command_rad_s)[4][kLanes]) {
  UpdateBody(measured, setpoints, command_rad_s);
}
__attribute__((target("avx2"))) void CascadeLanes::UpdateAvx2(const LaneStates& measured,
                                                             const Setpoint (&setpoints)[kLanes],
                                                             double (&command_rad_s)[4][kLanes]) {
  UpdateBody(measured, setpoints, command_rad_s);
}
void CascadeLanes::UpdateBaseline(const LaneStates& measured, const Setpoint (&setpoints)[kLanes],
                                  double (&command_rad_s)[4][kLanes]) {
  UpdateBody(measured, setpoints, command_rad_s);
}

void CascadeLanes::Update(const LaneStates& measured, const Setpoint (&setpoints)[kLanes],
                          double (&command_rad_s)[4][kLanes]) {
  switch (ActiveLaneIsa()) {
    case LaneIsa::kAvx512: UpdateAvx512(measured, setpoints, command_rad_s); return;
    case LaneIsa::kAvx2: UpdateAvx2(measured, setpoints, command_rad_s); return;
    case LaneIsa::kBaseline: UpdateBaseline(measured, setpoints, command_rad_s); return;
  }
}

}  // namespace quadtune
