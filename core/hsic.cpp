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
  const int lambda = HsicStep(p_, dt_s_, e, u_, e1_, e2_, de1_, extremum_);
  last_state_ = static_cast<HsicState>(lambda);
  last_mode_ = ModeForState(last_state_, p_.preset);
  ++state_counts_[static_cast<std::size_t>(lambda)];
  return u_;
}

}  // namespace quadtune
