// Motor logs for `quadtune identify`: RCbenchmark/Tyto thrust-stand CSV exports (recognised by their
// header) and any CSV by column mapping, converted to SI (seconds, rad/s) and the throttle Γ ∈ [0, 1].
//
// Command mapping onto Γ (what the motor model's throttle map Ω = k·Γ + p is written in):
//   pwm_us       Γ = (µs − 1000) / 1000        1000 µs = zero throttle, 2000 µs = full (not clipped)
//   dshot        Γ = (value − 48) / 1999       48 = zero throttle, 2047 = full; 0 = disarmed (motor not
//                                              driven), 1–47 are DShot special commands (also not driven)
//   normalized   Γ = value                     0..1
// Speed: rpm × 2π/60; erpm × 2π/60 / (poles / 2); rad_s as is. Time: s, ms (× 1e-3), us (× 1e-6).
// A unit not given is read from the header ("Time (s)", "(rad/s)", "(µs)", "_us", "_rpm", ...) or,
// for the command, recognised from the range of its values; every such guess is reported in `notes`.
//
// Physical limits (optimize/motor_steps.hpp): a sample kept (inside --start/--end) with a rotor speed
// beyond ±1e5 rad/s (±954 930 rpm) or a command whose throttle Γ lies outside [−1, 2] (PWM 0..3000 µs,
// DShot up to 4046, normalised −1..2) is a logging glitch and refused, naming its line and column (its
// log time in a ULog or DataFlash log): one such sample gave a fit with RMSE inf and a slope of −3.8e305.
// A column serves one role only (the time, one motor's command or one motor's speed).
//
// CSV traps handled (../shared/data/motor-logs/PROVENANCE.md): UTF-8 byte-order mark, non-ASCII
// headers, empty cells (a sample with an empty cell in a needed column is skipped), a trailing empty
// column, `#` comment lines anywhere, uneven sampling, CRLF line ends, quoted cells.
// Errors are InputError (one line, FILE:LINE[:COLUMN]) for the file and UsageError for the options.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "optimize/motor_steps.hpp"

namespace quadtune {

/// The longest CSV motor log read (512 MiB: hours of a thrust stand at 1 kHz are tens of MB).
inline constexpr std::size_t kMaxMotorLogBytes = std::size_t{512} << 20;

/// What to read (the command line's options). Empty strings mean "the format's default / guess".
struct MotorLogRequest {
  std::string format = "auto";  ///< auto | rcbenchmark | csv
  std::string time_column;
  std::vector<std::string> command_columns;  ///< one per motor
  std::vector<std::string> speed_columns;    ///< one per motor, in the same order
  std::string time_unit;     ///< s | ms | us
  std::string command_unit;  ///< pwm_us | dshot | normalized
  std::string speed_unit;    ///< rpm | rad_s | erpm
  int poles = 0;             ///< motor poles (magnets), for erpm
  std::optional<int> motor;  ///< keep only this motor (0-based index into the column lists)
  std::optional<double> start_s, end_s;  ///< keep only samples with start ≤ t ≤ end [s, log time]
  /// A CSV log is read whole: a longer one (or an endless stream such as /dev/zero) is an InputError
  /// naming the file and this limit. Peak memory is about twice the file.
  std::size_t max_log_bytes = kMaxMotorLogBytes;
};

struct MotorLog {
  std::filesystem::path path;
  std::string format;  ///< "rcbenchmark" or "csv"
  std::string time_column, time_unit, command_unit, speed_unit;
  std::vector<std::string> command_columns, speed_columns;  ///< of the channels kept
  std::vector<MotorChannel> channels;
  int rows = 0;                    ///< data rows in the file
  std::vector<std::string> notes;  ///< guesses and skipped samples, for stderr
};

/// Reads and converts the log. Throws InputError / UsageError as described above.
MotorLog ReadMotorLog(const std::filesystem::path& path, const MotorLogRequest& request);

/// Γ for one command value; `driven` is set false for DShot 0–47.
double ThrottleFromCommand(double value, const std::string& unit, bool* driven);

/// "" when a sample keeps the physical limits above; else "expected …, found …" for the InputError that
/// names where the sample is. `logged` is the value as logged, in `unit` (`to_rad_s` rad/s per unit) or
/// in `command_unit`.
std::string RotorSpeedBeyondLimit(double logged, const std::string& unit, double to_rad_s);
std::string ThrottleBeyondLimit(double logged, const std::string& command_unit);

/// Throws UsageError unless `poles` is 0 (not given) or a magnet count: even and at least 2.
void CheckMotorPoles(int poles);

/// Raw command units per unit Γ (1000 for PWM µs, 1999 for DShot, 1 for normalised).
double CommandUnitsPerThrottle(const std::string& unit);

/// The throttle map's meaning in words, for reports and the motor file ("Γ = (DShot − 48)/1999").
std::string ThrottleMappingText(const std::string& unit);

}  // namespace quadtune
