// Residuals of the motor/ESC model against a logged stretch of rotor speed, as templated functors in
// the style of Ceres' curve_fitting.cc (no Ceres include: T is double or ceres::Jet).
//
// Model (the simulator's, core/plant.hpp; paper Eq. 2 with the throttle map of Eq. 3):
//   Ω̇ = (k·Γ(t − τ) + p − Ω) / T_m,   T_m = T_rise while Ω rises, T_fall while it falls.
// The logged command Γ is a zero-order hold (it holds from the sample where it appears until the next
// change), exactly as the plant treats its commands. Between command switches the equation is linear,
// so it is solved exactly, Ω(t + s) = c + (Ω(t) − c)·e^(−s/T_m), at the sample times and at the delayed
// switch times t_i + τ. The switch times move continuously with τ, so the residuals are continuous
// and piecewise smooth in τ and automatic differentiation sees ∂Ω/∂τ ≠ 0 (a delay that only rounds
// to whole samples would give a zero derivative).
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

namespace quadtune {

/// One stretch of a motor log, prepared for fitting. Times are relative to `origin_s` [s].
struct MotorSegment {
  double origin_s = 0.0;            ///< absolute log time of time_s = 0 [s]
  std::vector<double> time_s;       ///< sample times, non-decreasing [s]
  std::vector<double> speed_rad_s;  ///< measured rotor speed at time_s [rad/s]
  /// The command as a zero-order hold: `throttle_before` until change_time_s[0], change_throttle[i]
  /// from change_time_s[i] on. Changes start far enough before time_s[0] to cover any fitted delay.
  double throttle_before = 0.0;
  std::vector<double> change_time_s;
  std::vector<double> change_throttle;
  double weight = 1.0;  ///< residuals are multiplied by this (1/σ of the speed noise) [s/rad]
};

/// Loss applied to each whitened sample residual (not to the segment as a whole).
enum class RobustLoss { kNone, kHuber, kCauchy };

/// One step of the exact solution: from `speed` over `dt` under the constant target `target`.
template <typename T>
T AdvanceMotorSpeed(const T& speed, const T& target, const T& dt, const T& rise_s, const T& fall_s) {
  using std::exp;
  const T& time_constant = speed < target ? rise_s : fall_s;
  return target + (speed - target) * exp(-dt / time_constant);
}

/// The model speed at every sample of `s` (written to `speed_out[0 .. s.time_s.size())`), starting
/// from `initial_rad_s` at time_s[0], with throttle map Ω_cmd = slope·Γ + offset [rad/s].
template <typename T>
void SimulateMotorSegment(const MotorSegment& s, const T& rise_s, const T& fall_s, const T& delay_s,
                          const T& initial_rad_s, const T& slope, const T& offset, T* speed_out) {
  const std::size_t n = s.time_s.size();
  if (n == 0) return;
  const std::size_t changes = s.change_time_s.size();
  std::size_t next = 0;  // first command change not yet acting
  T target = slope * s.throttle_before + offset;
  while (next < changes && s.change_time_s[next] + delay_s <= s.time_s[0]) {
    target = slope * s.change_throttle[next] + offset;
    ++next;
  }
  T now = T(s.time_s[0]);
  T speed = initial_rad_s;
  speed_out[0] = speed;
  for (std::size_t j = 1; j < n; ++j) {
    const double t = s.time_s[j];
    while (next < changes && s.change_time_s[next] + delay_s <= t) {
      const T at = s.change_time_s[next] + delay_s;
      speed = AdvanceMotorSpeed(speed, target, T(at - now), rise_s, fall_s);
      now = at;
      target = slope * s.change_throttle[next] + offset;
      ++next;
    }
    speed = AdvanceMotorSpeed(speed, target, T(t - now), rise_s, fall_s);
    now = T(t);
    speed_out[j] = speed;
  }
}

/// r̃ with r̃² = ρ(r²) for the loss ρ of scale `scale` (the "square-root trick": a least-squares solver
/// minimising Σ r̃² minimises Σ ρ(r²), sample by sample). Huber: quadratic within ±scale, linear
/// beyond; Cauchy: ρ(s) = scale²·log(1 + s/scale²).
template <typename T>
T RobustResidual(const T& r, RobustLoss loss, double scale) {
  using std::abs;
  using std::log1p;
  using std::sqrt;
  switch (loss) {
    case RobustLoss::kNone:
      return r;
    case RobustLoss::kHuber: {
      const T magnitude = abs(r);
      if (magnitude <= scale) return r;
      const T shrunk = sqrt(2.0 * scale * magnitude - scale * scale);
      return r < 0.0 ? T(-shrunk) : shrunk;
    }
    case RobustLoss::kCauchy: {
      if (abs(r) < 1e-6 * scale) return r;  // sqrt(log1p(x)) has no derivative at 0; r̃ ≈ r there
      const T shrunk = scale * sqrt(log1p(r * r / (scale * scale)));
      return r < 0.0 ? T(-shrunk) : shrunk;
    }
  }
  return r;
}

/// Residuals of one segment: weight·(model − measured) per sample, robustified. The parameters are
/// scaled so that their effects on the residuals are of similar size (Ceres' covariance works on the
/// unscaled Jacobian): times in milliseconds, and the throttle map as the speeds it gives at two
/// reference throttles Γ_lo < Γ_hi (the command range of the step) instead of slope and offset:
///   k = (Ω_hi − Ω_lo) / (Γ_hi − Γ_lo),   p = Ω_lo − k·Γ_lo.
/// Parameter blocks: rise [T_rise, ms], fall [T_fall, ms] (ignored unless `separate_fall`), delay
/// [τ, ms], and either levels [Ω0, Ω_lo, Ω_hi; rad/s] (the segment's own local throttle map), or
/// initial [Ω0] and map [Ω_lo, Ω_hi] (a map shared between segments).
struct MotorSegmentResidual {
  const MotorSegment* segment = nullptr;
  double throttle_low = 0.0, throttle_high = 1.0;  ///< Γ_lo, Γ_hi of the map parameters
  bool separate_fall = false;
  RobustLoss loss = RobustLoss::kHuber;
  double loss_scale = 3.0;  ///< in whitened units (multiples of σ)

