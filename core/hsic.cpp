// Paper Eqs. 16–18 (Zhang et al. 2024), rule table resolved in docs/controllers.md §3.3 and docs/ambiguities.md A19–A25.
#include "core/hsic.hpp"

#include <algorithm>
#include <cmath>

namespace quadtune {

HsicMode ModeForState(HsicState state, HsicPreset preset) {
  using M = HsicMode;
  switch (state) {
    case HsicState::k1: return M::kIncrementalPi;
    case HsicState::k2: return M::kAmplifiedPid;
    case HsicState::k3: return M::kIncrementalPid;
    case HsicState::k4: return preset == HsicPreset::kCanonical ? M::kStrongExtremum : M::kHold;
    case HsicState::k5: return preset == HsicPreset::kCanonical ? M::kHold : M::kStrongExtremum;
    case HsicState::k6: return M::kInhibitedExtremum;
    case HsicState::k7: return M::kHold;
  }
  return M::kHold;
}

Hsic::Hsic(const HsicParams& params, double dt_s) : p_(params), dt_s_(dt_s) {}

void Hsic::Reset() {
  u_ = e1_ = e2_ = de1_ = extremum_ = 0.0;
  last_state_ = HsicState::k1;
  last_mode_ = HsicMode::kIncrementalPi;
  state_counts_.fill(0);
}

double Hsic::Update(double e) {
  const double de = e - e1_;
  const double d2e = e - 2.0 * e1_ + e2_;
  const double magnitude = std::fabs(e);
  const bool at_extremum = de * de1_ < 0.0;  // slope changed sign: e(t−1) was a local extremum
  if (at_extremum) extremum_ = e1_;

  // Characteristic state λ (Eq. 16): bands with priority small > large > mid (A25).
  HsicState state;
  const bool large = magnitude >= p_.error_large_rad_s;
  if (magnitude <= p_.error_small_rad_s) {
    state = HsicState::k1;
  } else if (e * de > 0.0 || de == 0.0) {  // |e| growing or constant
    state = large ? HsicState::k2 : HsicState::k3;
  } else if (large) {
    state = at_extremum ? HsicState::k4 : HsicState::k5;
  } else {
    state = at_extremum ? HsicState::k6 : HsicState::k7;
  }

  // Control modes γ (Eq. 17), γ5/γ6 as the incremental PID (A19).
  const HsicMode mode = ModeForState(state, p_.preset);
  const double pid_increment = p_.kp * de + p_.ki * dt_s_ * e + (p_.kd / dt_s_) * d2e;
  double du = 0.0;
  switch (mode) {
    case HsicMode::kHold: du = 0.0; break;
    case HsicMode::kIncrementalPi: du = p_.kp * de + p_.ki * dt_s_ * e; break;
    case HsicMode::kStrongExtremum: du = p_.k1 * p_.kp * extremum_; break;
    case HsicMode::kInhibitedExtremum: du = p_.k2 * p_.kp * extremum_; break;
    case HsicMode::kIncrementalPid: du = pid_increment; break;
    case HsicMode::kAmplifiedPid: du = p_.k1 * pid_increment; break;
  }
  u_ = std::clamp(u_ + du, -p_.output_limit_rad_s2, p_.output_limit_rad_s2);

  e2_ = e1_;
  e1_ = e;
  de1_ = de;
  last_state_ = state;
  last_mode_ = mode;
  ++state_counts_[static_cast<int>(state)];
  return u_;
}

}  // namespace quadtune
