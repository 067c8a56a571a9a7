#include "io/log_motors.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <optional>
#include <utility>

#include "io/input_error.hpp"
#include "io/number_text.hpp"

namespace quadtune {
namespace {

using logs::Topic;
using logs::TopicInfo;

std::string Hz(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", value);
  return text;
}

/// The refusal of a log whose rotor speed is too slow, with how to log it faster.
[[noreturn]] void ThrowTooSlow(const std::filesystem::path& path, const LogSeries& speed, double interval_s,
                               const std::string& how_to_log_faster) {
  throw InputError(path.string() + ": rotor speed " + speed.name + ": expected at least " + Hz(kMinRotorSpeedRateHz) +
                   " Hz (an interval of at most " + Hz(1e3 / kMinRotorSpeedRateHz) +
                   " ms, a few samples per motor time constant), found " + Hz(1.0 / interval_s) +
                   " Hz (median interval " + Hz(1e3 * interval_s) +
                   " ms): the motor time constant and delay cannot be resolved from this log. " + how_to_log_faster);
}

/// One channel: the command held onto the speed's sample times (samples before the first command, or
/// outside --start/--end, are left out); a sample beyond the physical limits (motor_log.hpp) is refused.
MotorChannel Align(const std::filesystem::path& path, const LogSeries& command, const LogSeries& speed,
                   double speed_to_rad_s, const std::string& command_unit, const MotorLogRequest& request) {
  MotorChannel channel;
  channel.name = speed.name;
  std::size_t c = 0;
  for (std::size_t i = 0; i < speed.time_s.size(); ++i) {
    const double t = speed.time_s[i];
    while (c + 1 < command.time_s.size() && command.time_s[c + 1] <= t) ++c;
    if (command.time_s.empty() || command.time_s[c] > t) continue;
    if ((request.start_s && t < *request.start_s) || (request.end_s && t > *request.end_s)) continue;
    if (!std::isfinite(speed.value[i])) continue;
    const double raw = command.value[c];
    bool driven = std::isfinite(raw);  // PX4: NaN = disarmed
    const double throttle = driven ? ThrottleFromCommand(raw, command_unit, &driven) : 0.0;
    for (const auto& [series, beyond] : {std::pair(&speed, RotorSpeedBeyondLimit(speed.value[i], "rpm", speed_to_rad_s)),
                                         std::pair(&command, driven ? ThrottleBeyondLimit(raw, command_unit) : "")}) {
      if (!beyond.empty()) throw InputError(path.string() + ": " + series->name + " at log time " + ShortestText(t) + " s: " + beyond);
    }
    channel.time_s.push_back(t);
    channel.throttle.push_back(throttle);
    channel.driven.push_back(driven);
    channel.speed_rad_s.push_back(speed.value[i] * speed_to_rad_s);
  }
  return channel;
}

constexpr double kRpmToRadPerS = 2.0 * std::numbers::pi / 60.0;

const char* const kPx4LogFaster =
    "On PX4 log ESC telemetry at a high rate: SDLOG_PROFILE bit 4 'high rate' (esc_status every 5 ms, "
    "actuator_motors at full rate; e.g. SDLOG_PROFILE = 17) with bidirectional DShot (DSHOT_BIDIR_EN = 1, "
    "MOT_POLE_COUNT set).";
const char* const kArduPilotLogFaster =
    "On ArduPilot ESC.RPM is logged as the ESC telemetry arrives: use bidirectional DShot (SERVO_BLH_BDMASK for "
    "the motor outputs, SERVO_BLH_POLES) so that it arrives with every output frame, and check the rate with "
    "'quadtune log info'.";

/// The ULog's motor commands: actuator_motors (normalised), else actuator_outputs (PWM µs), else none.
Topic UlogCommands(const std::filesystem::path& path, const logs::LogSummary& summary, FlightLogMotors& found) {
  if (FindLogTopic(summary, "actuator_motors", 0)) {
    found.command_unit = "normalized";
    found.notes.push_back("command: actuator_motors.control[i], the normalised thrust command before PX4's thrust "
                          "curve (THR_MDL_FAC) is inverted; NaN = disarmed");
    return logs::ReadLogTopic(path, "actuator_motors", 0);
  }
  if (FindLogTopic(summary, "actuator_outputs", 0)) {
    found.command_unit = "pwm_us";
    const std::optional<double> lo = LogParameter(summary, "PWM_MAIN_MIN"), hi = LogParameter(summary, "PWM_MAIN_MAX");
    found.notes.push_back("command: actuator_outputs.output[i] as PWM us (PWM_MAIN_MIN/MAX " +
                          (lo && hi ? ShortestText(*lo) + "/" + ShortestText(*hi) : std::string("not in the log")) +
                          "; the throttle map absorbs the range)");
    return logs::ReadLogTopic(path, "actuator_outputs", 0);
  }
  return {};
}

/// The motor an ESC slot drives: esc[k].actuator_function − 101 (Motor1 = 101), else the slot.
int UlogSlotMotor(const Topic& esc, int slot) {
  const std::vector<double>* f = esc.Column("esc[" + std::to_string(slot) + "].actuator_function");
  if (f && !f->empty()) {
    const int function = static_cast<int>(f->back());
    if (function >= 101 && function <= 112) return function - 101;
  }
  return slot;
}

FlightLogMotors UlogMotors(const std::filesystem::path& path, const logs::LogSummary& summary) {
  if (!FindLogTopic(summary, "esc_status", 0)) {
    throw InputError(path.string() + ": expected rotor speeds (topic esc_status, ESC telemetry), found no esc_status "
                     "rows in this log. " + kPx4LogFaster);
  }
  const Topic esc = logs::ReadLogTopic(path, "esc_status", 0);
  FlightLogMotors found;
  const Topic commands = UlogCommands(path, summary, found);
  int count = 0;
  if (const std::vector<double>* c = esc.Column("esc_count"); c && !c->empty()) {
    count = WholeInt(*std::max_element(c->begin(), c->end())).value_or(0);  // a logged 1e30 is no count
  }
  for (int slot = 0; slot < std::min(count, 8); ++slot) {
    const int motor = UlogSlotMotor(esc, slot);
    const std::string command = (found.command_unit == "normalized" ? "control[" : "output[") + std::to_string(motor) + "]";
    FlightLogMotor m{motor, TopicSeries(commands, command), TopicSeries(esc, "esc[" + std::to_string(slot) + "].esc_rpm")};
    if (!m.speed_rpm.value.empty()) found.motors.push_back(std::move(m));
  }
  if (found.motors.empty()) {
    throw InputError(path.string() + ": esc_status: expected ESC reports (esc_count > 0 with esc[k].esc_rpm), found " +
                     std::to_string(count) + " ESCs");
  }
  return found;
}

/// The RCOU output that drives `motor`: n with SERVO<n>_FUNCTION = 33 + motor, else motor + 1.
int DataflashMotorOutput(const logs::LogSummary& summary, int motor) {
  int output = motor + 1;
  for (int n = 1; n <= 32; ++n) {
    const std::optional<double> function = LogParameter(summary, "SERVO" + std::to_string(n) + "_FUNCTION");
    if (function && WholeInt(*function) == 33 + motor) output = n;
  }
  return output;
}

FlightLogMotors DataflashMotors(const std::filesystem::path& path, const logs::LogSummary& summary) {
  FlightLogMotors found;
  Topic rcou;
  if (FindLogTopic(summary, "RCOU", 0)) {
    rcou = logs::ReadLogTopic(path, "RCOU", 0);
    found.command_unit = "pwm_us";
    found.notes.push_back("command: RCOU.C<n> as PWM us, output n from SERVO<n>_FUNCTION (motor k = function 33 + k)");
  }
  for (const TopicInfo& t : summary.topics) {
    if (t.name != "ESC" || t.rows == 0) continue;
    const Topic esc = logs::ReadLogTopic(path, "ESC", t.instance);
    FlightLogMotor m{t.instance, TopicSeries(rcou, "C" + std::to_string(DataflashMotorOutput(summary, t.instance))),
                     TopicSeries(esc, "RPM")};
    if (!m.speed_rpm.value.empty()) found.motors.push_back(std::move(m));
  }
  if (found.motors.empty()) {
    throw InputError(path.string() + ": expected rotor speeds (message ESC, ESC telemetry), found none in this log. " +
                     kArduPilotLogFaster);
  }
  return found;
}

/// The motors with both a command and a speed, as MotorLog channels need them.
std::vector<FlightLogMotor> CommandedMotors(const std::filesystem::path& path, logs::LogFormat format,
                                            const FlightLogMotors& found) {
  if (found.command_unit.empty()) {
    throw InputError(path.string() + (format == logs::LogFormat::kUlog
                                          ? ": expected motor commands (topic actuator_motors or actuator_outputs), "
                                            "found neither in this log"
                                          : ": expected motor outputs (message RCOU), found none in this log"));
  }
  std::vector<FlightLogMotor> motors;
  for (const FlightLogMotor& m : found.motors) {
    if (!m.command.value.empty()) motors.push_back(m);
  }
  if (motors.empty()) {
    throw InputError(path.string() + ": " + found.motors.front().speed_rpm.name +
                     ": expected a motor command for the ESCs with rotor speeds, found none");
  }
  return motors;
}

}  // namespace

FlightLogMotors ReadFlightLogMotorSeries(const std::filesystem::path& path, logs::LogFormat format,
                                         const logs::LogSummary& summary) {
  return format == logs::LogFormat::kUlog ? UlogMotors(path, summary) : DataflashMotors(path, summary);
}

double CheckRotorSpeedRate(const std::filesystem::path& path, logs::LogFormat format, const LogSeries& speed) {
  const double interval_s = MedianIntervalS(speed.time_s);
  if (!(interval_s <= 1.0 / kMinRotorSpeedRateHz)) {
    ThrowTooSlow(path, speed, interval_s, format == logs::LogFormat::kUlog ? kPx4LogFaster : kArduPilotLogFaster);
  }
  return interval_s;
}

MotorLog ReadFlightLogMotors(const std::filesystem::path& path, logs::LogFormat format, const MotorLogRequest& request) {
  if (!request.time_column.empty() || !request.command_columns.empty() || !request.speed_columns.empty()) {
    throw UsageError("--time/--command/--speed: name CSV columns; a " + std::string(logs::LogFormatName(format)) +
                     " log's motor commands and rotor speeds are found by their topics");
  }
  const logs::LogSummary summary = logs::ReadLogSummary(path);
  MotorLog log;
  log.path = path;
  log.format = std::string(logs::LogFormatName(format));
  log.time_unit = "s";
  log.speed_unit = "rpm";
  for (const std::string& w : summary.warnings) log.notes.push_back(w);
  const FlightLogMotors found = ReadFlightLogMotorSeries(path, format, summary);
  log.command_unit = found.command_unit;
  std::vector<FlightLogMotor> motors = CommandedMotors(path, format, found);
  for (const std::string& note : found.notes) log.notes.push_back(note);
  if (request.motor) {
    if (*request.motor < 0 || *request.motor >= static_cast<int>(motors.size())) {
      throw UsageError("--motor: expected an index 0.." + std::to_string(motors.size() - 1) + " of the log's " +
                       std::to_string(motors.size()) + " motors, found " + std::to_string(*request.motor));
    }
    motors = {motors[static_cast<std::size_t>(*request.motor)]};
  }
  for (const FlightLogMotor& m : motors) {
    CheckRotorSpeedRate(path, format, m.speed_rpm);
    MotorChannel channel = Align(path, m.command, m.speed_rpm, kRpmToRadPerS, log.command_unit, request);
    if (channel.time_s.size() < 2) {
      throw InputError(path.string() + ": " + m.speed_rpm.name + ": expected at least two samples with a command" +
                       (request.start_s || request.end_s ? " within --start/--end" : "") + ", found " +
                       std::to_string(channel.time_s.size()));
    }
    log.command_columns.push_back(m.command.name);
    log.speed_columns.push_back(m.speed_rpm.name);
    log.rows = std::max(log.rows, static_cast<int>(m.speed_rpm.time_s.size()));
    log.channels.push_back(std::move(channel));
  }
  log.time_column = format == logs::LogFormat::kUlog ? "timestamp" : "TimeUS";
  return log;
}

}  // namespace quadtune
