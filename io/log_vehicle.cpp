#include "io/log_vehicle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>

#include "io/input_error.hpp"
#include "io/log_motors.hpp"
#include "io/log_series.hpp"
#include "io/logs/blackbox_csv.hpp"
#include "io/logs/log_file.hpp"
#include "io/motor_log.hpp"
#include "io/number_text.hpp"
#include "optimize/motor_steps.hpp"

namespace quadtune {
namespace {

using logs::LogFormat;
using logs::Topic;

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRpmToRadPerS = 2.0 * std::numbers::pi / 60.0;
constexpr double kStandardGravity = 9.80665;
/// The first samples whose median accelerometer z tells z up (+g) from z down (−g).
constexpr std::size_t kAxisCheckSamples = 100;
/// A gap in a resampled signal longer than this many timeline intervals is noted.
constexpr double kNotedGapIntervals = 3.0;
const char* const kCutoffOption = "--gyro-lowpass-hz";

std::string Short(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", value);
  return text;
}

/// A log time in messages, to the microsecond the binary logs count in (1.9999999999999787 as 2).
std::string Seconds(double value) {
  char text[48];
  std::snprintf(text, sizeof text, "%.6f", value);
  std::string t = text;
  while (t.size() > 1 && t.back() == '0') t.pop_back();
  if (t.back() == '.') t.pop_back();
  return t;
}

std::string Joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + name;
  return text;
}

/// The columns of a CSV for a "found …" part, the first dozen.
std::string ColumnList(const logs::TopicInfo& info) {
  std::vector<std::string> names(info.fields.begin(), info.fields.begin() + std::min<std::ptrdiff_t>(12, std::ssize(info.fields)));
  return Joined(names) + (info.fields.size() > 12 ? ", … (" + std::to_string(info.fields.size()) + " columns)" : "");
}

/// What a VehicleLog's signals are while they are gathered: the log's own samples, in its axes.
struct Signals {
  std::vector<double> time_s;
  std::vector<Eigen::Vector3d> gyro, accel;
  std::vector<Eigen::Vector4d> speed;
  std::array<std::vector<double>, 4> throttle;
};

// Beyond what any quadrotor's sensors and motors give (MEMS gyros saturate at 35-70 rad/s, accelerometers at
// 16-32 g): a glitch or a wrong unit, refused here with its sample rather than fitted.
constexpr double kMaxBodyRateRadS = 1e3;
constexpr double kMaxSpecificForceMS2 = 1e4;

void CheckPhysical(const std::filesystem::path& path, const Signals& s) {
  auto fail = [&](std::size_t k, const std::string& what, const std::string& expected, double found) {
    throw InputError(path.string() + ": sample " + std::to_string(k + 1) + " (t = " + ShortestText(s.time_s[k]) +
                     " s): " + what + ": expected " + expected + ", found " + ShortestText(found));
  };
  for (std::size_t k = 0; k < s.time_s.size(); ++k) {
    if (s.gyro[k].cwiseAbs().maxCoeff() > kMaxBodyRateRadS) {
      fail(k, "gyro", "|rate| <= " + ShortestText(kMaxBodyRateRadS) + " rad/s", s.gyro[k].cwiseAbs().maxCoeff());
    }
    if (!s.accel.empty() && s.accel[k].cwiseAbs().maxCoeff() > kMaxSpecificForceMS2) {
      fail(k, "accelerometer", "|a| <= " + ShortestText(kMaxSpecificForceMS2) + " m/s^2", s.accel[k].cwiseAbs().maxCoeff());
    }
    for (std::size_t i = 0; i < 4; ++i) {
      const double speed = s.speed[k][static_cast<Eigen::Index>(i)];
      if (std::abs(speed) > kMaxRotorSpeedRadS) {
        fail(k, "rotor speed " + std::to_string(i), "|speed| <= " + ShortestText(kMaxRotorSpeedRadS) + " rad/s", speed);
      }
      if (!s.throttle[i].empty() && !(s.throttle[i][k] >= kMinThrottle && s.throttle[i][k] <= kMaxThrottle)) {
        fail(k, "motor " + std::to_string(i) + " command", "a throttle in [" + ShortestText(kMinThrottle) + ", " +
                                                              ShortestText(kMaxThrottle) + "] after the unit mapping",
             s.throttle[i][k]);
      }
    }
  }
}

VehicleLogRead ToRead(const std::filesystem::path& path, Signals&& s) {
  CheckPhysical(path, s);
  VehicleLogRead read;
  read.log.time_s = std::move(s.time_s);
  read.log.gyro_B_rad_s = std::move(s.gyro);
  read.log.specific_force_B_m_s2 = std::move(s.accel);
  read.log.rotor_speed_rad_s = std::move(s.speed);
  read.throttle = std::move(s.throttle);
  return read;
}

/// Γ of one command (not driven, or NaN as PX4's disarmed, = 0); `undriven` counts those.
double Throttle(double raw, const std::string& unit, int& undriven) {
  bool driven = std::isfinite(raw);
  const double throttle = driven ? ThrottleFromCommand(raw, unit, &driven) : 0.0;
  if (!driven) ++undriven;
  return driven ? throttle : 0.0;
}

void NoteUndriven(int undriven, std::size_t samples, std::vector<std::string>& notes) {
  if (undriven == 0) return;
  notes.push_back("throttle: " + std::to_string(undriven) + " of " + std::to_string(4 * samples) +
                  " motor samples not driven (disarmed, NaN, or DShot below 48) are 0");
}

// ------------------------------------------------------------------------------------------- blackbox CSV

/// Three columns of a CSV that form one vector signal, and the factor to SI.
struct CsvAxes {
  std::array<std::string, 3> names;
  std::array<const std::vector<double>*, 3> column{};
  double scale = 1.0;
  std::string text;  ///< for VehicleLogRead::source: "gyro_{x,y,z}_rad_s [rad/s]"
};

std::array<std::string, 3> XyzNames(const std::string& prefix, const std::string& suffix) {
  return {prefix + "x" + suffix, prefix + "y" + suffix, prefix + "z" + suffix};
}

std::array<std::string, 3> IndexedNames(const std::string& prefix) {
  return {prefix + "[0]", prefix + "[1]", prefix + "[2]"};
}

/// The three columns as CsvAxes (scale 1, no text) when the topic has all three.
std::optional<CsvAxes> FindAxes(const Topic& topic, const std::array<std::string, 3>& names) {
  CsvAxes axes;
  axes.names = names;
  for (std::size_t a = 0; a < 3; ++a) {
    axes.column[a] = topic.Column(names[a]);
    if (!axes.column[a]) return std::nullopt;
  }
  return axes;
}

CsvAxes WithScale(CsvAxes axes, double scale, const std::string& text) {
  axes.scale = scale;
  axes.text = text;
  return axes;
}

std::string UnitOf(const logs::TopicInfo& info, const std::string& field) {
  for (std::size_t i = 0; i < info.fields.size() && i < info.units.size(); ++i) {
    if (info.fields[i] == field) return info.units[i];
  }
  return "";
}

CsvAxes CsvGyro(const std::filesystem::path& path, const Topic& topic, std::vector<std::string>& notes) {
  if (auto axes = FindAxes(topic, XyzNames("gyro_", "_rad_s"))) return WithScale(*axes, 1.0, "gyro_{x,y,z}_rad_s [rad/s]");
  if (auto axes = FindAxes(topic, XyzNames("gyro_", "_deg_s"))) {
    return WithScale(*axes, kDegToRad, "gyro_{x,y,z}_deg_s [deg/s]");
  }
  if (auto axes = FindAxes(topic, IndexedNames("gyroADC"))) {
    const std::string unit = UnitOf(topic.info, "gyroADC[0]");
    if (unit == "rad/s") return WithScale(*axes, 1.0, "gyroADC[0..2] [rad/s]");
    if (unit.empty()) notes.push_back("gyro: gyroADC[0..2] carry no unit: taken as deg/s, the unit Betaflight logs them in");
    if (unit.empty() || unit == "deg/s") return WithScale(*axes, kDegToRad, "gyroADC[0..2] [deg/s]");
    throw InputError(path.string() + ": gyroADC[0]: expected the unit deg/s or rad/s (or none), found " + Quoted(unit));
  }
  throw InputError(path.string() + ": expected gyro columns (gyro_x_rad_s, gyro_y_rad_s, gyro_z_rad_s, or gyroADC[0..2]), "
                   "found none among the columns " + ColumnList(topic.info));
}

/// accSmooth[0..2] without a unit are counts of acc_1G (Betaflight's header line).
std::optional<CsvAxes> CsvRawAccelerometer(const CsvAxes& axes, const logs::LogSummary& summary,
                                           std::vector<std::string>& notes) {
  const auto it = summary.info.find("acc_1G");
  const std::optional<double> one_g = it == summary.info.end() ? std::nullopt : ParseNumber(it->second);
  if (one_g && *one_g > 0.0) {
    return WithScale(axes, kStandardGravity / *one_g, "accSmooth[0..2] [counts, acc_1G " + ShortestText(*one_g) + " = 1 g]");
  }
  notes.push_back("accelerometer: accSmooth[0..2] are raw counts and the CSV " +
                  (it == summary.info.end() ? std::string("has no acc_1G header line")
                                            : "header line acc_1G " + Quoted(it->second) + " is not a positive number") +
                  " to scale them by (blackbox_decode --unit-acceleration m/s2 writes them in m/s/s): not used, so no "
                  "thrust axis");
  return std::nullopt;
}

std::optional<CsvAxes> CsvAccelerometer(const std::filesystem::path& path, const Topic& topic,
                                        const logs::LogSummary& summary, std::vector<std::string>& notes) {
  if (auto axes = FindAxes(topic, XyzNames("acc_", "_m_s2"))) return WithScale(*axes, 1.0, "acc_{x,y,z}_m_s2 [m/s^2]");
  const std::optional<CsvAxes> axes = FindAxes(topic, IndexedNames("accSmooth"));
  if (!axes) {
    notes.push_back("accelerometer: no acc_{x,y,z}_m_s2 or accSmooth[0..2] columns, so no thrust axis");
    return std::nullopt;
  }
  const std::string unit = UnitOf(topic.info, "accSmooth[0]");
  if (unit == "g") return WithScale(*axes, kStandardGravity, "accSmooth[0..2] [g]");
  if (unit == "m/s/s" || unit == "m/s2" || unit == "m/s^2") return WithScale(*axes, 1.0, "accSmooth[0..2] [m/s^2]");
  if (!unit.empty()) {
    throw InputError(path.string() + ": accSmooth[0]: expected the unit g or m/s/s (or none: raw counts), found " +
                     Quoted(unit));
  }
  return CsvRawAccelerometer(*axes, summary, notes);
}

/// The motor's poles for eRPM columns: the request's, else the header's motor_poles line.
int MotorPoles(const std::filesystem::path& path, const std::string& column, int requested,
               const logs::LogSummary& summary, std::vector<std::string>& notes) {
  if (requested > 0) return requested;
  const auto it = summary.info.find("motor_poles");
  const std::optional<double> poles = it == summary.info.end() ? std::nullopt : ParseNumber(it->second);
  if (poles && *poles >= 2.0 && *poles <= 100.0 && std::fmod(*poles, 2.0) == 0.0) {
    notes.push_back("rotor speed: " + ShortestText(*poles) + " motor poles from the header line motor_poles");
    return static_cast<int>(*poles);
  }
  throw InputError(path.string() + ": " + column + ": expected --poles N (the motor's magnet count, Betaflight "
                   "motor_poles, e.g. 14) to turn eRPM/100 into rad/s, found none (the CSV has no motor_poles header line)");
}

/// The rotor speed [rad/s] per unit of the CSV's speed columns.
double CsvSpeedScale(const std::filesystem::path& path, const logs::BlackboxMotorColumns& columns,
                     const VehicleLogRequest& request, const logs::LogSummary& summary, std::vector<std::string>& notes) {
  if (columns.speed_unit == "rpm") return kRpmToRadPerS;
  if (columns.speed_unit == "erpm_div100") {
    return logs::BlackboxErpmFieldToRadPerSecond(1.0, MotorPoles(path, columns.speed[0], request.motor_poles, summary, notes));
  }
  return 1.0;
}

/// The four rotor-speed and (if all four are there) command columns of a blackbox CSV.
struct CsvMotors {
  std::array<const std::vector<double>*, 4> speed{}, command{};
  logs::BlackboxMotorColumns columns;
  double speed_scale = 1.0;
  std::string command_unit;  ///< "" without commands
};

std::string CsvCommandUnit(const logs::BlackboxMotorColumns& columns, const logs::LogSummary& summary,
                           std::vector<std::string>& notes) {
  const auto range = summary.info.find("motorOutput");
  if (range != summary.info.end()) {
    notes.push_back("motor commands: the header's motorOutput " + range->second + " is the output range (idle to full); "
                    "throttle is still " + ThrottleMappingText(columns.command_unit.empty() ? "dshot" : columns.command_unit) +
                    ", the throttle map absorbs the idle");
  }
  if (!columns.command_unit.empty()) return columns.command_unit;
  notes.push_back("motor commands: neither the column names, the header nor the values tell DShot from PWM: DShot "
                  "48..2047 assumed");
  return "dshot";
}

CsvMotors CsvMotorColumns(const std::filesystem::path& path, const Topic& topic, const logs::LogSummary& summary,
                          const VehicleLogRequest& request, std::vector<std::string>& notes) {
  CsvMotors m;
  m.columns = logs::FindBlackboxMotorColumns(topic.info, &topic);
  for (const std::string& note : m.columns.notes) notes.push_back("blackbox: " + note);
  if (m.columns.speed.empty()) {
    throw InputError(path.string() + ": expected rotor-speed columns (omegaN_rad_s, omegaUnfiltered[i], eRPM[i] or "
                     "rpm[i]), found none among the columns " + ColumnList(topic.info));
  }
  if (m.columns.speed.size() != 4) {
    throw InputError(path.string() + ": expected the rotor speeds of 4 motors (a quadrotor), found " +
                     std::to_string(m.columns.speed.size()) + " (" + Joined(m.columns.speed) + ")");
  }
  m.speed_scale = CsvSpeedScale(path, m.columns, request, summary, notes);
  for (std::size_t i = 0; i < 4; ++i) m.speed[i] = topic.Column(m.columns.speed[i]);
  if (m.columns.command.size() != 4) {
    notes.push_back("throttle: " + std::to_string(m.columns.command.size()) +
                    " motor command columns for the 4 rotor speeds: left empty");
    return m;
  }
  m.command_unit = CsvCommandUnit(m.columns, summary, notes);
  for (std::size_t i = 0; i < 4; ++i) m.command[i] = topic.Column(m.columns.command[i]);
  return m;
}

/// The time column: the extract's own time_s (from the first frame) where there is one, else the reader's.
struct CsvTime {
  const std::vector<double>* time_s = nullptr;
  std::string name;
};

CsvTime CsvTimeColumn(const Topic& topic, const logs::LogSummary& summary) {
  if (const std::vector<double>* t = topic.Column("time_s")) return {t, "time_s"};
  const auto it = summary.info.find("time_column");
  return {&topic.time_s, it == summary.info.end() ? std::string("time") : it->second};
}

[[noreturn]] void ThrowNotFinite(const std::filesystem::path& path, const std::string& column, std::size_t row,
                                 double time_s, double value) {
  throw InputError(path.string() + ": data row " + std::to_string(row + 1) + " (t = " + ShortestText(time_s) +
                   " s): " + column + ": expected a finite number, found " + ShortestText(value) +
                   " (an empty or text cell)");
}

double CsvValue(const std::filesystem::path& path, const std::vector<double>& column, const std::string& name,
                std::size_t row, double time_s) {
  const double value = column[row];
  if (!std::isfinite(value)) ThrowNotFinite(path, name, row, time_s, value);
  return value;
}

Eigen::Vector3d CsvVector(const std::filesystem::path& path, const CsvAxes& axes, std::size_t row, double time_s) {
  Eigen::Vector3d v;
  for (std::size_t a = 0; a < 3; ++a) {
    v[static_cast<Eigen::Index>(a)] = axes.scale * CsvValue(path, *axes.column[a], axes.names[a], row, time_s);
  }
  return v;
}

void CheckUniform(const std::filesystem::path& path, const CsvTime& time) {
  const std::vector<double>& t = *time.time_s;
  if (t.size() < 2) {
    throw InputError(path.string() + ": expected at least two data rows, found " + std::to_string(t.size()));
  }
  for (std::size_t k = 0; k < t.size(); ++k) CsvValue(path, t, time.name, k, t[k]);
  const double median = MedianIntervalS(t);
  for (std::size_t k = 1; k < t.size(); ++k) {
    const double interval = t[k] - t[k - 1];
    if (std::isfinite(median) && std::fabs(interval - median) <= kVehicleLogIntervalTolerance * median) continue;
    throw InputError(path.string() + ": " + time.name + ": expected uniform sampling (every interval within " +
                     Short(100.0 * kVehicleLogIntervalTolerance) + " % of the median " + Short(1e3 * median) +
                     " ms), found an interval of " + Short(1e3 * interval) + " ms before data row " +
                     std::to_string(k + 1) + " (t = " + ShortestText(t[k]) + " s)");
  }
}

Signals CsvSignals(const std::filesystem::path& path, const CsvTime& time, const CsvAxes& gyro,
                   const std::optional<CsvAxes>& accel, const CsvMotors& motors, std::vector<std::string>& notes) {
  Signals s;
  int undriven = 0;
  const std::size_t n = time.time_s->size();
  for (std::size_t k = 0; k < n; ++k) {
    const double t = (*time.time_s)[k];  // finite: CheckUniform
    s.time_s.push_back(t);
    s.gyro.push_back(CsvVector(path, gyro, k, t));
    if (accel) s.accel.push_back(CsvVector(path, *accel, k, t));
    Eigen::Vector4d speed;
    for (std::size_t i = 0; i < 4; ++i) {
      speed[static_cast<Eigen::Index>(i)] =
          motors.speed_scale * CsvValue(path, *motors.speed[i], motors.columns.speed[i], k, t);
      if (motors.command_unit.empty()) continue;
      const double raw = CsvValue(path, *motors.command[i], motors.columns.command[i], k, t);
      s.throttle[i].push_back(Throttle(raw, motors.command_unit, undriven));
    }
    s.speed.push_back(speed);
  }
  NoteUndriven(undriven, n, notes);
  return s;
}

std::string CsvSource(const CsvTime& time, const CsvAxes& gyro, const std::optional<CsvAxes>& accel,
                      const CsvMotors& motors) {
  const std::string& unit = motors.columns.speed_unit;
  std::string text = "blackbox-csv: time " + time.name + " [s]; gyro " + gyro.text + "; accelerometer " +
                     (accel ? accel->text : std::string("none")) + "; rotor speed " + Joined(motors.columns.speed) + " [" +
                     (unit == "erpm_div100" ? "eRPM/100" : unit == "rpm" ? "rpm" : "rad/s") + "]; throttle ";
  if (motors.command_unit.empty()) return text + "none";
  return text + Joined(motors.columns.command) + " [" + motors.command_unit + ": " + ThrottleMappingText(motors.command_unit) +
         "]";
}

VehicleLogRead ReadCsvVehicleLog(const std::filesystem::path& path, const logs::LogSummary& summary,
                                 const VehicleLogRequest& request) {
  const Topic topic = logs::ReadLogTopic(path, "blackbox", 0);
  std::vector<std::string> notes(summary.warnings);
  const CsvTime time = CsvTimeColumn(topic, summary);
  const CsvAxes gyro = CsvGyro(path, topic, notes);
  const std::optional<CsvAxes> accel = CsvAccelerometer(path, topic, summary, notes);
  const CsvMotors motors = CsvMotorColumns(path, topic, summary, request, notes);
  CheckUniform(path, time);
  VehicleLogRead read = ToRead(path, CsvSignals(path, time, gyro, accel, motors, notes));
  read.source = CsvSource(time, gyro, accel, motors);
  read.notes = std::move(notes);
  return read;
}

// --------------------------------------------------------------------------------- ULog and DataFlash

/// Gyro and accelerometer as logged (accel empty when the log has none).
struct ImuSeries {
  std::array<LogSeries, 3> gyro, accel;
  std::string text;  ///< for VehicleLogRead::source
};

bool Complete(const std::array<LogSeries, 3>& axes) {
  return std::all_of(axes.begin(), axes.end(), [](const LogSeries& s) { return !s.value.empty(); });
}

/// `fields[a]` of `topic` for the three axes.
std::array<LogSeries, 3> TopicAxes(const Topic& topic, const std::array<std::string, 3>& fields) {
  return {TopicSeries(topic, fields[0]), TopicSeries(topic, fields[1]), TopicSeries(topic, fields[2])};
}

ImuSeries UlogImu(const std::filesystem::path& path, const logs::LogSummary& summary, std::vector<std::string>& notes) {
  ImuSeries imu;
  if (FindLogTopic(summary, "sensor_combined", 0)) {
    const Topic t = logs::ReadLogTopic(path, "sensor_combined", 0);
    imu.gyro = TopicAxes(t, IndexedNames("gyro_rad"));
    imu.accel = TopicAxes(t, IndexedNames("accelerometer_m_s2"));
    imu.text = "gyro sensor_combined.gyro_rad[0..2] [rad/s]; accelerometer sensor_combined.accelerometer_m_s2[0..2] [m/s^2]";
    if (Complete(imu.gyro) && Complete(imu.accel)) {
      notes.push_back("gyro: sensor_combined.gyro_rad; PX4 applies IMU_GYRO_CUTOFF to vehicle_angular_velocity, and "
                      "whether sensor_combined went through it depends on the PX4 version: check, and give the cut-off "
                      "with " + std::string(kCutoffOption) + " if it did not");
      return imu;
    }
  }
  if (FindLogTopic(summary, "vehicle_angular_velocity", 0)) {
    const Topic t = logs::ReadLogTopic(path, "vehicle_angular_velocity", 0);
    imu.gyro = TopicAxes(t, IndexedNames("xyz"));
    imu.accel = {};
    imu.text = "gyro vehicle_angular_velocity.xyz[0..2] [rad/s]; accelerometer none";
    notes.push_back("accelerometer: no sensor_combined.accelerometer_m_s2 in this log, so no thrust axis");
    if (Complete(imu.gyro)) return imu;
  }
  throw InputError(path.string() + ": expected body rates (topic sensor_combined with gyro_rad[0..2] and "
                   "accelerometer_m_s2[0..2], or vehicle_angular_velocity with xyz[0..2]), found neither in this log");
}

ImuSeries DataflashImu(const std::filesystem::path& path, const logs::LogSummary& summary) {
  ImuSeries imu;
  if (FindLogTopic(summary, "IMU", 0)) {
    const Topic t = logs::ReadLogTopic(path, "IMU", 0);
    imu.gyro = TopicAxes(t, {"GyrX", "GyrY", "GyrZ"});
    imu.accel = TopicAxes(t, {"AccX", "AccY", "AccZ"});
    imu.text = "gyro IMU.GyrX/GyrY/GyrZ [rad/s]; accelerometer IMU.AccX/AccY/AccZ [m/s^2]";
    if (Complete(imu.gyro) && Complete(imu.accel)) return imu;
  }
  throw InputError(path.string() + ": expected body rates (message IMU with GyrX/GyrY/GyrZ and AccX/AccY/AccZ), "
                   "found none in this log");
}

/// Motors 0..3 of the log, in motor order; InputError unless the log has exactly those four.
std::array<const FlightLogMotor*, 4> QuadMotors(const std::filesystem::path& path, const FlightLogMotors& found) {
  std::vector<std::string> names;
  for (const FlightLogMotor& m : found.motors) names.push_back(m.speed_rpm.name);
  std::array<const FlightLogMotor*, 4> motors{};
  for (const FlightLogMotor& m : found.motors) {
    if (m.motor >= 0 && m.motor < 4 && !motors[static_cast<std::size_t>(m.motor)]) {
      motors[static_cast<std::size_t>(m.motor)] = &m;
    }
  }
  const bool all = std::all_of(motors.begin(), motors.end(), [](const FlightLogMotor* m) { return m != nullptr; });
  if (found.motors.size() != 4 || !all) {
    throw InputError(path.string() + ": expected the rotor speeds of 4 motors (a quadrotor, motors 0..3), found " +
                     std::to_string(found.motors.size()) + " (" + Joined(names) + ")");
  }
  return motors;
}

/// The uniform timeline the signals are resampled onto.
struct Timeline {
  double start_s = 0.0, interval_s = 0.0;
  std::vector<double> time_s;
};

Timeline CommonTimeline(const std::filesystem::path& path, const std::vector<const LogSeries*>& signals,
                        double interval_s) {
  double start = -INFINITY, end = INFINITY;
  std::string latest_start, earliest_end;
  for (const LogSeries* s : signals) {
    if (s->time_s.front() > start) start = s->time_s.front(), latest_start = s->name;
    if (s->time_s.back() < end) end = s->time_s.back(), earliest_end = s->name;
  }
  if (!(end - start >= interval_s)) {
    throw InputError(path.string() + ": expected gyro, accelerometer, rotor speeds and commands logged over a common "
                     "time span, found none (" + latest_start + " starts at " + Seconds(start) + " s, " +
                     earliest_end + " ends at " + Seconds(end) + " s)");
  }
  Timeline timeline{start, interval_s, {}};
  const auto samples = static_cast<std::size_t>(std::floor((end - start) / interval_s + 1e-9)) + 1;
  for (std::size_t k = 0; k < samples; ++k) timeline.time_s.push_back(start + static_cast<double>(k) * interval_s);
  return timeline;
}

double FiniteSample(const std::filesystem::path& path, const LogSeries& s, std::size_t i) {
  if (!std::isfinite(s.value[i])) {
    throw InputError(path.string() + ": " + s.name + ": expected finite values, found " + ShortestText(s.value[i]) +
                     " at sample " + std::to_string(i + 1) + " (t = " + Seconds(s.time_s[i]) + " s)");
  }
  return s.value[i];
}

/// `s` interpolated linearly at `times` (within its span).
std::vector<double> Interpolated(const std::filesystem::path& path, const LogSeries& s, const std::vector<double>& times) {
  std::vector<double> out(times.size());
  std::size_t i = 0;
  const std::size_t last = s.time_s.size() - 1;
  for (std::size_t k = 0; k < times.size(); ++k) {
    while (i + 1 < last && s.time_s[i + 1] <= times[k]) ++i;
    const std::size_t j = std::min(i + 1, last);
    const double a = FiniteSample(path, s, i), b = FiniteSample(path, s, j);
    const double span = s.time_s[j] - s.time_s[i];
    const double w = span > 0.0 ? std::clamp((times[k] - s.time_s[i]) / span, 0.0, 1.0) : 0.0;
    out[k] = a + w * (b - a);
  }
  return out;
}

/// `s` held (zero-order) at `times`: the last sample at or before each time.
std::vector<double> Held(const LogSeries& s, const std::vector<double>& times) {
  std::vector<double> out(times.size());
  std::size_t c = 0;
  for (std::size_t k = 0; k < times.size(); ++k) {
    while (c + 1 < s.time_s.size() && s.time_s[c + 1] <= times[k]) ++c;
    out[k] = s.value[c];
  }
  return out;
}

std::vector<Eigen::Vector3d> InterpolatedAxes(const std::filesystem::path& path, const std::array<LogSeries, 3>& axes,
                                              const std::vector<double>& times, double scale) {
  std::array<std::vector<double>, 3> v;
  for (std::size_t a = 0; a < 3; ++a) v[a] = Interpolated(path, axes[a], times);
  std::vector<Eigen::Vector3d> out(times.size());
  for (std::size_t k = 0; k < times.size(); ++k) out[k] = scale * Eigen::Vector3d(v[0][k], v[1][k], v[2][k]);
  return out;
}

/// A note for the longest interval of `s` within the timeline where it exceeds kNotedGapIntervals intervals.
void NoteGap(const LogSeries& s, const Timeline& timeline, std::vector<std::string>& notes) {
  double longest = 0.0, at = 0.0;
  for (std::size_t i = 1; i < s.time_s.size(); ++i) {
    if (s.time_s[i] < timeline.time_s.front() || s.time_s[i - 1] > timeline.time_s.back()) continue;
    if (s.time_s[i] - s.time_s[i - 1] > longest) longest = s.time_s[i] - s.time_s[i - 1], at = s.time_s[i - 1];
  }
  if (longest <= kNotedGapIntervals * timeline.interval_s) return;
  notes.push_back(s.name + ": a gap of " + Short(1e3 * longest) + " ms at t = " + Seconds(at) +
                  " s, interpolated across");
}

struct BinarySources {
  ImuSeries imu;
  std::array<const FlightLogMotor*, 4> motors{};
  std::string command_unit;  ///< "" when the throttle is not read
};

std::vector<const LogSeries*> SignalsOf(const BinarySources& b) {
  std::vector<const LogSeries*> all;
  for (const LogSeries& s : b.imu.gyro) all.push_back(&s);
  if (Complete(b.imu.accel)) {
    for (const LogSeries& s : b.imu.accel) all.push_back(&s);
  }
  for (const FlightLogMotor* m : b.motors) all.push_back(&m->speed_rpm);
  if (!b.command_unit.empty()) {
    for (const FlightLogMotor* m : b.motors) all.push_back(&m->command);
  }
  return all;
}

Signals Resampled(const std::filesystem::path& path, const BinarySources& b, const Timeline& timeline,
                  std::vector<std::string>& notes) {
  Signals s;
  s.time_s = timeline.time_s;
  s.gyro = InterpolatedAxes(path, b.imu.gyro, s.time_s, 1.0);
  if (Complete(b.imu.accel)) s.accel = InterpolatedAxes(path, b.imu.accel, s.time_s, 1.0);
  s.speed.assign(s.time_s.size(), Eigen::Vector4d::Zero());
  int undriven = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const std::vector<double> rpm = Interpolated(path, b.motors[i]->speed_rpm, s.time_s);
    for (std::size_t k = 0; k < rpm.size(); ++k) s.speed[k][static_cast<Eigen::Index>(i)] = kRpmToRadPerS * rpm[k];
    if (b.command_unit.empty()) continue;
    for (double raw : Held(b.motors[i]->command, s.time_s)) s.throttle[i].push_back(Throttle(raw, b.command_unit, undriven));
  }
  NoteUndriven(undriven, s.time_s.size(), notes);
  NoteGap(b.imu.gyro[0], timeline, notes);
  if (Complete(b.imu.accel)) NoteGap(b.imu.accel[0], timeline, notes);
  for (const FlightLogMotor* m : b.motors) NoteGap(m->speed_rpm, timeline, notes);
  return s;
}

