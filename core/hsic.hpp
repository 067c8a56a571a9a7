// HSIC-PID: the "humanoid intelligent" rule-based rate loop of DCLIPID (paper Eqs. 16–18, as
// resolved in docs/controllers.md §3.3). One instance per body axis; input e = ω_sp − ω [rad/s], output a desired
// angular acceleration [rad/s²]. Incremental: every mode changes u(t−1) by some Δu, then clamps.
#pragma once

#include <array>
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace quadtune {

/// Which rule table maps the characteristic states λ to the control modes γ.
enum class HsicPreset {
  kCanonical,     ///< λ4 → γ3 (extremum kick), λ5 → γ1 (hold), as in the source expert-PID rules (default)
  kPaperLiteral,  ///< λ4 → γ1, λ5 → γ3, exactly as printed in the paper
};

struct HsicParams {
  double kp = 20.0;       ///< [1/s]
  double ki = 2.0;        ///< [1/s²]
  double kd = 0.0;        ///< [1]
  double k1 = 2.0;        ///< gain amplification, > 1
  double k2 = 0.5;        ///< inhibition, 0 < k2 < 1
  double error_small_rad_s = 0.5;  ///< M_min: |e| ≤ M_min is a "small" error [rad/s]
  double error_large_rad_s = 5.0;  ///< M_max: |e| ≥ M_max is a "large" error [rad/s]
  double output_limit_rad_s2 = 200.0;  ///< u_max
  HsicPreset preset = HsicPreset::kCanonical;
};

/// The seven characteristic states λ1..λ7 (index 0..6).
enum class HsicState : std::uint8_t { k1 = 0, k2, k3, k4, k5, k6, k7 };
/// The six control modes γ1..γ6 (index 0..5).
enum class HsicMode : std::uint8_t { kHold = 0, kIncrementalPi, kStrongExtremum, kInhibitedExtremum,
                                     kIncrementalPid, kAmplifiedPid };

/// The mode a preset assigns to a state (the strategy table θ).
HsicMode ModeForState(HsicState state, HsicPreset preset);

/// One step of the HSIC-PID rule (paper Eqs. 16–18, docs/controllers.md §3.3) with its memory passed in,
/// shared by Hsic and the SIMD lanes (core/cascade_lanes) so that both do the same operations. Every mode's
/// increment is computed and the state's is selected (no branches: the lanes vectorise it).
///   memory: u the output, e1 = e(t−1), e2 = e(t−2), de1 = Δe(t−1), extremum = the last local extremum e_m
/// Returns the characteristic state λ as its index 0..6 (λ1..λ7).
[[gnu::always_inline]] inline int HsicStep(const HsicParams& p, double dt_s, double e, double& u, double& e1,
                                           double& e2, double& de1, double& extremum) {
  const double de = e - e1;
  const double d2e = e - 2.0 * e1 + e2;
  const double magnitude = std::fabs(e);
  const bool at_extremum = de * de1 < 0.0;  // slope changed sign: e(t−1) was a local extremum
  extremum = at_extremum ? e1 : extremum;
  // Characteristic state λ (Eq. 16): bands with priority small > large > mid (A25); |e| growing or constant.
  const bool large = magnitude >= p.error_large_rad_s;
  const bool growing = e * de > 0.0 || de == 0.0;
  const int lambda = magnitude <= p.error_small_rad_s ? 0
                     : growing                       ? (large ? 1 : 2)
                     : large                         ? (at_extremum ? 3 : 4)
                                                     : (at_extremum ? 5 : 6);
  // Control modes γ (Eq. 17), γ5/γ6 as the incremental PID (A19); the preset puts γ3 on λ4 or λ5.
  const double pi_increment = p.kp * de + p.ki * dt_s * e;
  const double pid_increment = p.kp * de + p.ki * dt_s * e + (p.kd / dt_s) * d2e;
  const double strong = p.k1 * p.kp * extremum, inhibited = p.k2 * p.kp * extremum;
  const double amplified = p.k1 * pid_increment;
  const bool strong_mode = p.preset == HsicPreset::kCanonical ? lambda == 3 : lambda == 4;
  const double du = lambda == 0    ? pi_increment
                    : lambda == 1  ? amplified
                    : lambda == 2  ? pid_increment
                    : strong_mode  ? strong
                    : lambda == 5  ? inhibited
                                   : 0.0;  // γ1, hold
  u = std::clamp(u + du, -p.output_limit_rad_s2, p.output_limit_rad_s2);
  e2 = e1;
  e1 = e;
  de1 = de;
  return lambda;
}

class Hsic {
 public:
  Hsic() = default;
  Hsic(const HsicParams& params, double dt_s);

  double Update(double error_rad_s);
  void Reset();

  [[nodiscard]] HsicState last_state() const { return last_state_; }
  [[nodiscard]] HsicMode last_mode() const { return last_mode_; }
  /// How many updates each λ1..λ7 was active since Reset().
  [[nodiscard]] const std::array<std::uint64_t, 7>& state_counts() const { return state_counts_; }

 private:
  HsicParams p_{};
  double dt_s_ = 1e-3;
  double u_ = 0.0;
  double e1_ = 0.0, e2_ = 0.0;  // e(t−1), e(t−2)
  double de1_ = 0.0;           // Δe(t−1)
  double extremum_ = 0.0;      // e_m: the last local extremum of e
  HsicState last_state_ = HsicState::k1;
  HsicMode last_mode_ = HsicMode::kIncrementalPi;
  std::array<std::uint64_t, 7> state_counts_{};
};

}  // namespace quadtune
