#include "firmware/ardupilot_form.hpp"

#include <algorithm>
#include <cmath>

#include "firmware/round_trip_check.hpp"
#include "firmware/px4_form.hpp"
#include "io/input_error.hpp"

namespace quadtune {
namespace {

using P = ArduPilotParameters;
using T = ParameterType;

// One AC_PID row: NAME, member.field, range.
#define QUADTUNE_AP_ROW(NAME, member, field, lo, hi, unit)                                        \
  {NAME, T::kFloat, lo, hi, unit, [](const P& p) { return p.member.field; },                      \
   [](P& p, double v) { p.member.field = v; }}
#define QUADTUNE_AP_RATE(AXIS, member, p_lo, p_hi, i_lo, i_hi, d_hi, t_lo, t_hi, e_hi, fd_hi)    \
  QUADTUNE_AP_ROW("ATC_RAT_" AXIS "_P", member, p, p_lo, p_hi, "1/(rad/s)"),                       \
      QUADTUNE_AP_ROW("ATC_RAT_" AXIS "_I", member, i, i_lo, i_hi, "1/rad"),                       \
      QUADTUNE_AP_ROW("ATC_RAT_" AXIS "_D", member, d, 0.0, d_hi, "1/(rad/s^2)"),                  \
      QUADTUNE_AP_ROW("ATC_RAT_" AXIS "_FF", member, ff, 0.0, 0.5, "1/(rad/s)"),                   \
      QUADTUNE_AP_ROW("ATC_RAT_" AXIS "_IMAX", member, imax, 0.0, 1.0, "norm"),                    \
      QUADTUNE_AP_ROW("ATC_RAT_" AXIS "_FLTT", member, target_filter_hz, t_lo, t_hi, "Hz"),        \
      QUADTUNE_AP_ROW("ATC_RAT_" AXIS "_FLTE", member, error_filter_hz, 0.0, e_hi, "Hz"),          \
      QUADTUNE_AP_ROW("ATC_RAT_" AXIS "_FLTD", member, derivative_filter_hz, 5.0, fd_hi, "Hz")

const std::vector<ArduPilotParameterSpec> kTable = {
    QUADTUNE_AP_RATE("RLL", rate_roll, 0.01, 0.5, 0.01, 2.0, 0.05, 5.0, 100.0, 100.0, 100.0),
    QUADTUNE_AP_RATE("PIT", rate_pitch, 0.01, 0.5, 0.01, 2.0, 0.05, 5.0, 100.0, 100.0, 100.0),
    QUADTUNE_AP_RATE("YAW", rate_yaw, 0.10, 2.5, 0.01, 1.0, 0.02, 1.0, 50.0, 20.0, 50.0),
    {"ATC_RATE_FF_ENAB", T::kInt, 0.0, 1.0, "bool", [](const P&) { return 0.0; }, [](P&, double) {}},
    // ATC_ACCEL_R/P/Y_MAX (AC_AttitudeControl.cpp, 0 = "Disabled": update_ang_vel_target_from_att_error
    // then uses the plain angle P instead of sqrt_controller).
    {"ATC_ACCEL_R_MAX", T::kFloat, 0.0, 180000.0, "cdeg/s^2",
     [](const P& p) { return p.accel_max_rad_s2.x() * 18000.0 / M_PI; },
     [](P& p, double v) { p.accel_max_rad_s2.x() = v * M_PI / 18000.0; }},
    {"ATC_ACCEL_P_MAX", T::kFloat, 0.0, 180000.0, "cdeg/s^2",
     [](const P& p) { return p.accel_max_rad_s2.y() * 18000.0 / M_PI; },
     [](P& p, double v) { p.accel_max_rad_s2.y() = v * M_PI / 18000.0; }},
    {"ATC_ACCEL_Y_MAX", T::kFloat, 0.0, 72000.0, "cdeg/s^2",
     [](const P& p) { return p.accel_max_rad_s2.z() * 18000.0 / M_PI; },
     [](P& p, double v) { p.accel_max_rad_s2.z() = v * M_PI / 18000.0; }},
    {"ATC_ANG_RLL_P", T::kFloat, 3.0, 12.0, "1/s", [](const P& p) { return p.angle_p_1_s.x(); },
     [](P& p, double v) { p.angle_p_1_s.x() = v; }},
    {"ATC_ANG_PIT_P", T::kFloat, 3.0, 12.0, "1/s", [](const P& p) { return p.angle_p_1_s.y(); },
     [](P& p, double v) { p.angle_p_1_s.y() = v; }},
    {"ATC_ANG_YAW_P", T::kFloat, 3.0, 12.0, "1/s", [](const P& p) { return p.angle_p_1_s.z(); },
     [](P& p, double v) { p.angle_p_1_s.z() = v; }},
    {"ANGLE_MAX", T::kInt, 1000.0, 8000.0, "cdeg",
     [](const P& p) { return std::round(p.lean_angle_max_rad * 18000.0 / M_PI); },
     [](P& p, double v) { p.lean_angle_max_rad = v * M_PI / 18000.0; }},
    {"PSC_POSXY_P", T::kFloat, 0.5, 2.0, "1/s", [](const P& p) { return p.pos_xy_p_1_s; },
     [](P& p, double v) { p.pos_xy_p_1_s = v; }},
    QUADTUNE_AP_ROW("PSC_VELXY_P", vel_xy, p, 0.1, 6.0, "1/s"),
    QUADTUNE_AP_ROW("PSC_VELXY_I", vel_xy, i, 0.02, 1.0, "1/s^2"),
    QUADTUNE_AP_ROW("PSC_VELXY_D", vel_xy, d, 0.0, 1.0, ""),
    {"PSC_VELXY_IMAX", T::kFloat, 0.0, 4500.0, "cm/s^2", [](const P& p) { return 100.0 * p.vel_xy.imax; },
     [](P& p, double v) { p.vel_xy.imax = v / 100.0; }},
    QUADTUNE_AP_ROW("PSC_VELXY_FLTE", vel_xy, error_filter_hz, 0.0, 100.0, "Hz"),
    QUADTUNE_AP_ROW("PSC_VELXY_FLTD", vel_xy, derivative_filter_hz, 0.0, 100.0, "Hz"),
    {"PSC_POSZ_P", T::kFloat, 1.0, 3.0, "1/s", [](const P& p) { return p.pos_z_p_1_s; },
     [](P& p, double v) { p.pos_z_p_1_s = v; }},
    QUADTUNE_AP_ROW("PSC_VELZ_P", vel_z, p, 1.0, 8.0, "1/s"),
    QUADTUNE_AP_ROW("PSC_VELZ_I", vel_z, i, 0.02, 1.0, "1/s^2"),
    QUADTUNE_AP_ROW("PSC_VELZ_D", vel_z, d, 0.0, 1.0, ""),
    QUADTUNE_AP_ROW("PSC_VELZ_FLTE", vel_z, error_filter_hz, 0.0, 100.0, "Hz"),
    QUADTUNE_AP_ROW("PSC_VELZ_FLTD", vel_z, derivative_filter_hz, 0.0, 100.0, "Hz"),
    QUADTUNE_AP_ROW("PSC_ACCZ_P", accel_z, p, 0.2, 1.5, "d%/(cm/s^2)"),
    QUADTUNE_AP_ROW("PSC_ACCZ_I", accel_z, i, 0.0, 3.0, "d%/(cm/s)"),
    QUADTUNE_AP_ROW("PSC_ACCZ_FF", accel_z, ff, 0.0, 0.5, "d%/(cm/s^2)"),
    {"MOT_THST_HOVER", T::kFloat, 0.2, 0.8, "norm", [](const P& p) { return p.hover_throttle; },
     [](P& p, double v) { p.hover_throttle = v; }},
};
#undef QUADTUNE_AP_RATE
#undef QUADTUNE_AP_ROW

std::string Axis(int i) { return i == 0 ? "roll" : i == 1 ? "pitch" : "yaw"; }

void RequireSameXY(double x, double y, const char* key, const char* name) {
  if (x != y) {
    throw UnrepresentableGains(std::string(key) + ".y",
                               "the value of " + std::string(key) + ".x (ArduPilot has one " + name +
                                   " for both horizontal axes)",
                               Short(y) + " (x: " + Short(x) + ")");
  }
}

}  // namespace

const std::vector<ArduPilotParameterSpec>& ArduPilotTable() { return kTable; }

ArduPilotParameters ArduPilotParametersFromValues(const std::map<std::string, double, std::less<>>& values) {
  ArduPilotParameters p;
  for (const ArduPilotParameterSpec& spec : kTable) {
    if (const auto it = values.find(spec.name); it != values.end()) spec.set(p, it->second);
  }
  return p;
}

StepComparison ArduPilotCheck(const ExportPlan& plan, const CascadeParams& gains, const Airframe& airframe) {
  ArduPilotFormController form(airframe, ArduPilotParametersFromValues(PlanValues(plan)), gains.loop_rates_hz);
  return CompareStep(airframe, gains, form);
}

ArduPilotConversion ConvertToArduPilot(const CascadeParams& g, const Airframe& airframe) {
  RequireSameXY(g.position_p_1_s.x(), g.position_p_1_s.y(), "position_p", "PSC_POSXY_P");
  RequireSameXY(g.velocity.x.kp, g.velocity.y.kp, "velocity_pid.kp", "PSC_VELXY_P");
  RequireSameXY(g.velocity.x.ki, g.velocity.y.ki, "velocity_pid.ki", "PSC_VELXY_I");
  RequireSameXY(g.velocity.x.kd, g.velocity.y.kd, "velocity_pid.kd", "PSC_VELXY_D");

  const ArduPilotMotors motors(airframe);
  const Eigen::Vector3d& G = motors.torque_per_unit_Nm();
  const Eigen::Vector3d& J = airframe.inertia_kg_m2;
  const Eigen::Vector3d A = G.cwiseQuotient(J);
  const double g0 = airframe.gravity_m_s2;
  const double hover = airframe.mass_kg * g0 / motors.thrust_per_unit_N();
  const double rate_cut_hz = g.rate_limits.derivative_cutoff_rad_s / (2.0 * M_PI);
  const double vel_cut_hz = g.velocity.limits.derivative_cutoff_rad_s / (2.0 * M_PI);

  ArduPilotConversion c;
  ArduPilotParameters& p = c.params;
  const PidGains* rate[] = {&g.rate_roll, &g.rate_pitch, &g.rate_yaw};
  AcPidGains* axes[] = {&p.rate_roll, &p.rate_pitch, &p.rate_yaw};
  for (int i = 0; i < 3; ++i) {
    *axes[i] = {.p = rate[i]->kp / A[i], .i = rate[i]->ki / A[i], .d = rate[i]->kd / A[i], .ff = 0.0,
                .imax = g.rate_limits.integrator_limit / A[i], .target_filter_hz = kArduPilotRateTargetFilterHz[i],
                .error_filter_hz = 0.0, .derivative_filter_hz = rate_cut_hz};
  }
  p.angle_p_1_s = g.attitude_p_1_s;
  p.accel_max_rad_s2.setZero();  // the simulator's angle loop is a plain P: no sqrt_controller
  p.lean_angle_max_rad = g.velocity.tilt_limit_rad;
  p.pos_xy_p_1_s = g.position_p_1_s.x();
  p.vel_xy = {.p = g.velocity.x.kp, .i = g.velocity.x.ki, .d = g.velocity.x.kd, .imax = g.velocity.limits.integrator_limit,
              .error_filter_hz = 0.0, .derivative_filter_hz = vel_cut_hz};
  p.pos_z_p_1_s = g.position_p_1_s.z();
  p.vel_z = {.p = g.velocity.z.kp, .i = g.velocity.z.ki, .d = g.velocity.z.kd, .imax = p.vel_z.imax,
             .error_filter_hz = 0.0, .derivative_filter_hz = vel_cut_hz};
  p.accel_z = ArduPilotAccelZGains(hover, g0);
  p.hover_throttle = hover;

  const ThrustForm form = g.velocity.thrust_form;
  const bool ardupilot_form = form == ThrustForm::kArduPilot;
  std::map<std::string, std::string> from;
  const char* names[] = {"ATC_RAT_RLL_", "ATC_RAT_PIT_", "ATC_RAT_YAW_"};
  for (int i = 0; i < 3; ++i) {
    const std::string n = names[i];
    const std::string a = "A_" + Axis(i) + " " + Short(A[i]) + " rad/s^2";
    const std::string key = "rate_pid." + Axis(i) + ".";
    from[n + "P"] = key + "kp " + Short(rate[i]->kp) + " 1/s / " + a;
    from[n + "I"] = key + "ki " + Short(rate[i]->ki) + " 1/s^2 / " + a;
    from[n + "D"] = key + "kd " + Short(rate[i]->kd) + " / " + a +
                    (ardupilot_form ? " (D on the filtered error in both)" : " (ArduPilot: D on the error, simulator: on the rate)");
    from[n + "FF"] = "the simulator has no rate feed-forward";
    from[n + "IMAX"] = "rate_pid.integrator_limit_rad_s2 " + Short(g.rate_limits.integrator_limit) + " / " + a;
    from[n + "FLTT"] = ardupilot_form ? "the top of the documented range; thrust_form ardupilot filters its rate targets so"
                                      : "the simulator has no target filter: the top of the documented range";
    from[n + "FLTE"] = "off: the simulator has no error filter";
    from[n + "FLTD"] = "rate_pid.derivative_cutoff_rad_s " + Short(g.rate_limits.derivative_cutoff_rad_s) + " / 2 pi";
  }
  from["ATC_RATE_FF_ENAB"] = "0: attitude targets reach the angle P unshaped, as in the simulator";
  from["ATC_ANG_RLL_P"] = "attitude_p.roll";
  for (const char* name : {"ATC_ACCEL_R_MAX", "ATC_ACCEL_P_MAX", "ATC_ACCEL_Y_MAX"}) {
    from[name] = "0 (disabled): the simulator's angle loop is a plain P; with the defaults (110000, 110000, 27000) "
                 "ArduPilot's sqrt_controller cuts the rate target above ATC_ACCEL_*_MAX/2 / P^2 of angle error";
  }
  from["ATC_ANG_PIT_P"] = "attitude_p.pitch";
  from["ATC_ANG_YAW_P"] = "attitude_p.yaw";
  from["ANGLE_MAX"] = form == ThrustForm::kArduPilot
                          ? "velocity_pid.tilt_limit_deg x 100 (thrust_form ardupilot: the lean angle in both)"
                          : "velocity_pid.tilt_limit_deg x 100 (simulator: roll and pitch each; ArduPilot: lean angle)";
  from["PSC_POSXY_P"] = "position_p.x (= y)";
  from["PSC_VELXY_P"] = "velocity_pid.x.kp (= y); cm/s^2 per cm/s = m/s^2 per m/s";
  from["PSC_VELXY_I"] = "velocity_pid.x.ki (= y)";
  from["PSC_VELXY_D"] = "velocity_pid.x.kd (= y)";
  from["PSC_VELXY_IMAX"] = "velocity_pid.integrator_limit_m_s2 " + Short(g.velocity.limits.integrator_limit) + " x 100";
  from["PSC_VELXY_FLTE"] = "off: the simulator has no error filter";
  from["PSC_VELXY_FLTD"] = "velocity_pid.derivative_cutoff_rad_s " + Short(g.velocity.limits.derivative_cutoff_rad_s) + " / 2 pi";
  from["PSC_POSZ_P"] = "position_p.z";
  from["PSC_VELZ_P"] = "velocity_pid.z.kp";
  from["PSC_VELZ_I"] = "velocity_pid.z.ki";
  from["PSC_VELZ_D"] = "velocity_pid.z.kd";
  from["PSC_VELZ_FLTE"] = "off: the simulator has no error filter";
  from["PSC_VELZ_FLTD"] = from["PSC_VELXY_FLTD"];
  from["PSC_ACCZ_P"] = "MOT_THST_HOVER (ArduPilot tuning guide); acts only on model error";
  from["PSC_ACCZ_I"] = "2 x MOT_THST_HOVER (ArduPilot tuning guide)";
  from["PSC_ACCZ_FF"] = "10 MOT_THST_HOVER / g: throttle = hover (1 + a_z/g), the simulator's thrust mapping";
  from["MOT_THST_HOVER"] = "m g / thrust at full throttle = " + Short(airframe.mass_kg * g0) + " N / " +
                           Short(motors.thrust_per_unit_N()) + " N";

  c.plan.firmware = "ArduPilot";
  for (const ArduPilotParameterSpec& spec : kTable) {
    c.plan.parameters.push_back({.name = spec.name, .value = spec.get(p), .type = spec.type, .min = spec.min,
                                 .max = spec.max, .unit = spec.unit, .derivation = from[spec.name]});
  }

  const double t_max = airframe.thrust_coefficient_N_per_rad2_s2 * airframe.motor.speed_max_rad_s *
                       airframe.motor.speed_max_rad_s;
  std::vector<std::string>& n = c.plan.notes;
  n.push_back("Conversion from the simulator's cascade to ArduPilot Copter (quadtune docs/firmware.md section 2), airframe '" +
              airframe.name + "':");
  n.push_back("  AC_PID rate loop: out = P e_f + I + D de_f/dt + FF target, e = target - gyro [rad/s]. The motor");
  n.push_back("  matrix scales roll/pitch/yaw factors to +-0.5, so one unit of output is a torque G: roll");
  n.push_back("  0.5 T_max sum y_i^2 / max|y_i|, pitch the same in x, yaw 0.5 N c_Q W_max^2: G = (" + Short(G.x()) + ", " +
              Short(G.y()) + ", " + Short(G.z()) + ") N m");
  n.push_back("  (T_max = c_T W_max^2 = " + Short(t_max) + " N per rotor) and an angular acceleration A = G/J = (" +
              Short(A.x()) + ", " + Short(A.y()) + ", " + Short(A.z()) + ") rad/s^2;");
  n.push_back("  each rate gain = simulator gain / A. Position and velocity gains carry over (cm in, cm out).");
  n.push_back("  Vertical: throttle = MOT_THST_HOVER + 0.001 (ACCZ PID(a_target - a_measured) + FF a_target) [cm/s^2],");
  n.push_back(ardupilot_form
                  ? "  FF = 10 MOT_THST_HOVER / g gives thrust m (g + a_target); thrust_form ardupilot runs the same loop."
                  : "  FF = 10 MOT_THST_HOVER / g reproduces the simulator's thrust m (g + u_z); P and I correct model error.");
  if (form == ThrustForm::kArduPilot) {
    n.push_back("  Thrust and tilt: the gains use velocity_pid.thrust_form ardupilot, ArduPilot's own (lean angles");
    n.push_back("  atan(a/g) without the vertical acceleration, throttle boosted by the measured tilt).");
  }
  n.push_back("Assumes: MOT_THST_EXPO, MOT_SPIN_MIN/MAX make thrust proportional to the motor output (EXPO 1.0,");
  n.push_back("  SPIN 0..1 for an ESC linear in rotor speed from 0), FRAME_CLASS/TYPE match the rotor geometry, and");
  n.push_back("  position targets reach AC_PosControl unshaped; Guided/Auto shape them (PSC_JERK_*, WPNAV_*).");
  n.push_back("Not represented in ArduPilot (the firmware will differ here):");
  if (form != ThrustForm::kArduPilot) {  // velocity_pid.thrust_form ardupilot tilts as ArduPilot does
    n.push_back("  - Lean angles: ArduPilot tilts by atan(a/g), leaving the vertical acceleration target out; the");
    n.push_back("    simulator tilts along (u_x, u_y, g + u_z). Horizontal acceleration differs by (g + u_z)/g while");
    n.push_back("    climbing or sinking (no parameter couples them).");
  }
  if (form == ThrustForm::kPx4) {
    n.push_back("  - Thrust: thrust_form px4 projects the collective on the DESIRED tilt; ArduPilot boosts the");
    n.push_back("    throttle by the MEASURED tilt (1/cos), so they differ while the attitude lags a tilt setpoint.");
  }
  if (!ardupilot_form) {  // thrust_form ardupilot runs AC_PID rate loops and no Eq. 20 terms
    n.push_back("  - Eq. 20's feedback linearisation (inertial and gyroscopic terms); ArduPilot adds none.");
    n.push_back("  - D acts on the (filtered) rate error in ArduPilot, on the measured rate in the simulator: rate");
    n.push_back("    setpoint changes kick ArduPilot's D term when D > 0.");
    n.push_back("  - The target filter FLTT (the simulator has none; FLTT = 0 is outside the documented range).");
  }
  if (ardupilot_form) {
    n.push_back("  - The control laws: none; thrust_form ardupilot flies ArduPilot's from the position P to the motors");
    n.push_back("    (AC_PID rate loops with these FLTT and the limit-flag integrator freeze, the thrust-vector/heading");
    n.push_back("    angle law, PSC_ACCZ on the measured acceleration, AP_MotorsMatrix mixing with MOT_YAW_HEADROOM 200,");
    n.push_back("    ATC_THR_MIX_MAX 0.5, no PID output limits). Not in either: input shaping, the ATC_THR_MIX slew and");
    n.push_back("    throttle filter, AC_PID_2D's horizontal limit vector, notches; PSC_VELZ_IMAX is left at the");
    n.push_back("    vehicle's value.");
  } else {
    n.push_back("  - Saturation: the simulator's rate-PID output limit (" + Short(g.rate_limits.output_limit) +
                " rad/s^2), velocity-PID output limit (" + Short(g.velocity.limits.output_limit) +
                " m/s^2) and");
    n.push_back("    thrust clamp, and its mixer's desaturation (yaw, then collective); ArduPilot has none of those");
    n.push_back("    limits here and mixes in AP_MotorsMatrix. Gains whose steps saturate fly differently (see the");
    n.push_back("    check); PSC_VELZ_IMAX is left at the vehicle's value.");
  }
  n.push_back("  - Loop rates: simulator " + Short(g.loop_rates_hz.rate_hz) + "/" + Short(g.loop_rates_hz.attitude_hz) +
              "/" + Short(g.loop_rates_hz.position_hz) + " Hz; ArduPilot runs all loops at SCHED_LOOP_RATE (400 Hz default).");
  return c;
}

}  // namespace quadtune