std::string BinarySource(LogFormat format, const BinarySources& b, const FlightLogMotors& found) {
  std::vector<std::string> speeds, commands;
  for (const FlightLogMotor* m : b.motors) speeds.push_back(m->speed_rpm.name), commands.push_back(m->command.name);
  std::string text = std::string(logs::LogFormatName(format)) + ": " + b.imu.text + "; rotor speed " + Joined(speeds) +
                     " [rpm, as rad/s] for motors 0..3; throttle ";
  if (b.command_unit.empty()) return text + "none";
  return text + Joined(commands) + " [" + found.command_unit + ": " + ThrottleMappingText(found.command_unit) + "]";
}

void NoteResampling(const BinarySources& b, const Timeline& timeline, std::vector<std::string>& notes) {
  notes.push_back("resampled onto a uniform " + Short(1.0 / timeline.interval_s) + " Hz timeline (the rotor-speed rate), " +
                  Seconds(timeline.time_s.front()) + ".." + Seconds(timeline.time_s.back()) + " s where every "
                  "signal is logged, " + std::to_string(timeline.time_s.size()) + " samples: gyro" +
                  (Complete(b.imu.accel) ? ", accelerometer" : "") + " (" +
                  Short(1.0 / MedianIntervalS(b.imu.gyro[0].time_s)) + " Hz) and rotor speeds interpolated linearly" +
                  (b.command_unit.empty() ? "" : ", throttle held (zero-order)"));
}

