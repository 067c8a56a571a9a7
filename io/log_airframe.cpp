#include "io/log_airframe.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <sstream>

#include "io/number_text.hpp"

namespace quadtune {
namespace {

using Parameters = std::map<std::string, double, std::less<>>;

Parameters ByName(const logs::LogSummary& summary) {
  Parameters p;
  for (const logs::Parameter& parameter : summary.parameters) p[parameter.name] = parameter.value;
  // What the vehicle flew at the end: later changes win.
  for (const logs::ParameterChange& change : summary.parameter_changes) p[change.name] = change.value;
  return p;
}

std::optional<double> Find(const Parameters& p, const std::string& name) {
  const auto it = p.find(name);
  if (it == p.end()) return std::nullopt;
  return it->second;
}

std::string Num(double value) { return ShortestText(value); }

/// A logged float32 parameter at its own precision (0.1515, not 0.15150000154972076).
std::string FloatNum(double value) {
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, static_cast<float>(value));
  return std::string(text, result.ptr);
}

double AzimuthDeg(double x, double y) { return std::atan2(y, x) * 180.0 / std::numbers::pi; }

// PX4 control allocation: CA_ROTOR<i>_PX/PY/PZ [m] in the body FRD frame, CA_ROTOR<i>_KM the moment
// ratio, positive for a rotor turning counter-clockwise seen from above (PX4 docs "Control Allocation";
// airframe 4001_quad_x: rotor 0 front-right KM +0.05, ccw).
void Px4Rotors(const Parameters& p, LogAirframeHints& hints) {
  const std::optional<double> count = Find(p, "CA_ROTOR_COUNT");
  if (!count) {
    hints.notes.push_back("no CA_ROTOR_COUNT (PX4 before v1.14 used mixer files): the rotors are to be filled by hand");
    return;
  }
  // PX4 has CA_ROTOR0..CA_ROTOR11; anything else is no count to loop over (2e9 took minutes and GBs).
  constexpr int kMaxPx4Rotors = 12;
  const std::optional<int> rotors = WholeInt(*count);
  if (!rotors || *rotors < 0 || *rotors > kMaxPx4Rotors) {
    hints.notes.push_back("CA_ROTOR_COUNT " + Num(*count) + " is no rotor count (0.." + std::to_string(kMaxPx4Rotors) +
                          "): the rotors are to be filled by hand");
    return;
  }
  for (int i = 0; i < *rotors; ++i) {
    const std::string prefix = "CA_ROTOR" + std::to_string(i) + "_";
    const std::optional<double> px = Find(p, prefix + "PX"), py = Find(p, prefix + "PY"), pz = Find(p, prefix + "PZ");
    const std::optional<double> km = Find(p, prefix + "KM");
    RotorHint r;
    r.name = "M" + std::to_string(i + 1);
    r.source = prefix + "PX/PY/PZ/KM";
    if (px && py) {
      // FRD → FLU: y and z change sign.
      r.position_m = std::array<double, 3>{*px, 0.0 - *py, 0.0 - pz.value_or(0.0)};  // 0 - v: no -0
      r.azimuth_deg = AzimuthDeg(*px, 0.0 - *py);
    } else {
      hints.notes.push_back(prefix + "PX/PY missing: rotor " + std::to_string(i + 1) + "'s position is to be filled");
    }
    r.spin_direction = km.value_or(0.05) >= 0.0 ? 1 : -1;
    if (!km) hints.notes.push_back(prefix + "KM missing: rotor " + std::to_string(i + 1) + " taken as ccw (PX4 default)");
    hints.rotors.push_back(r);
  }
  hints.frame = "PX4 control allocation, CA_ROTOR_COUNT " + Num(*count);
}

// ArduPilot AP_MotorsMatrix: FRAME_CLASS 1 (quad) with FRAME_TYPE 0 (plus), 1 (X), 3 (H), 12
// (Betaflight X); motor angles from the nose, clockwise, and yaw factors (+1 = ccw) as
// AP_MotorsMatrix::setup_quad_matrix lists them. The arm length is not a parameter.
void ArduPilotRotors(const Parameters& p, LogAirframeHints& hints) {
  const std::optional<double> frame_class = Find(p, "FRAME_CLASS"), frame_type = Find(p, "FRAME_TYPE");
  if (!frame_class) return;
  struct Motor {
    double angle_cw_deg;
    int spin;
  };
  // -1 for a value that is no int (matches no frame below).
  const int cls = WholeInt(*frame_class).value_or(-1), type = WholeInt(frame_type.value_or(1)).value_or(-1);
  std::vector<Motor> motors;
  std::string type_name;
  if (cls == 1 && type == 0) motors = {{90, 1}, {-90, 1}, {0, -1}, {180, -1}}, type_name = "plus";
  if (cls == 1 && type == 1) motors = {{45, 1}, {-135, 1}, {-45, -1}, {135, -1}}, type_name = "X";
  if (cls == 1 && type == 3) motors = {{45, -1}, {-135, -1}, {-45, 1}, {135, 1}}, type_name = "H";
  if (cls == 1 && type == 12) motors = {{135, -1}, {45, 1}, {-135, 1}, {-45, -1}}, type_name = "Betaflight X";
  hints.frame = "ArduPilot FRAME_CLASS " + Num(*frame_class) + (cls == 1 ? " (quad)" : "") + ", FRAME_TYPE " +
                Num(frame_type.value_or(1)) + (type_name.empty() ? "" : " (" + type_name + ")");
  if (motors.empty()) {
    hints.notes.push_back("the motor layout of " + hints.frame + " is not known to quadtune: fill the rotors by hand");
    return;
  }
  for (std::size_t i = 0; i < motors.size(); ++i) {
    RotorHint r;
    r.name = "M" + std::to_string(i + 1);
    r.azimuth_deg = -motors[i].angle_cw_deg;  // clockwise from the nose → counter-clockwise (FLU)
    r.spin_direction = motors[i].spin;
    r.source = "FRAME_CLASS/FRAME_TYPE";
    hints.rotors.push_back(r);
  }
  hints.notes.push_back("ArduPilot logs no arm length: the rotor positions are to be filled (directions given)");
}

void Filters(const Parameters& p, const logs::LogSummary& summary, LogAirframeHints& hints) {
  for (const char* name : {"IMU_GYRO_CUTOFF", "IMU_DGYRO_CUTOFF", "IMU_ACCEL_CUTOFF", "INS_GYRO_FILTER",
                           "INS_ACCEL_FILTER", "ATC_RAT_RLL_FLTD", "ATC_RAT_PIT_FLTD", "ATC_RAT_YAW_FLTD",
                           "ATC_RAT_RLL_FLTT", "ATC_RAT_PIT_FLTT", "ATC_RAT_YAW_FLTE"}) {
    if (const std::optional<double> v = Find(p, name)) hints.filter_cutoffs_hz.emplace_back(name, *v);
  }
  for (const auto& [key, value] : summary.info) {
    if (key.rfind("gyro_lpf", 0) != 0 && key.rfind("dterm_lpf", 0) != 0) continue;
    const std::optional<double> v = ParseNumber(value);
    if (v) hints.filter_cutoffs_hz.emplace_back(key, *v);
  }
}

}  // namespace

