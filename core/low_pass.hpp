// The second-order Butterworth low-pass of PX4's math::LowPassFilter2p (bilinear transform with the
// cut-off prewarped, direct form II), the one filter of this kind in quadtune: the gyro low-pass of the
// simulated sensors (core/environment, IMU_GYRO_CUTOFF) and the D-term filter of PX4's rate law
// (core/px4_form_controller Px4RateLaw, IMU_DGYRO_CUTOFF).
#pragma once

#include <cmath>
#include <numbers>

namespace quadtune {

class LowPass2 {
 public:
  LowPass2() = default;  // passes its input through
  /// A cut-off of 0 or at/above half the sample rate disables it (passes through), as in PX4.
  LowPass2(double sample_rate_hz, double cutoff_hz) {
    if (!(cutoff_hz > 0.0) || cutoff_hz >= sample_rate_hz / 2.0) return;
    const double ohm = std::tan(std::numbers::pi * cutoff_hz / sample_rate_hz);
    const double c = 1.0 + 2.0 * std::cos(std::numbers::pi / 4.0) * ohm + ohm * ohm;
    b0_ = ohm * ohm / c;
    b1_ = 2.0 * b0_;
    b2_ = b0_;
    a1_ = 2.0 * (ohm * ohm - 1.0) / c;
    a2_ = (1.0 - 2.0 * std::cos(std::numbers::pi / 4.0) * ohm + ohm * ohm) / c;
  }
  double Apply(double x) {
    const double d0 = x - d1_ * a1_ - d2_ * a2_;
    const double y = d0 * b0_ + d1_ * b1_ + d2_ * b2_;
    d2_ = d1_;
    d1_ = d0;
    return y;
  }
  /// The steady state at `value` (unit DC gain: b0 + b1 + b2 = 1 + a1 + a2).
  void Reset(double value) { d1_ = d2_ = value / (1.0 + a1_ + a2_); }

 private:
  double b0_ = 1, b1_ = 0, b2_ = 0, a1_ = 0, a2_ = 0, d1_ = 0, d2_ = 0;
};

}  // namespace quadtune
