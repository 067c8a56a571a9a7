// A run's position and setpoint sampled for plots (tune's and compare's figures, simulate --plot).
#pragma once

#include <array>
#include <vector>

namespace quadtune {

struct PositionSeries {
  std::vector<double> time_s;
  std::array<std::vector<double>, 3> position_W_m;
  std::array<std::vector<double>, 3> setpoint_W_m;  ///< empty in replays
};

}  // namespace quadtune
