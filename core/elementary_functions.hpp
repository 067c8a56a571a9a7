// atan2 and tanh for the controllers' hot path, each within 2 ulp of libm and the same bits with any
// libm. libm's atan2 takes ~160 instructions a call here (the paper-form controllers call it three times
// a step), its tanh ~77 (DCLIPID calls it six times a step); these take about 48 and 25-45.
// Method: Cephes (S. L. Moshier, Cephes Math Library): atan.c's rational approximation on [0, 0.66]
// with the reduction at 0.66 (peak relative error 1.8e-16), applied to min(|x|, |y|)/max(|x|, |y|),
// then the octant; tanh.c's rational approximation below |x| = 0.625 and 1 − 2/(e^{2|x|} + 1) above.
// tests/core/elementary_functions_test.cpp bounds both against libm.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace quadtune {

namespace elementary_detail {

inline constexpr double kPiOver4 = 7.85398163397448309616e-1;
inline constexpr double kPiOver4Low = 3.061616997868382943065e-17;  // π/4 − kPiOver4
inline constexpr double kPiOver2 = 1.57079632679489661923, kPiOver2Low = 6.123233995736766036e-17;
inline constexpr double kPi = 3.14159265358979323846, kPiLow = 1.2246467991473532072e-16;

/// base + atan(t) for |t| ≤ 0.66 (Cephes' rational approximation); `low` carries base's rounding error.
inline double AtanReduced(double t, double base, double low) {
  const double z = t * t;
  const double p = (((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z - 7.500855792314704667340e1) * z -
                    1.228866684490136173410e2) * z - 6.485021904942025371773e1;
  const double q = ((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z + 4.328810604912902668951e2) * z +
                    4.853903996359136964868e2) * z + 1.945506571482613964425e2;
  return base + (t * (z * p / q) + t + low);
}

/// atan(a) for a ∈ [0, 1].
inline double AtanUnit(double a) {
  // Above 0.66: atan(a) = π/4 + atan((a − 1)/(a + 1)), |(a − 1)/(a + 1)| ≤ 0.205.
  if (a > 0.66) return AtanReduced((a - 1.0) / (a + 1.0), kPiOver4, kPiOver4Low);
  return AtanReduced(a, 0.0, 0.0);
}

/// The angle of (|x|, |y|)-octant points from the angle t ∈ [0, π/4] to the nearer axis, before the sign
/// of y: above the diagonal |y| = |x| right (x > 0) or left of the y axis, and below it on the left.
inline double AngleAboveDiagonalRight(double t) { return (kPiOver2 - t) + kPiOver2Low; }
inline double AngleAboveDiagonalLeft(double t) { return (kPiOver2 + t) + kPiOver2Low; }
inline double AngleBelowDiagonalLeft(double t) { return (kPi - t) + kPiLow; }

/// Where Atan2 returns libm's answer: on an axis, at infinity or NaN (exact there, rare in a flight).
inline bool Atan2NeedsLibm(double ax, double ay) {
  return !(ax > 0.0) || !(ay > 0.0) || std::max(ax, ay) == std::numeric_limits<double>::infinity();
}

}  // namespace elementary_detail

/// atan2(y, x) ∈ [−π, π] within 2 ulp of std::atan2 (off the axes; on them, and for ±∞ and NaN, it is
/// std::atan2).
inline double Atan2(double y, double x) {
  using namespace elementary_detail;
  const double ax = std::abs(x), ay = std::abs(y);
  if (Atan2NeedsLibm(ax, ay)) return std::atan2(y, x);
  const double big = std::max(ax, ay), small = std::min(ax, ay);
  const double t = AtanUnit(small / big);  // the angle to the nearer axis
  double r = t;                            // |y| ≤ |x|, x > 0
  if (ay > ax) {
    r = x > 0.0 ? AngleAboveDiagonalRight(t) : AngleAboveDiagonalLeft(t);
  } else if (x < 0.0) {
    r = AngleBelowDiagonalLeft(t);
  }
  return std::copysign(r, y);
}

/// Atan2 of N pairs, out[i] = Atan2(y[i], x[i]) to the bit, written without branches (every candidate
/// computed, then selected) so that the loop vectorises; the rare pairs that need libm are redone one by
/// one afterwards.
template <int N>
inline void Atan2Lanes(const double* __restrict y, const double* __restrict x, double* __restrict out) {
  using namespace elementary_detail;
  for (int i = 0; i < N; ++i) {
    const double ax = std::abs(x[i]), ay = std::abs(y[i]);
    const double big = std::max(ax, ay), small = std::min(ax, ay);
    const double a = small / big, reduced = (a - 1.0) / (a + 1.0);
    const bool reduce = a > 0.66;
    const double t = AtanReduced(reduce ? reduced : a, reduce ? kPiOver4 : 0.0, reduce ? kPiOver4Low : 0.0);
    const double right = AngleAboveDiagonalRight(t), left = AngleAboveDiagonalLeft(t), below = AngleBelowDiagonalLeft(t);
    const double r = ay > ax ? (x[i] > 0.0 ? right : left) : (x[i] < 0.0 ? below : t);
    out[i] = std::copysign(r, y[i]);
  }
  for (int i = 0; i < N; ++i) {
    if (Atan2NeedsLibm(std::abs(x[i]), std::abs(y[i]))) out[i] = std::atan2(y[i], x[i]);
  }
}

namespace elementary_detail {
// tanh(x) for 1e-9 ≤ |x| < 0.625: x + x·z·P(z)/Q(z), z = x² (Cephes' rational form).
inline double TanhRational(double x) {
  const double z = x * x;
  const double p = (-9.64399179425052238628e-1 * z - 9.92877231001918586564e1) * z - 1.61468768441708447952e3;
  const double q = ((z + 1.12811678491632931402e2) * z + 2.23548839060100448583e3) * z + 4.84406305325125486048e3;
  return x + x * (z * p / q);
}
}  // namespace elementary_detail

/// tanh(x) within 2 ulp of std::tanh (for |x| ≥ 22, where it rounds to ±1, std::tanh itself); NaN in, NaN out.
inline double Tanh(double x) {
  const double a = std::abs(x);
  if (a >= 0.625) {
    if (!(a < 22.0)) return std::tanh(x);
    return std::copysign(1.0 - 2.0 / (std::exp(2.0 * a) + 1.0), x);  // ≥ 0.55: the subtraction costs < 1 ulp
  }
  if (a < 1e-9) return x;  // x³/3 is below half an ulp of x; keeps −0
  return elementary_detail::TanhRational(x);
}

/// Tanh of N values, out[i] = Tanh(x[i]) to the bit: the rational branch (|x| < 0.625) for every value
/// without branches, so that the loop vectorises, then the values that need libm's exp (or are NaN)
/// redone one by one.
template <int N>
inline void TanhLanes(const double* __restrict x, double* __restrict out) {
  for (int i = 0; i < N; ++i) {
    const double rational = elementary_detail::TanhRational(x[i]);
    out[i] = std::abs(x[i]) < 1e-9 ? x[i] : rational;
  }
  for (int i = 0; i < N; ++i) {
    if (!(std::abs(x[i]) < 0.625)) out[i] = Tanh(x[i]);
  }
}

}  // namespace quadtune
