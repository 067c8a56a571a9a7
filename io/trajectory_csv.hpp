// CSV trajectories: the writer for `simulate --out` and the reader of rotor-speed command logs for
// open-loop replay (`simulate --commands`).
//
// Written columns (one row per quadtune::Sample, every value printed like %.17g):
//   t_s, x_m, y_m, z_m, vx_m_s, vy_m_s, vz_m_s, qw, qx, qy, qz, roll_rad, pitch_rad, yaw_rad,
//   p_rad_s, q_rad_s, r_rad_s, x_sp_m, y_sp_m, z_sp_m, vx_sp_m_s, vy_sp_m_s, vz_sp_m_s,
//   roll_sp_rad, pitch_sp_rad, yaw_sp_rad, p_sp_rad_s, q_sp_rad_s, r_sp_rad_s,
//   cmd1_rad_s..cmd4_rad_s (command issued at t), w1_rad_s..w4_rad_s (actual rotor speeds)
// Position and velocity in the world frame (ENU), body rates in FLU, ZYX Euler angles.
// A setpoint the run does not have is an EMPTY cell (MATLAB readtable reads NaN): every setpoint
// column in replays, the velocity and body-rate setpoints of the pid family (it has no such loops).
#pragma once

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/simulator.hpp"

namespace quadtune {

/// The header line of a written trajectory (no newline).
std::string TrajectoryHeader();

/// Which setpoint columns the run has values for.
struct SetpointColumns {
  bool position = true;
  bool velocity = true;
  bool attitude = true;
  bool rate = true;
  static SetpointColumns None() { return {false, false, false, false}; }
};

class TrajectoryCsvWriter {
 public:
  /// Writes the header to `out` now.
  TrajectoryCsvWriter(std::ostream& out, SetpointColumns columns);
  void Write(const Sample& sample);
  [[nodiscard]] long rows() const { return rows_; }

 private:
  std::ostream& out_;
  SetpointColumns columns_;
  long rows_ = 0;
  std::string line_;
};

/// Rotor-speed commands to replay, one per physics step.
struct CommandLog {
  std::vector<Eigen::Vector4d> commands_rad_s;  ///< or normalised throttles Γ ∈ [0, 1] when `throttle`
  bool throttle = false;      ///< the file gave thr1..thr4 (for the airframe's throttle map Ω = k·Γ + p)
  double step_s = 0.0;        ///< the uniform time step of the t_s column (the replay's physics step)
  double start_time_s = 0.0;  ///< t_s of the first row (the replay's time starts at 0)
};

/// Reads t_s and cmd1_rad_s..cmd4_rad_s by header name (other columns are ignored, so a written
/// trajectory or the golden file replays directly), or, for throttle-commanded airframes, t_s and
/// thr1..thr4 (normalised throttle in [0, 1]). Checks: every cell a number, at least two rows,
/// t_s strictly uniform (within 0.1 % of a step). Throws InputError naming FILE:LINE[:COLUMN].
CommandLog ReadCommandCsv(const std::filesystem::path& path);

}  // namespace quadtune
