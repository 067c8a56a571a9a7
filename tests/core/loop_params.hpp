// Controller parameters that isolate one loop, for the analytic loop checks of tests/analysis (margins)
// and tests/cost (inner-loop steps).
#pragma once

#include "core/cascade_controller.hpp"

namespace quadtune::test {

/// Rate P only on roll (Kp [1/s], no I, no D), the roll attitude loop open: the roll rate loop is the
/// rate P on ω = u/s alone.
inline CascadeParams RateLoopAlone(double kp) {
  CascadeParams p;
  p.rate_roll = {.kp = kp, .ki = 0.0, .kd = 0.0};
  p.attitude_p_1_s.x() = 0.0;
  return p;
}

}  // namespace quadtune::test
