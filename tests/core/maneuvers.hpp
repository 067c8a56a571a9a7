// The open-loop command sequence of docs/golden.md §3, generated in code: Δ_k added to the hover speed
// at millisecond k. All segment boundaries are multiples of 4 ms.
#pragma once

#include <Eigen/Core>

namespace quadtune::test {

/// Δ_k (M1..M4) [rad/s] of the golden manoeuvre at integer millisecond k (0 ≤ k ≤ 3000).
inline Eigen::Vector4d GoldenCommandOffset(long k_ms) {
  const Eigen::Vector4d roll(-1, 1, 1, -1), pitch(1, -1, 1, -1), yaw(1, 1, -1, -1), all(1, 1, 1, 1);
  if (k_ms >= 2600) return -10.0 * all;
  if (k_ms >= 2200) return 20.0 * all;
  if (k_ms >= 1700) return 40.0 * yaw;
  if (k_ms >= 1400) return -15.0 * pitch;
  if (k_ms >= 1100) return 15.0 * pitch;
  if (k_ms >= 800) return -15.0 * roll;
  if (k_ms >= 500) return 15.0 * roll;
  return Eigen::Vector4d::Zero();
}

}  // namespace quadtune::test
