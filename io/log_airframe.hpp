// What a flight log's parameters say about the airframe: the rotor layout (PX4 CA_ROTOR<i>_PX/PY/PZ/KM;
// ArduPilot FRAME_CLASS/FRAME_TYPE), the hover throttle (MPC_THR_HOVER, MOT_THST_HOVER) and the gyro
// and D-term filter cut-offs (IMU_GYRO_CUTOFF, IMU_DGYRO_CUTOFF, INS_GYRO_FILTER, ATC_RAT_*_FLTD,
// Betaflight gyro_lpf*/dterm_lpf*), and a draft airframe file with the rest marked as to be filled.
// A log never gives the mass, the inertia or the rotor constants: `quadtune identify` and a scale do.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "io/logs/flight_log.hpp"

namespace quadtune {

struct RotorHint {
  std::string name;
  std::optional<std::array<double, 3>> position_m;  ///< body FLU; unset: only the direction is known
  double azimuth_deg = 0.0;  ///< direction from the nose, counter-clockwise seen from above (FLU)
  int spin_direction = 1;    ///< +1 ccw, −1 cw seen from above (the airframe file's `spin`)
  std::string source;        ///< the parameters it comes from
};

struct LogAirframeHints {
  std::string firmware;  ///< "px4", "ardupilot", "betaflight" or "" (not recognised)
  std::string frame;     ///< e.g. "ArduPilot FRAME_CLASS 1 (quad), FRAME_TYPE 1 (X)"
  std::vector<RotorHint> rotors;
  std::optional<double> hover_throttle;  ///< [0, 1]
  std::string hover_throttle_parameter;
  /// name → value [Hz] of every filter cut-off found, in the log's own names.
  std::vector<std::pair<std::string, double>> filter_cutoffs_hz;
  std::vector<std::string> notes;  ///< what could not be determined, and why
};

/// The hints of a log's parameters (and, for blackbox CSV, its header lines in `info`).
[[nodiscard]] LogAirframeHints AirframeHintsFromLog(const logs::LogSummary& summary);

/// A draft airframe file: what the log determines as values (with the parameter they come from), the
/// rest as `null` with "TO FILL" comments saying how to get it. `quadtune simulate` refuses it until
/// every null is filled, naming the first one.
[[nodiscard]] std::string AirframeDraftYaml(const LogAirframeHints& hints, const std::string& log_name);

}  // namespace quadtune
