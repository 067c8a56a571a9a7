// Motor commands and rotor speeds from a binary flight log, for `quadtune identify --log`:
//   PX4 ULog      actuator_motors.control[i] (normalised thrust command; NaN = disarmed), else
//                 actuator_outputs.output[i] (PWM µs), against esc_status.esc[k].esc_rpm, the ESC slot
//                 mapped to its motor by esc[k].actuator_function − 101 (docs/logs.md §4.4);
//   DataFlash     RCOU.C<n> (PWM µs; n from SERVO<n>_FUNCTION = 33 + motor, else n = motor + 1) against
//                 ESC[instance].RPM.
// The command is held (zero-order) onto the speed samples' times, as the ESC holds it. A log whose
// rotor speed is logged too slowly to resolve the motor lag is refused with the rate found, the rate
// needed and how to log faster on that firmware: fitting it would fit noise.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "io/log_series.hpp"
#include "io/logs/log_file.hpp"
#include "io/motor_log.hpp"

namespace quadtune {

/// The slowest rotor-speed logging identify accepts: a 10 ms interval puts a few samples on a motor
/// time constant of 20-50 ms (a delay below it is then still not resolved).
inline constexpr double kMinRotorSpeedRateHz = 100.0;

/// Reads a ULog or DataFlash log as a MotorLog. Throws InputError (one line) for a log without motor
/// commands or rotor speeds, or with rotor speeds slower than kMinRotorSpeedRateHz, and UsageError
/// for options that do not apply (column names).
[[nodiscard]] MotorLog ReadFlightLogMotors(const std::filesystem::path& path, logs::LogFormat format,
                                           const MotorLogRequest& request);

/// One motor of a ULog or DataFlash log as logged (what ReadFlightLogMotors and log_vehicle.hpp build on).
struct FlightLogMotor {
  int motor = 0;          ///< 0-based motor index (the ESC slot's actuator function, or the ESC instance)
  LogSeries command;      ///< in FlightLogMotors::command_unit; empty when the log has none for this motor
  LogSeries speed_rpm;    ///< the ESC's rotor speed [rpm]
};

struct FlightLogMotors {
  std::vector<FlightLogMotor> motors;  ///< every ESC that reports a speed, in slot (instance) order
  std::string command_unit;            ///< "normalized" or "pwm_us"; "" when the log has no motor commands
  std::vector<std::string> notes;      ///< which topics the commands come from, one line each
};

/// The motors of a ULog (esc_status.esc[k].esc_rpm, the slot mapped to its motor by actuator_function −
/// 101; actuator_motors.control[motor], else actuator_outputs.output[motor]) or a DataFlash log
/// (ESC[instance].RPM; RCOU.C<n>, n from SERVO<n>_FUNCTION = 33 + motor). Throws InputError naming the
/// file when the log has no rotor speeds, with how to log them on that firmware.
[[nodiscard]] FlightLogMotors ReadFlightLogMotorSeries(const std::filesystem::path& path, logs::LogFormat format,
                                                       const logs::LogSummary& summary);

/// The median interval [s] of a rotor-speed series; throws InputError (one line: the rate found, the rate
/// needed and how to log faster on that firmware) when it is slower than kMinRotorSpeedRateHz.
double CheckRotorSpeedRate(const std::filesystem::path& path, logs::LogFormat format, const LogSeries& speed);

}  // namespace quadtune