LogAirframeHints AirframeHintsFromLog(const logs::LogSummary& summary) {
  LogAirframeHints hints;
  const Parameters p = ByName(summary);
  if (summary.format == "ulog") hints.firmware = "px4";
  if (summary.format == "dataflash") hints.firmware = "ardupilot";
  if (summary.format == "blackbox-csv") hints.firmware = "betaflight";
  if (hints.firmware == "px4") Px4Rotors(p, hints);
  if (hints.firmware == "ardupilot") ArduPilotRotors(p, hints);
  if (hints.firmware == "betaflight") {
    hints.notes.push_back("a blackbox CSV carries no motor layout: Betaflight's QUAD-X order is 0 rear-right, 1 "
                          "front-right, 2 rear-left, 3 front-left; fill the rotors by hand");
  }
  for (const char* name : {"MPC_THR_HOVER", "MOT_THST_HOVER"}) {
    if (const std::optional<double> v = Find(p, name)) {
      hints.hover_throttle = *v;
      hints.hover_throttle_parameter = name;
    }
  }
  Filters(p, summary, hints);
  if (summary.parameters.empty() && hints.firmware != "betaflight") hints.notes.push_back("the log has no parameters");
  return hints;
}

std::string AirframeDraftYaml(const LogAirframeHints& hints, const std::string& log_name) {
  std::ostringstream y;
  y << "# Draft airframe from the flight log " << log_name << " (quadtune log airframe).\n"
    << "# Values the log determines carry the parameter they come from; every `null` is TO FILL: a log does\n"
    << "# not hold the mass, inertia or rotor constants. quadtune refuses the file until each is filled.\n"
    << "# Frames: body FLU (x nose, y left, z up); SI units.\n";
  if (!hints.frame.empty()) y << "# Frame: " << hints.frame << "\n";
  if (hints.hover_throttle) {
    y << "# Hover throttle " << Num(*hints.hover_throttle) << " (" << hints.hover_throttle_parameter
      << "): with a thrust map, c_T follows from m·g = 4·c_T·Ω_hover².\n";
  }
  for (const auto& [name, value] : hints.filter_cutoffs_hz) y << "# Filter: " << name << " = " << Num(value) << "\n";
  for (const std::string& note : hints.notes) y << "# Note: " << note << "\n";
  y << "name: " << (hints.firmware.empty() ? "from_log" : hints.firmware + "_from_log") << "\n"
    << "description: Draft from the flight log " << log_name << "; fill every null.\n"
    << "mass_kg: null                 # TO FILL: weigh the vehicle with its battery\n"
    << "gravity_m_s2: 9.80665\n"
    << "inertia_kg_m2:                # TO FILL: quadtune identify, a bifilar pendulum or CAD\n"
    << "  x: null\n  y: null\n  z: null\n"
    << "thrust_coefficient_N_per_rad2_s2: null   # TO FILL: thrust stand (F = c_T Ω²)\n"
    << "torque_coefficient_Nm_per_rad2_s2: null  # TO FILL: thrust stand (Q = c_Q Ω²), typically 0.01-0.02 m x c_T\n"
    << "rotor_inertia_kg_m2: null                # TO FILL: propeller + bell, or 0 to leave the gyroscopic term out\n"
    << "rotors:\n";
  if (hints.rotors.empty()) y << "  - {name: M1, position_m: null, spin: null}   # TO FILL: one entry per rotor\n";
  for (const RotorHint& r : hints.rotors) {
    y << "  - name: " << r.name << "\n";
    if (r.position_m) {
      y << "    position_m: [" << FloatNum((*r.position_m)[0]) << ", " << FloatNum((*r.position_m)[1]) << ", "
        << FloatNum((*r.position_m)[2]) << "]   # " << r.source << " (FRD in the log)\n";
    } else {
      char direction[96];
      std::snprintf(direction, sizeof direction, "%.0f deg from the nose, counter-clockwise seen from above",
                    r.azimuth_deg);
      y << "    position_m: null   # TO FILL: the arm length along " << direction << " (" << r.source << ")\n";
    }
    y << "    spin: " << (r.spin_direction > 0 ? "ccw" : "cw") << "   # " << r.source << "\n";
  }
  y << "motor:                        # TO FILL: quadtune identify --log (this log, if it has rotor speeds)\n"
    << "  time_constant_s: null\n  delay_s: null\n  speed_min_rad_s: null\n  speed_max_rad_s: null\n";
  return y.str();
}

}  // namespace quadtune
