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

}  // namespace quadtune
