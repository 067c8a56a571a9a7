// Betaflight blackbox logs as CSV: what `blackbox_decode` (betaflight/blackbox-tools src/blackbox_decode.c)
// writes, what Blackbox Explorer's "Export CSV" writes, and column extracts of such logs (the INDIflight
// extracts in shared/data: `time_s,time_us,motor[0..3],omegaUnfiltered[0..3],...` and
// `time_s,time_us,gyro_x_rad_s,...,motor0_dshot,...,omega0_rad_s,...`).
//
// blackbox_decode's CSV (writeMainCSVHeader, outputMainFrameFields): one header line of the main-frame
// field names joined by ", ", a field converted to a unit carrying it as " (unit)": by default
// `time (us)` (--unit-frame-time us|ms|s), `vbatLatest (V)`, `amperageLatest (A)`, `baroAlt (cm)`;
// gyroADC[] and accSmooth[] are raw unless --unit-rotation deg/s|rad/s, --unit-acceleration g|m/s2; the
// slow-frame fields follow (`flightModeFlags (flags)`, `stateFlags (flags)`, `failsafePhase (flags)` print
// as text such as `ANGLE_MODE|HORIZON_MODE`), cells are printf'd with "%3d" (leading spaces). motor[] is
// the raw motor output: the DShot value (0 stop, 48..2047 throttle, idle 48 + dshot_idle_value % of 1999,
// e.g. 158 at 5.5 %; drivers/dshot.c dshotInitEndpoints) or, for analog protocols, the pulse width in µs
// (~1000..2000). The raw log's header lines (`H motorOutput:158,2047`,
// `H motor_poles:14`, ...) are NOT in the CSV; lines of that form (or Blackbox Explorer's `"key","value"`
// lines) in front of the field names are read into LogSummary::info.
//
// eRPM[n]: Betaflight logs eRPM / 100, not eRPM. betaflight src/main/blackbox/blackbox.c: blackboxMainFields
// `// eRPM / 100` above the `eRPM` fields, and loadMainState() stores `erpm[i] = getDshotErpm(i)`;
// src/main/drivers/dshot.c: dshotDecodeErpmTelemetryValue() returns (60e6/100)/period_us = eRPM/100, and
// erpmToRpm() multiplies by ERPM_PER_LSB = 100 and divides by the pole pairs. So with P motor poles
//   rpm = eRPM[n] · 100 / (P/2),   rad/s = eRPM[n] · 100 · 2π/60 / (P/2).
#pragma once

#include <istream>
#include <string>
#include <string_view>
#include <vector>

#include "io/logs/flight_log.hpp"

namespace quadtune::logs {

/// True when `first_line` (the file's first line; a UTF-8 BOM, quotes and CR are allowed) is a blackbox
/// CSV header: `loopIteration` with a time column (`time (us)`, `time`, ...), or `time_s`/`time_us`
/// with motor columns (`motor[0]`, `motor0_dshot`), or the first line of a header preamble
/// (`H Product:Blackbox flight data recorder ...`, or its quoted Blackbox Explorer form).
bool LooksLikeBlackboxCsv(std::string_view first_line);

/// The whole file in one pass, keeping only the timestamps: format "blackbox-csv", one topic
/// "blackbox" whose fields are the columns (a unit in parentheses is cut off the name and kept in
/// `units`; `_rad_s`, `_m_s2`, `_dshot`, `_us`, `_s` name suffixes give the unit too), rows and time
/// span; info: sample interval and rate (median), the motor command unit chosen (DShot or PWM µs) and
/// why, header preamble lines; dropouts where an interval exceeds 5 median intervals.
LogSummary ReadBlackboxCsvSummary(std::istream& in, std::string_view file_name);

/// Every column as doubles (empty cells and text cells of `(flags)` columns are NaN). time_s is the
/// log clock in seconds: from `time (us)` / `time_us` / `time` (µs), `time (ms)`, `time (s)`, else `time_s`.
Topic ReadBlackboxCsvTopic(std::istream& in, std::string_view file_name);

/// Which columns hold the motor commands and the rotor speeds, index by index (command[i] and
/// speed[i] are motor i; speed is empty when the log has no speeds).
struct BlackboxMotorColumns {
  std::vector<std::string> command, speed;
  std::string speed_unit;    ///< "erpm_div100" (Betaflight eRPM[n]), "rad_s" or "rpm"; "" without speeds
  std::string command_unit;  ///< "dshot" or "pwm_us"; "" when neither the names nor the values tell
  std::vector<std::string> notes;  ///< one line each: what was chosen and why
};

/// Finds motor[i] / motorN_dshot and eRPM[i] / omegaUnfiltered[i] / omegaN_rad_s / omega[i] (unfiltered
/// speeds preferred). The command unit comes from the column's unit (the readers set "dshot" or "us"),
/// its name, or, with `optional_for_values`, the range of its values.
BlackboxMotorColumns FindBlackboxMotorColumns(const TopicInfo& info, const Topic* optional_for_values);

/// Rotor speed [rad/s] from a Betaflight `eRPM[n]` value (eRPM/100) and the motor's pole count
/// (Betaflight `motor_poles`, 14 by default): eRPM[n]·100·2π/60 / (poles/2).
double BlackboxErpmFieldToRadPerSecond(double erpm_div100, int motor_pole_count);

}  // namespace quadtune::logs
