#include "cost/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>

namespace quadtune {
namespace {
constexpr double kNaN = NAN;
constexpr double kBand = 0.02;
}  // namespace

StepMeter::StepMeter(double initial, double target)
    : initial_(initial), target_(target), change_(target - initial), t10_(kNaN), t90_(kNaN), t100_(kNaN),
      z_max_(-INFINITY) {}

void StepMeter::Add(double t, double y) {
  const double z = (y - initial_) / change_;
  const double e = std::fabs(target_ - y);
  if (count_ == 0) {
    t0_ = t;
  } else {
    // First upward crossings, interpolated between the samples.
    auto crossing = [&](double level, double& at) {
      if (std::isnan(at) && z >= level) at = z_prev_ >= level ? t_prev_ : t_prev_ + (level - z_prev_) / (z - z_prev_) * (t - t_prev_);
    };
    crossing(0.1, t10_);
    crossing(0.9, t90_);
    crossing(1.0, t100_);
    // Local extremum at the previous sample.
    if (count_ >= 2) {
      const bool is_max = z_prev_ > z_prev2_ && z_prev_ >= z;
      const bool is_min = z_prev_ < z_prev2_ && z_prev_ <= z;
      if (is_max && z_prev_ > 1.0 + kBand) ++m_.oscillation_count;
      if ((is_max || is_min) && std::fabs(z_prev_ - 1.0) > kBand) ++m_.extrema_outside_band;
    }
    const double dt = t - t_prev_;  // trapezoidal integrals
    m_.iae_m_s += 0.5 * (e_prev_ + e) * dt;
    m_.ise_m2_s += 0.5 * (e_prev_ * e_prev_ + e * e) * dt;
    m_.itae_m_s2 += 0.5 * ((t_prev_ - t0_) * e_prev_ + (t - t0_) * e) * dt;
  }
  if (count_ == 0 && z >= 0.1) t10_ = t;
  if (count_ == 0 && z >= 0.9) t90_ = t;
  if (count_ == 0 && z >= 1.0) t100_ = t;
  const bool outside = std::fabs(z - 1.0) > kBand;
  if (!outside && (outside_ || count_ == 0)) settled_since_ = t - t0_;
  outside_ = outside;
  z_max_ = std::max(z_max_, z);
  m_.final_error_m = e;
  z_prev2_ = z_prev_;
  z_prev_ = z;
  e_prev_ = e;
  t_prev_ = t;
  ++count_;
}

StepMetrics StepMeter::Result() const {
  StepMetrics m = m_;
  if (count_ == 0) {
    m.final_error_m = kNaN;
    m.overshoot_percent = kNaN;
  } else {
    m.overshoot_percent = std::max(0.0, (z_max_ - 1.0) * 100.0);
  }
  m.rise_time_s = t90_ - t10_;
  m.first_crossing_time_s = t100_ - t0_;
  m.settling_time_s = (count_ == 0 || outside_) ? kNaN : settled_since_;
  return m;
}

StepMetrics ComputeStepMetrics(const std::vector<double>& t, const std::vector<double>& y, double initial,
                               double target) {
  StepMeter meter(initial, target);
  for (std::size_t i = 0; i < t.size(); ++i) meter.Add(t[i], y[i]);
  return meter.Result();
}

SineMeter::SineMeter(double centre, double amplitude, double omega, double start, double end, double max_lag)
    : centre_(centre), amplitude_(amplitude), omega_(omega), start_(start), end_(end), max_lag_(max_lag) {}

void SineMeter::Add(double t, double y) {
  if (InWindow(t)) AddInWindow(y, std::sin(omega_ * t), std::cos(omega_ * t));
}

void SineMeter::AddInWindow(double y, double s, double c) {
  sum_sin_ += (y - centre_) * s;
  sum_cos_ += (y - centre_) * c;
  max_error_ = std::max(max_error_, std::fabs(centre_ + amplitude_ * s - y));
  ++count_;
}

SineMetrics SineMeter::Result() const {
  if (count_ == 0) return {kNaN, kNaN};
  // Σ (y − c)·A sin(ω(t − L)) = A (S cos ωL − C sin ωL) = A·R·cos(ωL + φ), R = |(S, C)|, φ = atan2(C, S):
  // maximal at ωL = −φ (mod 2π). Outside [0, max_lag] the best lag is the better end point.
  const double phi = std::atan2(sum_cos_, sum_sin_);
  double lag = std::fmod(-phi + 2.0 * std::numbers::pi, 2.0 * std::numbers::pi) / omega_;
  if (lag > max_lag_) {
    auto correlation = [&](double L) { return sum_sin_ * std::cos(omega_ * L) - sum_cos_ * std::sin(omega_ * L); };
    lag = correlation(max_lag_) > correlation(0.0) ? max_lag_ : 0.0;
  }
  return {lag, max_error_};
}

Window WholePeriodWindow(double omega, double duration_s) {
  const double period = 2.0 * std::numbers::pi / omega;
  const double periods = std::floor((duration_s - period) / period + 1e-9);
  return {period, period + std::max(periods, 0.0) * period};
}

void ArrivalMeter::Add(double t, double distance) {
  if (distance < radius_m_) {
    if (!inside_) {
      inside_ = true;
      since_s_ = t;
      max_ = sum_ = 0.0;
      count_ = 0;
    }
    max_ = std::max(max_, distance);
    sum_ += distance;
    ++count_;
  } else {
    inside_ = false;
  }
}

ArrivalMetrics ArrivalMeter::Result() const {
  if (!inside_) return {kNaN, kNaN, kNaN};
  return {since_s_, max_, sum_ / static_cast<double>(count_)};
}

}  // namespace quadtune