/// Whether all four motors have a command to hold; a note when some lack one.
std::string ThrottleUnit(const FlightLogMotors& found, const std::array<const FlightLogMotor*, 4>& motors,
                         std::vector<std::string>& notes) {
  const bool all = std::all_of(motors.begin(), motors.end(), [](const FlightLogMotor* m) { return !m->command.value.empty(); });
  if (found.command_unit.empty() || !all) {
    notes.push_back(found.command_unit.empty() ? "throttle: no motor commands in this log: left empty"
                                               : "throttle: not every motor has a command in this log: left empty");
    return "";
  }
  for (const std::string& note : found.notes) notes.push_back(note);
  return found.command_unit;
}

VehicleLogRead ReadBinaryVehicleLog(const std::filesystem::path& path, LogFormat format, const logs::LogSummary& summary) {
  std::vector<std::string> notes(summary.warnings);
  BinarySources b;
  b.imu = format == LogFormat::kUlog ? UlogImu(path, summary, notes) : DataflashImu(path, summary);
  const FlightLogMotors found = ReadFlightLogMotorSeries(path, format, summary);
  double interval_s = 0.0;
  for (const FlightLogMotor& m : found.motors) interval_s = std::max(interval_s, CheckRotorSpeedRate(path, format, m.speed_rpm));
  b.motors = QuadMotors(path, found);
  b.command_unit = ThrottleUnit(found, b.motors, notes);
  const Timeline timeline = CommonTimeline(path, SignalsOf(b), interval_s);
  VehicleLogRead read = ToRead(path, Resampled(path, b, timeline, notes));
  NoteResampling(b, timeline, notes);
  read.source = BinarySource(format, b, found);
  read.notes = std::move(notes);
  return read;
}

