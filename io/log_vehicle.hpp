// A flight log as a VehicleLog (optimize/vehicle_identification.hpp) for `quadtune identify --vehicle --log`:
// gyro, accelerometer and the four rotor speeds in SI units on one uniform timeline, and each motor's
// command as the motor model's throttle Γ ∈ [0, 1].
//
//   blackbox CSV  the shared INDIflight extracts (time_s, gyro_{x,y,z}_rad_s, acc_{x,y,z}_m_s2,
//                 motorN_dshot, omegaN_rad_s) and blackbox_decode's CSV (gyroADC[0..2] in deg/s,
//                 accSmooth[0..2] in counts of the header's acc_1G (or in g, m/s/s with --unit-acceleration),
//                 eRPM[0..3] as eRPM/100 with the motor's poles, motor[0..3]); one row is one sample, and the
//                 rows must be uniformly sampled (io/logs/blackbox_csv.hpp finds the motor columns);
//   PX4 ULog      sensor_combined (gyro_rad, accelerometer_m_s2) or vehicle_angular_velocity (xyz, no
//                 accelerometer); esc_status.esc[k].esc_rpm; actuator_motors.control[i] (else
//                 actuator_outputs.output[i]);
//   DataFlash     IMU (GyrX/Y/Z, AccX/Y/Z); ESC[instance].RPM; RCOU.C<n>.
// ULog and DataFlash (io/log_motors.hpp for the ESC-to-motor mapping): rotor speeds logged slower than
// kMinRotorSpeedRateHz are refused with the rate found and how to log faster, as `identify --log` refuses
// them; otherwise gyro, accelerometer and rotor speeds are interpolated linearly and the throttle held
// (zero-order) onto a uniform timeline at the rotor-speed rate over the span all of them cover.
//
// Axes: the identification works in any right-handed axes, the airframe it produces is FLU (z up: the
// accelerometer reads about +g on z standing level). An accelerometer whose median z over the first
// samples is negative (FRD, as PX4 and ArduPilot log) is turned to FLU by 180° about x (y → −y, z → −z for
// gyro and accelerometer); the rotor order stays the log's. Every such decision is one line of `notes`.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "optimize/vehicle_identification.hpp"

namespace quadtune {

struct VehicleLogRequest {
  /// Motor poles (magnets) for eRPM columns (Betaflight eRPM[i] is eRPM/100; io/logs/blackbox_csv.hpp);
  /// 0: the header's motor_poles line if the CSV carries one.
  int motor_poles = 0;
  /// The PT1 cut-off of the logged gyro [Hz], 0 = none. < 0: from the log where it says (Betaflight header
  /// gyro_lowpass_hz / gyro_lpf1_static_hz, PX4 IMU_GYRO_CUTOFF, ArduPilot INS_GYRO_FILTER), else 0 with
  /// a note naming the option (--gyro-lowpass-hz).
  double gyro_lowpass_cutoff_hz = -1.0;
};

struct VehicleLogRead {
  VehicleLog log;
  /// Each motor's command on the motor model's throttle Γ (io/motor_log.hpp ThrottleFromCommand: DShot
  /// (v − 48)/1999, PWM (µs − 1000)/1000, normalised as is; not driven = 0), per sample; empty when the
  /// log has no commands.
  std::array<std::vector<double>, 4> throttle;
  std::string source;              ///< one line: the format and which columns/topics became which signal, with units
  std::vector<std::string> notes;  ///< assumptions (filter cut-off not in the log, axes converted, resampling), one line each
};

/// Reads the log at `path` (its format recognised by io/logs/log_file.hpp). Throws InputError, one line
/// naming the file and what was expected (a missing signal, fewer or more than 4 motors, a non-finite value
/// with its row, non-uniform sampling, rotor speeds logged too slowly), and UsageError for a bad option.
[[nodiscard]] VehicleLogRead ReadVehicleLog(const std::filesystem::path& path, const VehicleLogRequest& request);

}  // namespace quadtune