  template <typename T>
  bool operator()(const T* rise, const T* fall, const T* delay, const T* levels, T* residuals) const {
    return Evaluate(rise[0], separate_fall ? fall[0] : rise[0], delay[0], levels[0], levels[1], levels[2],
                    residuals);
  }
  template <typename T>
  bool operator()(const T* rise, const T* fall, const T* delay, const T* initial, const T* map,
                  T* residuals) const {
    return Evaluate(rise[0], separate_fall ? fall[0] : rise[0], delay[0], initial[0], map[0], map[1], residuals);
  }

 private:
  template <typename T>
  bool Evaluate(const T& rise_ms, const T& fall_ms, const T& delay_ms, const T& initial, const T& speed_low,
                const T& speed_high, T* residuals) const {
    if (!(rise_ms > 0.0) || !(fall_ms > 0.0)) return false;  // outside the model: Ceres shortens the step
    const MotorSegment& s = *segment;
    const T slope = (speed_high - speed_low) / (throttle_high - throttle_low);
    const T offset = speed_low - slope * throttle_low;
    SimulateMotorSegment(s, T(1e-3 * rise_ms), T(1e-3 * fall_ms), T(1e-3 * delay_ms), initial, slope, offset, residuals);
    for (std::size_t j = 0; j < s.time_s.size(); ++j) {
      residuals[j] = RobustResidual(T(s.weight * (residuals[j] - s.speed_rad_s[j])), loss, loss_scale);
    }
    return true;
  }
};

}  // namespace quadtune