// ---------------------------------------------------------------------------------- axes and the filter

/// Turns an FRD log (accelerometer z about −g standing level) into FLU: 180° about x.
void TurnToFlu(VehicleLogRead& read) {
  VehicleLog& log = read.log;
  if (log.specific_force_B_m_s2.empty()) {
    read.notes.push_back("axes: no accelerometer to check them by: the gyro is taken as logged (FLU, z up, assumed)");
    return;
  }
  const std::size_t n = std::min(kAxisCheckSamples, log.specific_force_B_m_s2.size());
  std::vector<double> z;
  for (std::size_t k = 0; k < n; ++k) z.push_back(log.specific_force_B_m_s2[k].z());
  std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(n / 2), z.end());
  const double median = z[n / 2];
  const std::string found = "the accelerometer's median z over the first " + std::to_string(n) + " samples is " +
                            Short(median) + " m/s^2";
  if (std::fabs(median) < 0.5 * kStandardGravity) {
    read.notes.push_back("axes: " + found + " (not standing level?): cannot tell z up from z down, taken as logged");
    return;
  }
  if (median > 0.0) return;
  for (Eigen::Vector3d& w : log.gyro_B_rad_s) w.tail<2>() = -w.tail<2>();
  for (Eigen::Vector3d& f : log.specific_force_B_m_s2) f.tail<2>() = -f.tail<2>();
  read.notes.push_back("axes: " + found + " (FRD, z down): gyro and accelerometer turned to FLU by 180 deg about x "
                       "(y and z negated); the rotor order is the log's");
}

