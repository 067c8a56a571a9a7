#include "firmware/betaflight_form.hpp"

#include <cmath>

namespace quadtune {
namespace {

std::string Axis(int i) { return i == 0 ? "roll" : i == 1 ? "pitch" : "yaw"; }

}  // namespace

BetaflightConversion ConvertToBetaflight(const CascadeParams& g, const Airframe& airframe) {
  const double cT = airframe.thrust_coefficient_N_per_rad2_s2;
  const MotorModel& m = airframe.motor;
  const bool mapped = m.HasThrottleMap();
  const double k = mapped ? m.throttle_slope_rad_s : m.speed_max_rad_s - m.speed_min_rad_s;
  const double hover = airframe.HoverSpeed();
  const double thrust_per_command = 2.0 * cT * hover * k;  // dT/dΓ about hover [N]
  Eigen::Vector3d levers = Eigen::Vector3d::Zero();        // Σ|y_i|, Σ|x_i|, Σ c_Q/c_T
  for (const Rotor& r : airframe.rotors) {
    levers.x() += std::abs(r.position_B_m.y());
    levers.y() += std::abs(r.position_B_m.x());
    levers.z() += airframe.torque_coefficient_Nm_per_rad2_s2 / cT;
  }
  const Eigen::Vector3d G = levers * thrust_per_command;
  const Eigen::Vector3d A = G.cwiseQuotient(airframe.inertia_kg_m2);
  const double deg = 180.0 / M_PI;

  BetaflightConversion c;
  c.angular_acceleration_per_unit = A;
  ExportPlan& plan = c.plan;
  plan.firmware = "Betaflight";
  const PidGains* rate[] = {&g.rate_roll, &g.rate_pitch, &g.rate_yaw};
  for (int i = 0; i < 3; ++i) {
    const std::string axis = Axis(i);
    const std::string a = "A_" + axis + " " + Short(A[i]) + " rad/s^2";
    const double i_scale = kBetaflightITermScale * (i == 2 ? kBetaflightYawIScale : 1.0);
    struct Term {
      const char* letter;
      double exact;
      std::string how;
      double max;
    } terms[] = {
        {"p", rate[i]->kp / A[i] * kBetaflightMixerScaling / (kBetaflightPTermScale * deg),
         "rate_pid." + axis + ".kp " + Short(rate[i]->kp) + " 1/s / " + a + " x 1000 / (0.032029 x 180/pi)", 250.0},
        {"i", rate[i]->ki / A[i] * kBetaflightMixerScaling / (i_scale * deg),
         "rate_pid." + axis + ".ki " + Short(rate[i]->ki) + " 1/s^2 / " + a + " x 1000 / (0.244381" +
             (i == 2 ? " x 2.5" : "") + " x 180/pi)",
         250.0},
        {"d", rate[i]->kd / A[i] * kBetaflightMixerScaling / (kBetaflightDTermScale * deg),
         "rate_pid." + axis + ".kd " + Short(rate[i]->kd) + " / " + a + " x 1000 / (0.000529 x 180/pi)", 250.0},
        {"f", 0.0, "the simulator has no rate feed-forward", 1000.0},
    };
    for (const Term& t : terms) {
      const double rounded = std::round(t.exact);
      const std::string name = std::string(t.letter) + "_" + axis;
      std::string how = t.how;
      if (t.exact != 0.0) how += " = " + Short(t.exact) + ", rounded";
      plan.parameters.push_back({.name = name, .value = rounded, .type = ParameterType::kInt, .min = 0.0,
                                 .max = t.max, .unit = "", .derivation = how, .unrounded = t.exact});
      const double lost = t.exact != 0.0 ? std::abs(rounded - t.exact) / std::abs(t.exact) : 0.0;
      if (t.exact > 0.0 && (rounded == 0.0 || lost > 0.05)) {
        plan.warnings.push_back("warning: " + name + " = " + Short(t.exact) + " rounds to " + Short(rounded) +
                                (rounded == 0.0 ? " (the gain is lost: " : " (") +
                                Short(100.0 * lost) + " % off; Betaflight stores integers)");
      }
    }
  }

  // The D-term low-pass: the simulator's first-order D filter is Betaflight's PT1 dterm_lpf1 (its default
  // type), held static by dyn_min = dyn_max; the second stage off, as the simulator has one.
  const double dterm_hz = g.rate_limits.derivative_cutoff_rad_s / (2.0 * M_PI);
  const std::string dterm_how = "rate_pid.derivative_cutoff_rad_s " + Short(g.rate_limits.derivative_cutoff_rad_s) +
                                " / 2 pi = " + Short(dterm_hz) + " Hz, rounded";
  for (const char* name : {"dterm_lpf1_static_hz", "dterm_lpf1_dyn_min_hz", "dterm_lpf1_dyn_max_hz"}) {
    plan.parameters.push_back({.name = name, .value = std::round(dterm_hz), .type = ParameterType::kInt, .min = 0.0,
                               .max = 1000.0, .unit = "Hz", .derivation = dterm_how, .unrounded = dterm_hz});
  }
  plan.parameters.push_back({.name = "dterm_lpf2_static_hz", .value = 0.0, .type = ParameterType::kInt, .min = 0.0,
                             .max = 1000.0, .unit = "Hz", .derivation = "0 (off): the simulator has one D low-pass"});

  std::vector<std::string>& n = plan.notes;
  n.push_back("Conversion from the simulator's cascade rate loop to Betaflight (quadtune docs/firmware.md section 3), airframe '" +
              airframe.name + "':");
  n.push_back("  Betaflight: PID sum = 0.032029 P e + 0.244381 I integral(e) (yaw x 2.5) - 0.000529 D dgyro/dt, e in");
  n.push_back("  deg/s; PID sum / 1000 is added to each motor's command (fraction of the output range, mix +-1).");
  n.push_back("  Throttle map: " + std::string(mapped ? "the airframe's " : "assumed (the airframe has none) ") +
              "k = " + Short(k) + " rad/s per unit command; at hover (" + Short(hover) + " rad/s) one unit of");
  n.push_back("  command changes a rotor's thrust by 2 c_T W_hover k = " + Short(thrust_per_command) +
              " N, so one unit of PID sum / 1000 is a torque G = (sum |y_i|, sum |x_i|, N c_Q/c_T) x that = (" +
              Short(levers.x()) + ", " + Short(levers.y()) + ", " + Short(levers.z()) + ") m x " +
              Short(thrust_per_command) + " N = (" + Short(G.x()) + ", " + Short(G.y()) + ", " + Short(G.z()) + ") N m");
  n.push_back("  and an angular acceleration A = G/J = (" + Short(A.x()) + ", " + Short(A.y()) + ", " + Short(A.z()) +
              ") rad/s^2. Each gain = simulator gain / A x 1000 / (scale x 180/pi).");
  n.push_back("Not represented in Betaflight (the firmware will differ here):");
  n.push_back("  - Only the rate loop: Betaflight flies the pilot's rate (or angle-mode) commands; the simulator's");
  n.push_back("    position, velocity and attitude loops and Eq. 20's feedback linearisation have no counterpart.");
  n.push_back("  - The mixer acts on motor commands, linearised here at hover: the loop gain grows with throttle");
  n.push_back("    (about with rotor speed); TPA, anti-gravity, I-term relax and thrust_linear change it further.");
  n.push_back("  - Integer gains: the rounding is listed per parameter; small simulator gains can round to 0.");
  n.push_back("  - The simulator's rate integrator limit (" + Short(g.rate_limits.integrator_limit) +
              " rad/s^2) and output limit (" + Short(g.rate_limits.output_limit) +
              " rad/s^2): Betaflight uses iterm_limit and pidsum_limit (defaults kept).");
  n.push_back("  - D filter: the simulator's first-order D low-pass is written as a static PT1 dterm_lpf1 (the");
  n.push_back("    dynamic one, which follows the throttle, is held at the same cut-off; dterm_lpf2 off). Betaflight's");
  n.push_back("    gyro filters (gyro_lpf1/2, dynamic notch, RPM filter) are the problem's sensors, not written here.");
  return c;
}

}  // namespace quadtune
