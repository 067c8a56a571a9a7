// atan2 for the controllers' hot path. libm's atan2 takes ~130 instructions per call here, and the
// paper-form controllers call it three times per step (a seventh of a cascade closed-loop step); this
// one takes about a quarter of that, and gives the same bits with any libm.
// Method: atan of min(|x|, |y|)/max(|x|, |y|) ∈ [0, 1] by Cephes' rational approximation (S. L. Moshier,
// Cephes Math Library, atan.c: range reduction at tan(3π/8) and 0.66, degree 4/5 in x², peak relative
// error 1.8e-16 in IEEE double), then the octant. tests/core/angle_math_test.cpp bounds it against
// std::atan2.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace quadtune {

namespace angle_math_detail {

/// atan(a) for a ∈ [0, 1].
inline double AtanUnit(double a) {
  constexpr double kPiOver4 = 7.85398163397448309616e-1;
  constexpr double kPiOver4Low = 3.061616997868382943065e-17;  // π/4 − kPiOver4
  double t = a, base = 0.0, low = 0.0;
  if (a > 0.66) {  // atan(a) = π/4 + atan((a − 1)/(a + 1)), |(a − 1)/(a + 1)| ≤ 0.205
    t = (a - 1.0) / (a + 1.0);
    base = kPiOver4;
    low = kPiOver4Low;
  }
  const double z = t * t;
  const double p = (((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z - 7.500855792314704667340e1) * z -
                    1.228866684490136173410e2) * z - 6.485021904942025371773e1;
  const double q = ((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z + 4.328810604912902668951e2) * z +
                    4.853903996359136964868e2) * z + 1.945506571482613964425e2;
  return base + (t * (z * p / q) + t + low);
}

}  // namespace angle_math_detail

/// atan2(y, x) ∈ [−π, π] within 2 ulp of std::atan2 (off the axes; on them, and for ±∞ and NaN, it is
/// std::atan2).
inline double Atan2(double y, double x) {
  constexpr double kPiOver2 = 1.57079632679489661923, kPiOver2Low = 6.123233995736766036e-17;
  constexpr double kPi = 3.14159265358979323846, kPiLow = 1.2246467991473532072e-16;
  const double ax = std::abs(x), ay = std::abs(y);
  const double big = std::max(ax, ay), small = std::min(ax, ay);
  // On an axis, at infinity or NaN: libm's answer (exact there, and these are rare in a flight).
  if (!(ax > 0.0) || !(ay > 0.0) || big == std::numeric_limits<double>::infinity()) return std::atan2(y, x);
  const double t = angle_math_detail::AtanUnit(small / big);  // the angle to the nearer axis
  double r = t;                                                 // |y| ≤ |x|, x > 0
  if (ay > ax) {
    r = x > 0.0 ? (kPiOver2 - t) + kPiOver2Low : (kPiOver2 + t) + kPiOver2Low;
  } else if (x < 0.0) {
    r = (kPi - t) + kPiLow;
  }
  return std::copysign(r, y);
}

}  // namespace quadtune