/// What the log says of the gyro's low-pass: the cut-off and a note on where it comes from.
struct LoggedCutoff {
  std::optional<double> hz;
  std::string from;     ///< "the header line gyro_lowpass_hz", "the parameter IMU_GYRO_CUTOFF"
  std::string caveat;   ///< "" or why the PT1 is an approximation
};

std::optional<double> InfoNumber(const logs::LogSummary& summary, const std::string& key) {
  const auto it = summary.info.find(key);
  return it == summary.info.end() ? std::nullopt : ParseNumber(it->second);
}

LoggedCutoff BetaflightCutoff(const logs::LogSummary& summary) {
  for (const char* key : {"gyro_lpf1_static_hz", "gyro_lowpass_hz"}) {
    if (const std::optional<double> hz = InfoNumber(summary, key)) {
      const std::optional<double> type = InfoNumber(summary, key == std::string("gyro_lowpass_hz") ? "gyro_lowpass_type"
                                                                                                    : "gyro_lpf1_type");
      return {hz, std::string("the header line ") + key,
              type && *type != 0.0 ? "its type " + ShortestText(*type) + " is not PT1 (0): taken as the PT1" : ""};
    }
  }
  return {};
}

LoggedCutoff LoggedGyroCutoff(LogFormat format, const logs::LogSummary& summary) {
  const std::string second_order = "a second-order low-pass on the vehicle, taken as the PT1 at that cut-off";
  switch (format) {
    case LogFormat::kBlackboxCsv: return BetaflightCutoff(summary);
    case LogFormat::kUlog: return {LogParameter(summary, "IMU_GYRO_CUTOFF"), "the parameter IMU_GYRO_CUTOFF", second_order};
    case LogFormat::kDataflash:
      return {LogParameter(summary, "INS_GYRO_FILTER"), "the parameter INS_GYRO_FILTER", second_order};
    case LogFormat::kUnknown: break;
  }
  return {};
}

