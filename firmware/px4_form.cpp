#include "firmware/px4_form.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "firmware/round_trip_check.hpp"
#include "io/input_error.hpp"

namespace quadtune {
namespace {

constexpr double kInf = INFINITY;
constexpr double kDeg = 180.0 / M_PI;

using P = Px4Parameters;
using T = ParameterType;

// The three rate axes share one block of rows.
#define QUADTUNE_PX4_RATE(AXIS, member, p_max, d_max, lim)                                                   \
  {"MC_" AXIS "RATE_P", T::kFloat, 0.01, p_max, "1/(rad/s)", [](const P& p) { return p.member.p; },          \
   [](P& p, double v) { p.member.p = v; }},                                                                  \
      {"MC_" AXIS "RATE_I", T::kFloat, 0.0, kInf, "1/rad", [](const P& p) { return p.member.i; },            \
       [](P& p, double v) { p.member.i = v; }},                                                              \
      {"MC_" AXIS "RATE_D", T::kFloat, 0.0, d_max, "1/(rad/s^2)", [](const P& p) { return p.member.d; },     \
       [](P& p, double v) { p.member.d = v; }},                                                              \
      {"MC_" AXIS "RATE_FF", T::kFloat, 0.0, kInf, "1/(rad/s)", [](const P& p) { return p.member.ff; },      \
       [](P& p, double v) { p.member.ff = v; }},                                                             \
      {"MC_" AXIS "RATE_K", T::kFloat, 0.01, 5.0, "", [](const P& p) { return p.member.k; },                 \
       [](P& p, double v) { p.member.k = v; }},                                                              \
      {lim, T::kFloat, 0.0, kInf, "norm", [](const P& p) { return p.member.integrator_limit; },              \
       [](P& p, double v) { p.member.integrator_limit = v; }}

const std::vector<Px4ParameterSpec> kTable = {
    QUADTUNE_PX4_RATE("ROLL", roll_rate, 0.5, 0.01, "MC_RR_INT_LIM"),
    QUADTUNE_PX4_RATE("PITCH", pitch_rate, 0.6, kInf, "MC_PR_INT_LIM"),
    QUADTUNE_PX4_RATE("YAW", yaw_rate, 0.6, kInf, "MC_YR_INT_LIM"),
    {"MC_YAW_TQ_CUTOFF", T::kFloat, 0.0, 10.0, "Hz", [](const P& p) { return p.yaw_torque_cutoff_hz; },
     [](P& p, double v) { p.yaw_torque_cutoff_hz = v; }},
    {"IMU_DGYRO_CUTOFF", T::kFloat, 0.0, 1000.0, "Hz", [](const P& p) { return p.angular_accel_cutoff_hz; },
     [](P& p, double v) { p.angular_accel_cutoff_hz = v; }},
    {"MC_ROLL_P", T::kFloat, 0.0, 12.0, "1/s", [](const P& p) { return p.attitude_p_1_s.x(); },
     [](P& p, double v) { p.attitude_p_1_s.x() = v; }},
    {"MC_PITCH_P", T::kFloat, 0.0, 12.0, "1/s", [](const P& p) { return p.attitude_p_1_s.y(); },
     [](P& p, double v) { p.attitude_p_1_s.y() = v; }},
    {"MC_YAW_P", T::kFloat, 0.0, 5.0, "1/s", [](const P& p) { return p.attitude_p_1_s.z(); },
     [](P& p, double v) { p.attitude_p_1_s.z() = v; }},
    {"MPC_XY_P", T::kFloat, 0.0, 2.0, "1/s", [](const P& p) { return p.xy_p_1_s; },
     [](P& p, double v) { p.xy_p_1_s = v; }},
    {"MPC_Z_P", T::kFloat, 0.1, 1.5, "1/s", [](const P& p) { return p.z_p_1_s; },
     [](P& p, double v) { p.z_p_1_s = v; }},
    {"MPC_XY_VEL_P_ACC", T::kFloat, 1.2, 5.0, "1/s", [](const P& p) { return p.xy_vel_p; },
     [](P& p, double v) { p.xy_vel_p = v; }},
    {"MPC_XY_VEL_I_ACC", T::kFloat, 0.0, 60.0, "1/s^2", [](const P& p) { return p.xy_vel_i; },
     [](P& p, double v) { p.xy_vel_i = v; }},
    {"MPC_XY_VEL_D_ACC", T::kFloat, 0.1, 2.0, "", [](const P& p) { return p.xy_vel_d; },
     [](P& p, double v) { p.xy_vel_d = v; }},
    {"MPC_Z_VEL_P_ACC", T::kFloat, 2.0, 15.0, "1/s", [](const P& p) { return p.z_vel_p; },
     [](P& p, double v) { p.z_vel_p = v; }},
    {"MPC_Z_VEL_I_ACC", T::kFloat, 0.2, 3.0, "1/s^2", [](const P& p) { return p.z_vel_i; },
     [](P& p, double v) { p.z_vel_i = v; }},
    {"MPC_Z_VEL_D_ACC", T::kFloat, 0.0, 2.0, "", [](const P& p) { return p.z_vel_d; },
     [](P& p, double v) { p.z_vel_d = v; }},
    {"MPC_VELD_LP", T::kFloat, 0.0, 50.0, "Hz", [](const P& p) { return p.velocity_derivative_cutoff_hz; },
     [](P& p, double v) { p.velocity_derivative_cutoff_hz = v; }},
    {"MPC_THR_HOVER", T::kFloat, 0.1, 0.8, "norm", [](const P& p) { return p.hover_thrust; },
     [](P& p, double v) { p.hover_thrust = v; }},
    {"MPC_ACC_DECOUPLE", T::kInt, 0.0, 1.0, "bool", [](const P& p) { return p.decouple_acceleration ? 1.0 : 0.0; },
     [](P& p, double v) { p.decouple_acceleration = v != 0.0; }},
    {"MPC_TILTMAX_AIR", T::kFloat, 20.0, 89.0, "deg", [](const P& p) { return p.tilt_max_rad * kDeg; },
     [](P& p, double v) { p.tilt_max_rad = v / kDeg; }},
    // What velocity_pid.thrust_form px4 flies with (core/velocity_loop, core/px4_form_controller): PX4's
    // defaults, written so that the vehicle's own values cannot differ.
    {"MPC_THR_MIN", T::kFloat, 0.05, 0.5, "norm", [](const P& p) { return p.thrust_min; },
     [](P& p, double v) { p.thrust_min = v; }},
    {"MPC_THR_MAX", T::kFloat, 0.0, 1.0, "norm", [](const P& p) { return p.thrust_max; },
     [](P& p, double v) { p.thrust_max = v; }},
    {"MPC_THR_XY_MARG", T::kFloat, 0.0, 0.5, "norm", [](const P& p) { return p.thrust_xy_margin; },
     [](P& p, double v) { p.thrust_xy_margin = v; }},
    {"MC_YAW_WEIGHT", T::kFloat, 0.0, 1.0, "", [](const P& p) { return p.yaw_weight; },
     [](P& p, double v) { p.yaw_weight = v; }},
    {"MC_ROLLRATE_MAX", T::kFloat, 0.0, 1800.0, "deg/s", [](const P& p) { return p.rate_max_rad_s.x() * kDeg; },
     [](P& p, double v) { p.rate_max_rad_s.x() = v / kDeg; }},
    {"MC_PITCHRATE_MAX", T::kFloat, 0.0, 1800.0, "deg/s", [](const P& p) { return p.rate_max_rad_s.y() * kDeg; },
     [](P& p, double v) { p.rate_max_rad_s.y() = v / kDeg; }},
    {"MC_YAWRATE_MAX", T::kFloat, 0.0, 1800.0, "deg/s", [](const P& p) { return p.rate_max_rad_s.z() * kDeg; },
     [](P& p, double v) { p.rate_max_rad_s.z() = v / kDeg; }},
    {"MC_AIRMODE", T::kInt, 0.0, 2.0, "", [](const P&) { return 0.0; }, [](P&, double) {}},
};
#undef QUADTUNE_PX4_RATE

std::string Axis(int i) { return i == 0 ? "roll" : i == 1 ? "pitch" : "yaw"; }

void RequireSameXY(double x, double y, const char* key, const char* px4_name) {
  if (x != y) {
    throw UnrepresentableGains(std::string(key) + ".y",
                               "the value of " + std::string(key) + ".x (PX4 has one " + px4_name +
                                   " for both horizontal axes)",
                               Short(y) + " (x: " + Short(x) + ")");
  }
}

}  // namespace

const std::vector<Px4ParameterSpec>& Px4Table() { return kTable; }

std::map<std::string, double, std::less<>> PlanValues(const ExportPlan& plan) {
  std::map<std::string, double, std::less<>> values;
  for (const FirmwareParameter& p : plan.parameters) values[p.name] = p.value;
  return values;
}

std::string CheckLine(const StepComparison& c, const char* form) {
  if (c.diverged) return std::string("Check (") + form + "): a run of the 1 m step diverged; compare in simulation first.";
  const Eigen::Vector3d mm = 1e3 * c.max_difference_m;
  char buffer[320];
  std::snprintf(buffer, sizeof buffer,
                "Check (%s with these values vs the simulator's cascade, 1 m step on x, y, z from hover, 10 s, ideal "
                "sensors): largest position difference %.3g mm (x %.3g, y %.3g, z %.3g mm) at t = %.2f s.",
                form, 1e3 * c.max_m, mm.x(), mm.y(), mm.z(), c.at_s);
  return buffer;
}

StepComparison Px4Check(const ExportPlan& plan, const CascadeParams& gains, const Airframe& airframe) {
  Px4FormController form(airframe, Px4ParametersFromValues(PlanValues(plan)), gains.loop_rates_hz);
  return CompareStep(airframe, gains, form);
}

Px4Parameters Px4ParametersFromValues(const std::map<std::string, double, std::less<>>& values) {
  Px4Parameters p;
  for (const Px4ParameterSpec& spec : kTable) {
    if (const auto it = values.find(spec.name); it != values.end()) spec.set(p, it->second);
  }
  return p;
}

Px4Conversion ConvertToPx4(const CascadeParams& g, const Airframe& airframe) {
  RequireSameXY(g.position_p_1_s.x(), g.position_p_1_s.y(), "position_p", "MPC_XY_P");
  RequireSameXY(g.velocity.x.kp, g.velocity.y.kp, "velocity_pid.kp", "MPC_XY_VEL_P_ACC");
  RequireSameXY(g.velocity.x.ki, g.velocity.y.ki, "velocity_pid.ki", "MPC_XY_VEL_I_ACC");
  RequireSameXY(g.velocity.x.kd, g.velocity.y.kd, "velocity_pid.kd", "MPC_XY_VEL_D_ACC");

  const Px4Allocation allocation(airframe);
  const Eigen::Vector3d& G = allocation.torque_per_unit_Nm();
  const Eigen::Vector3d& J = airframe.inertia_kg_m2;
  const Eigen::Vector3d A = G.cwiseQuotient(J);  // rad/s² per unit of normalised torque
  const double g0 = airframe.gravity_m_s2;
  const double hover = airframe.mass_kg * g0 / allocation.thrust_per_unit_N();
  const double rate_cut_hz = g.rate_limits.derivative_cutoff_rad_s / (2.0 * M_PI);
  const double vel_cut_hz = g.velocity.limits.derivative_cutoff_rad_s / (2.0 * M_PI);

  Px4Conversion c;
  Px4Parameters& p = c.params;
  const PidGains* rate[] = {&g.rate_roll, &g.rate_pitch, &g.rate_yaw};
  Px4RateAxis* axes[] = {&p.roll_rate, &p.pitch_rate, &p.yaw_rate};
  for (int i = 0; i < 3; ++i) {
    *axes[i] = {.p = rate[i]->kp / A[i], .i = rate[i]->ki / A[i], .d = rate[i]->kd / A[i], .ff = 0.0, .k = 1.0,
                .integrator_limit = g.rate_limits.integrator_limit / A[i]};
  }
  p.yaw_torque_cutoff_hz = 0.0;
  p.angular_accel_cutoff_hz = rate_cut_hz;
  p.attitude_p_1_s = g.attitude_p_1_s;
  p.xy_p_1_s = g.position_p_1_s.x();
  p.z_p_1_s = g.position_p_1_s.z();
  p.xy_vel_p = g.velocity.x.kp;
  p.xy_vel_i = g.velocity.x.ki;
  p.xy_vel_d = g.velocity.x.kd;
  p.z_vel_p = g.velocity.z.kp;
  p.z_vel_i = g.velocity.z.ki;
  p.z_vel_d = g.velocity.z.kd;
  p.velocity_derivative_cutoff_hz = vel_cut_hz;
  p.hover_thrust = hover;
  // PX4 tilts along (u_x, u_y, g + u_z) with MPC_ACC_DECOUPLE = 0, along (u_x, u_y, g) with 1 (as ArduPilot).
  const ThrustForm form = g.velocity.thrust_form;
  p.decouple_acceleration = form == ThrustForm::kArduPilot;
  p.tilt_max_rad = g.velocity.tilt_limit_rad;

  // Where each value comes from.
  std::map<std::string, std::string> from;
  const char* prefixes[] = {"MC_ROLLRATE_", "MC_PITCHRATE_", "MC_YAWRATE_"};
  const char* limits[] = {"MC_RR_INT_LIM", "MC_PR_INT_LIM", "MC_YR_INT_LIM"};
  for (int i = 0; i < 3; ++i) {
    const std::string a = "A_" + Axis(i) + " " + Short(A[i]) + " rad/s^2";
    const std::string key = "rate_pid." + Axis(i) + ".";
    from[std::string(prefixes[i]) + "P"] = key + "kp " + Short(rate[i]->kp) + " 1/s / " + a;
    from[std::string(prefixes[i]) + "I"] = key + "ki " + Short(rate[i]->ki) + " 1/s^2 / " + a;
    from[std::string(prefixes[i]) + "D"] = key + "kd " + Short(rate[i]->kd) + " / " + a + " (D on measured angular acceleration in both)";
    from[std::string(prefixes[i]) + "FF"] = "the simulator has no rate feed-forward";
    from[std::string(prefixes[i]) + "K"] = "parallel form: K = 1, P, I, D carry the gains";
    from[limits[i]] = "rate_pid.integrator_limit_rad_s2 " + Short(g.rate_limits.integrator_limit) + " / " + a;
  }
  from["MC_YAW_TQ_CUTOFF"] = "off: the simulator does not filter the yaw torque";
  from["IMU_DGYRO_CUTOFF"] = "rate_pid.derivative_cutoff_rad_s " + Short(g.rate_limits.derivative_cutoff_rad_s) + " / 2 pi";
  from["MC_ROLL_P"] = "attitude_p.roll";
  from["MC_PITCH_P"] = "attitude_p.pitch";
  from["MC_YAW_P"] = "attitude_p.yaw";
  from["MPC_XY_P"] = "position_p.x (= y)";
  from["MPC_Z_P"] = "position_p.z";
  from["MPC_XY_VEL_P_ACC"] = "velocity_pid.x.kp (= y), m/s^2 per m/s in both";
  from["MPC_XY_VEL_I_ACC"] = "velocity_pid.x.ki (= y)";
  from["MPC_XY_VEL_D_ACC"] = "velocity_pid.x.kd (= y), D on the measured acceleration in both";
  from["MPC_Z_VEL_P_ACC"] = "velocity_pid.z.kp";
  from["MPC_Z_VEL_I_ACC"] = "velocity_pid.z.ki";
  from["MPC_Z_VEL_D_ACC"] = "velocity_pid.z.kd";
  from["MPC_VELD_LP"] = "velocity_pid.derivative_cutoff_rad_s " + Short(g.velocity.limits.derivative_cutoff_rad_s) + " / 2 pi";
  from["MPC_THR_HOVER"] = "m g / thrust per unit collective = " + Short(airframe.mass_kg * g0) + " N / " +
                          Short(allocation.thrust_per_unit_N()) + " N";
  from["MPC_ACC_DECOUPLE"] = form == ThrustForm::kArduPilot
                                 ? "1: thrust_form ardupilot tilts along (u_x, u_y, g), vertical acceleration left out"
                                 : "0: the simulator tilts along (u_x, u_y, g + u_z), vertical acceleration included";
  for (const char* name : {"MPC_THR_MIN", "MPC_THR_MAX", "MPC_THR_XY_MARG", "MC_YAW_WEIGHT", "MC_ROLLRATE_MAX",
                           "MC_PITCHRATE_MAX", "MC_YAWRATE_MAX"}) {
    from[name] = form == ThrustForm::kPx4 ? "PX4's default, which thrust_form px4 flies with"
                                          : "PX4's default (the simulator's form has no such limit)";
  }
  from["MC_AIRMODE"] = "0 (PX4's default): the allocator desaturation thrust_form px4 flies with";
  from["MPC_TILTMAX_AIR"] = form == ThrustForm::kPx4
                                ? "velocity_pid.tilt_limit_deg (thrust_form px4: the total tilt in both)"
                                : "velocity_pid.tilt_limit_deg (simulator: roll and pitch each; PX4: total tilt)";

  c.plan.firmware = "PX4";
  for (const Px4ParameterSpec& spec : kTable) {
    c.plan.parameters.push_back({.name = spec.name, .value = spec.get(p), .type = spec.type, .min = spec.min,
                                 .max = spec.max, .unit = spec.unit, .derivation = from[spec.name]});
  }

  // The conversion written down with this airframe's numbers, and what PX4 cannot represent.
  const double t_max = allocation.max_rotor_thrust_N();
  double inertial = std::max({std::abs(J.y() - J.z()), std::abs(J.z() - J.x()), std::abs(J.x() - J.y())});
  std::vector<std::string>& n = c.plan.notes;
  n.push_back("Conversion from the simulator's cascade to PX4 (quadtune docs/firmware.md sections 1.3-1.5), airframe '" +
              airframe.name + "':");
  n.push_back("  PX4 rate loop: tau_n = K*(P*e + I*integral(e) - D*dw/dt) + FF*w_sp, e = w_sp - w [rad/s], tau_n a");
  n.push_back("  normalised torque. The allocator (normalised pseudo-inverse of the rotor geometry) makes one unit");
  double sx = 0.0, sy = 0.0;
  for (const Rotor& r : airframe.rotors) {
    sx += r.position_B_m.x() * r.position_B_m.x();
    sy += r.position_B_m.y() * r.position_B_m.y();
  }
  n.push_back("  of tau_n a physical torque G: roll/pitch G = T_max sqrt(min(sum x_i^2, sum y_i^2) N/2) = " + Short(t_max) +
              " N x sqrt(min(" + Short(sx) + ", " + Short(sy) + ") m^2 x 2) = " + Short(G.x()) + " N m");
  n.push_back("  (T_max = c_T W_max^2 = " + Short(airframe.thrust_coefficient_N_per_rad2_s2) + " x " +
              Short(airframe.motor.speed_max_rad_s) + "^2 N per rotor; 2 d T_max on a square X with arm d),");
  n.push_back("  yaw G = " + Short(G.z()) + " N m (c_Q W_max^2 per rotor = " +
              Short(airframe.torque_coefficient_Nm_per_rad2_s2 * airframe.motor.speed_max_rad_s *
                    airframe.motor.speed_max_rad_s) + " N m). With J = (" + Short(J.x()) + ", " + Short(J.y()) +
              ", " + Short(J.z()) + ") kg m^2,");
  n.push_back("  one unit is an angular acceleration A = G/J = (" + Short(A.x()) + ", " + Short(A.y()) + ", " +
              Short(A.z()) + ") rad/s^2. The simulator's rate PID outputs");
  n.push_back("  rad/s^2, so each PX4 rate gain = simulator gain / A, with K = 1 (parallel form).");
  n.push_back("  Velocity loop: both output m/s^2 (same gains); PX4 scales thrust by MPC_THR_HOVER = m g / (thrust of");
  n.push_back("  one unit of collective = " + Short(allocation.thrust_per_unit_N()) + " N) = " + Short(hover) + ".");
  if (form == ThrustForm::kPx4) {
    n.push_back("  Thrust and tilt: the gains use velocity_pid.thrust_form px4, PX4's own (collective projected on");
    n.push_back("  the desired tilt, total tilt limited), with MPC_ACC_DECOUPLE = 0.");
  }
  n.push_back("Assumes: THR_MDL_FAC matches the thrust curve (normalised command = thrust / T_max; 1.0 for an ESC");
  n.push_back("  linear in rotor speed from 0), CA_ROTORn_PX/PY/KM match the airframe's rotors and spins, and");
  n.push_back("  position setpoints reach PositionControl unsmoothed (Offboard); Auto modes smooth them.");
  n.push_back("Not represented in PX4 (the firmware will differ here):");
  n.push_back("  - Eq. 20's feedback linearisation: PX4 adds no -q r (Jy - Jz) + J_r q W_r (and the pitch/yaw");
  n.push_back("    terms); at 1 rad/s rates these are <= " + Short(inertial) + " N m (inertial) and " +
              Short(airframe.rotor_inertia_kg_m2) + " N m per rad/s of W_r (gyroscopic, W_r = 0 in hover),");
  n.push_back("    i.e. <= " + Short(inertial / G.x()) + " of G_roll per (rad/s)^2.");
  if (form != ThrustForm::kPx4) {  // velocity_pid.thrust_form px4 is PX4's own projection
    n.push_back("  - Thrust: the simulator divides m (g + u_z) by the MEASURED cos(roll) cos(pitch) (Eq. 20's u1); PX4");
    n.push_back("    projects the collective on the DESIRED tilt, so while the attitude lags a new tilt setpoint PX4");
    n.push_back("    makes cos(tilt)/cos(tilt_sp) times the thrust and climbs (or sinks) a little: see the check below.");
  }
  if (form != ThrustForm::kPx4) {  // thrust_form px4 flies PX4's attitude law, allocator and velocity loop
    n.push_back("  - Attitude error: PX4 uses a quaternion error on body axes (tilt first, yaw weighted by");
    n.push_back("    MC_YAW_WEIGHT), the simulator Euler-angle errors through the Euler kinematics; equal for small");
    n.push_back("    angles (the difference is second order in the angles).");
    n.push_back("  - The simulator's velocity-PID integrator and output limits (" +
                Short(g.velocity.limits.integrator_limit) + ", " + Short(g.velocity.limits.output_limit) +
                " m/s^2) and its mixer; PX4 keeps");
    n.push_back("    MPC_THR_XY_MARG for the horizontal, |I_z| <= g, tracking anti-windup in xy, and desaturates");
    n.push_back("    its allocator by lowering thrust, then roll/pitch, then yaw (MC_AIRMODE 0).");
  } else {
    n.push_back("  - thrust_form px4 flies PX4's velocity loop (anti-windup, MPC_THR_MIN/MAX/XY_MARG 0.12/1/0.3),");
    n.push_back("    attitude law (MC_YAW_WEIGHT 0.4, MC_*RATE_MAX 220/220/200 deg/s), rate law (D through the");
    n.push_back("    IMU_DGYRO_CUTOFF Butterworth, I scaled by 1 - (e / 400 deg/s)^2, no output limit) and allocator");
    n.push_back("    (MC_AIRMODE 0) with PX4's defaults of those parameters, which this file writes.");
  }
  if (form != ThrustForm::kPx4) {  // thrust_form px4 flies PX4's RateControl (core/px4_form_controller Px4RateLaw)
    n.push_back("  - The simulator's rate-PID output limit (" + Short(g.rate_limits.output_limit) + " rad/s^2 = " +
                Short(g.rate_limits.output_limit / A.x()) + " normalised roll torque); PX4 scales the rate I gain by");
    n.push_back("    1 - (e / 400 deg/s)^2.");
  }
  if (form != ThrustForm::kPx4) {
    n.push_back("  - Tilt limit: the simulator limits roll and pitch each, PX4 the total tilt (MPC_TILTMAX_AIR).");
  }
  if (form != ThrustForm::kPx4) {
    n.push_back("  - D filters: simulator first-order; IMU_DGYRO_CUTOFF is a 2nd-order Butterworth at the same corner.");
  }
  n.push_back("  - Loop rates: simulator rate/attitude/position " + Short(g.loop_rates_hz.rate_hz) + "/" +
              Short(g.loop_rates_hz.attitude_hz) + "/" + Short(g.loop_rates_hz.position_hz) +
              " Hz; PX4 runs the rate loop at IMU_GYRO_RATEMAX");
  n.push_back("    (400 Hz default), attitude ~200 Hz, position ~100 Hz (gains are continuous-time).");
  n.push_back(form == ThrustForm::kPx4 ? "  - Velocity setpoint limits MPC_*_VEL_MAX* (none in the simulator)."
                                       : "  - Rate and velocity setpoint limits MC_*RATE_MAX, MPC_*_VEL_MAX* (none in the simulator).");
  n.push_back("  - MPC_ACC_DECOUPLE exists from PX4 v1.14; older PX4 always decouples (tilt from a/g only).");
  return c;
}

}  // namespace quadtune
