#include "io/log_motors.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <optional>

#include "io/input_error.hpp"
#include "io/number_text.hpp"

namespace quadtune {
namespace {

using logs::Topic;
using logs::TopicInfo;

struct Series {
  std::string name;  ///< e.g. "esc_status.esc[0].esc_rpm"
  std::vector<double> time_s, value;
};

Series Column(const Topic& topic, const std::string& field) {
  Series s;
  s.name = topic.info.name + (topic.info.instance > 0 ? "[" + std::to_string(topic.info.instance) + "]" : "") + "." + field;
  const std::vector<double>* column = topic.Column(field);
  if (column) {
    s.time_s = topic.time_s;
    s.value = *column;
  }
  return s;
}

const TopicInfo* FindTopic(const logs::LogSummary& summary, const std::string& name, int instance) {
  for (const TopicInfo& t : summary.topics) {
    if (t.name == name && t.instance == instance && t.rows > 0) return &t;
  }
  return nullptr;
}

std::optional<double> Parameter(const logs::LogSummary& summary, const std::string& name) {
  for (const logs::Parameter& p : summary.parameters) {
    if (p.name == name) return p.value;
  }
  return std::nullopt;
}

double MedianIntervalS(const std::vector<double>& time_s) {
  std::vector<double> dt;
  for (std::size_t i = 1; i < time_s.size(); ++i) {
    if (time_s[i] > time_s[i - 1]) dt.push_back(time_s[i] - time_s[i - 1]);
  }
  if (dt.empty()) return INFINITY;
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  return dt[dt.size() / 2];
}

std::string Hz(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", value);
  return text;
}

/// The refusal of a log whose rotor speed is too slow, with how to log it faster.
[[noreturn]] void ThrowTooSlow(const std::filesystem::path& path, const Series& speed, double interval_s,
                               const std::string& how_to_log_faster) {
  throw InputError(path.string() + ": rotor speed " + speed.name + ": expected at least " + Hz(kMinRotorSpeedRateHz) +
                   " Hz (an interval of at most " + Hz(1e3 / kMinRotorSpeedRateHz) +
                   " ms, a few samples per motor time constant), found " + Hz(1.0 / interval_s) +
                   " Hz (median interval " + Hz(1e3 * interval_s) +
                   " ms): the motor time constant and delay cannot be resolved from this log. " + how_to_log_faster);
}

/// One channel: the command held onto the speed's sample times (samples before the first command, or
/// outside --start/--end, are left out).
MotorChannel Align(const Series& command, const Series& speed, double speed_to_rad_s, const std::string& command_unit,
                   const MotorLogRequest& request) {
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
    channel.time_s.push_back(t);
    channel.throttle.push_back(throttle);
    channel.driven.push_back(driven);
    channel.speed_rad_s.push_back(speed.value[i] * speed_to_rad_s);
  }
  return channel;
}

struct MotorPair {
  Series command, speed;
};

constexpr double kRpmToRadPerS = 2.0 * std::numbers::pi / 60.0;

const char* const kPx4LogFaster =
    "On PX4 log ESC telemetry at a high rate: SDLOG_PROFILE bit 4 'high rate' (esc_status every 5 ms, "
    "actuator_motors at full rate; e.g. SDLOG_PROFILE = 17) with bidirectional DShot (DSHOT_BIDIR_EN = 1, "
    "MOT_POLE_COUNT set).";
const char* const kArduPilotLogFaster =
    "On ArduPilot ESC.RPM is logged as the ESC telemetry arrives: use bidirectional DShot (SERVO_BLH_BDMASK for "
    "the motor outputs, SERVO_BLH_POLES) so that it arrives with every output frame, and check the rate with "
    "'quadtune log info'.";

std::vector<MotorPair> UlogMotors(const std::filesystem::path& path, const logs::LogSummary& summary,
                                  MotorLog& log) {
  const TopicInfo* esc = FindTopic(summary, "esc_status", 0);
  if (!esc) {
    throw InputError(path.string() + ": expected rotor speeds (topic esc_status, ESC telemetry), found no esc_status "
                     "rows in this log. " + kPx4LogFaster);
  }
  const Topic esc_topic = logs::ReadLogTopic(path, "esc_status", 0);
  const bool motors = FindTopic(summary, "actuator_motors", 0) != nullptr;
  const Topic commands = logs::ReadLogTopic(path, motors ? "actuator_motors" : "actuator_outputs", 0);
  log.command_unit = motors ? "normalized" : "pwm_us";
  if (motors) {
    log.notes.push_back("command: actuator_motors.control[i], the normalised thrust command before PX4's thrust "
                        "curve (THR_MDL_FAC) is inverted; NaN = disarmed");
  } else {
    const std::optional<double> lo = Parameter(summary, "PWM_MAIN_MIN"), hi = Parameter(summary, "PWM_MAIN_MAX");
    log.notes.push_back("command: actuator_outputs.output[i] as PWM us (PWM_MAIN_MIN/MAX " +
                        (lo && hi ? ShortestText(*lo) + "/" + ShortestText(*hi) : std::string("not in the log")) +
                        "; the throttle map absorbs the range)");
  }
  std::vector<MotorPair> pairs;
  int count = 0;
  if (const std::vector<double>* c = esc_topic.Column("esc_count"); c && !c->empty()) {
    count = static_cast<int>(*std::max_element(c->begin(), c->end()));
  }
  for (int slot = 0; slot < std::min(count, 8); ++slot) {
    const std::string prefix = "esc[" + std::to_string(slot) + "].";
    int motor = slot;
    if (const std::vector<double>* f = esc_topic.Column(prefix + "actuator_function"); f && !f->empty()) {
      const int function = static_cast<int>(f->back());
      if (function >= 101 && function <= 112) motor = function - 101;
    }
    MotorPair pair{Column(commands, (motors ? "control[" : "output[") + std::to_string(motor) + "]"),
                   Column(esc_topic, prefix + "esc_rpm")};
    if (pair.command.value.empty() || pair.speed.value.empty()) continue;
    pairs.push_back(std::move(pair));
  }
  if (pairs.empty()) {
    throw InputError(path.string() + ": esc_status: expected ESC reports (esc_count > 0 with esc[k].esc_rpm), found " +
                     std::to_string(count) + " ESCs");
  }
  return pairs;
}

std::vector<MotorPair> DataflashMotors(const std::filesystem::path& path, const logs::LogSummary& summary,
                                       MotorLog& log) {
  if (!FindTopic(summary, "RCOU", 0)) {
    throw InputError(path.string() + ": expected motor outputs (message RCOU), found none in this log");
  }
  const Topic rcou = logs::ReadLogTopic(path, "RCOU", 0);
  log.command_unit = "pwm_us";
  std::vector<MotorPair> pairs;
  for (const TopicInfo& t : summary.topics) {
    if (t.name != "ESC" || t.rows == 0) continue;
    const int motor = t.instance;
    int output = motor + 1;
    for (int n = 1; n <= 32; ++n) {
      const std::optional<double> function = Parameter(summary, "SERVO" + std::to_string(n) + "_FUNCTION");
      if (function && static_cast<int>(*function) == 33 + motor) output = n;
    }
    const Topic esc = logs::ReadLogTopic(path, "ESC", t.instance);
    MotorPair pair{Column(rcou, "C" + std::to_string(output)), Column(esc, "RPM")};
    if (pair.command.value.empty() || pair.speed.value.empty()) continue;
    pairs.push_back(std::move(pair));
  }
  if (pairs.empty()) {
    throw InputError(path.string() + ": expected rotor speeds (message ESC, ESC telemetry), found none in this log. " +
                     kArduPilotLogFaster);
  }
  log.notes.push_back("command: RCOU.C<n> as PWM us, output n from SERVO<n>_FUNCTION (motor k = function 33 + k)");
  return pairs;
}

}  // namespace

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
  std::vector<MotorPair> pairs =
      format == logs::LogFormat::kUlog ? UlogMotors(path, summary, log) : DataflashMotors(path, summary, log);
  if (request.motor) {
    if (*request.motor < 0 || *request.motor >= static_cast<int>(pairs.size())) {
      throw UsageError("--motor: expected an index 0.." + std::to_string(pairs.size() - 1) + " of the log's " +
                       std::to_string(pairs.size()) + " motors, found " + std::to_string(*request.motor));
    }
    pairs = {pairs[static_cast<std::size_t>(*request.motor)]};
  }
  for (const MotorPair& pair : pairs) {
    const double interval_s = MedianIntervalS(pair.speed.time_s);
    if (!(interval_s <= 1.0 / kMinRotorSpeedRateHz)) {
      ThrowTooSlow(path, pair.speed, interval_s, format == logs::LogFormat::kUlog ? kPx4LogFaster : kArduPilotLogFaster);
    }
    MotorChannel channel = Align(pair.command, pair.speed, kRpmToRadPerS, log.command_unit, request);
    if (channel.time_s.size() < 2) {
      throw InputError(path.string() + ": " + pair.speed.name + ": expected at least two samples with a command" +
                       (request.start_s || request.end_s ? " within --start/--end" : "") + ", found " +
                       std::to_string(channel.time_s.size()));
    }
    log.command_columns.push_back(pair.command.name);
    log.speed_columns.push_back(pair.speed.name);
    log.rows = std::max(log.rows, static_cast<int>(pair.speed.time_s.size()));
    log.channels.push_back(std::move(channel));
  }
  log.time_column = format == logs::LogFormat::kUlog ? "timestamp" : "TimeUS";
  return log;
}

}  // namespace quadtune