void SetGyroCutoff(LogFormat format, const logs::LogSummary& summary, const VehicleLogRequest& request,
                   VehicleLogRead& read) {
  const LoggedCutoff logged = LoggedGyroCutoff(format, summary);
  if (request.gyro_lowpass_cutoff_hz >= 0.0) {
    read.log.gyro_lowpass_cutoff_hz = request.gyro_lowpass_cutoff_hz;
    if (logged.hz && *logged.hz != request.gyro_lowpass_cutoff_hz) {
      read.notes.push_back("gyro low-pass: " + ShortestText(request.gyro_lowpass_cutoff_hz) + " Hz as given; " +
                           logged.from + " says " + ShortestText(*logged.hz) + " Hz");
    }
    return;
  }
  if (!logged.hz) {
    read.notes.push_back("gyro low-pass: the log does not say its cut-off: taken as 0 (none); give the PT1 the logged "
                         "gyro went through with " + std::string(kCutoffOption) + " HZ");
    return;
  }
  const double nyquist_hz = 0.5 / MedianIntervalS(read.log.time_s);
  const bool usable = *logged.hz > 0.0 && *logged.hz < nyquist_hz;
  read.log.gyro_lowpass_cutoff_hz = usable ? *logged.hz : 0.0;
  read.notes.push_back("gyro low-pass: " + ShortestText(*logged.hz) + " Hz from " + logged.from +
                       (*logged.hz <= 0.0     ? " (off): taken as 0"
                        : !usable             ? ", not below the log's Nyquist frequency " + Short(nyquist_hz) +
                                                    " Hz (its lag is under a sample): taken as 0"
                        : logged.caveat.empty() ? std::string()
                                                : " (" + logged.caveat + ")") +
                       "; " + kCutoffOption + " overrides it");
}

void CheckRequest(const VehicleLogRequest& request) {
  CheckMotorPoles(request.motor_poles);
  if (!std::isfinite(request.gyro_lowpass_cutoff_hz)) {
    throw UsageError(std::string(kCutoffOption) + ": expected a cut-off in Hz (0 = no filter), found " +
                     ShortestText(request.gyro_lowpass_cutoff_hz));
  }
}

VehicleLogRead ReadByFormat(const std::filesystem::path& path, const VehicleLogRequest& request) {
  const LogFormat format = logs::DetectLogFileFormat(path);
  if (format == LogFormat::kUnknown) {
    throw InputError(path.string() + ": expected a flight log (PX4 ULog, ArduPilot DataFlash, or a blackbox CSV with a "
                     "time and motor columns), found a file of none of these formats");
  }
  const logs::LogSummary summary = logs::ReadLogSummary(path);
  VehicleLogRead read = format == LogFormat::kBlackboxCsv ? ReadCsvVehicleLog(path, summary, request)
                                                          : ReadBinaryVehicleLog(path, format, summary);
  TurnToFlu(read);
  SetGyroCutoff(format, summary, request, read);
  return read;
}

}  // namespace

VehicleLogRead ReadVehicleLog(const std::filesystem::path& path, const VehicleLogRequest& request) {
  CheckRequest(request);
  try {
    return ReadByFormat(path, request);
  } catch (const logs::LogFormatError& e) {
    throw InputError(OneLine(e.what()));
  }
}

}  // namespace quadtune
