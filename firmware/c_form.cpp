#include "firmware/c_form.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "core/control_common.hpp"
#include "core/mixer.hpp"

namespace quadtune {

ExportPlan ConvertToDclipidC(const DclipidParams& g, const Airframe& airframe) {
  ExportPlan plan;
  plan.firmware = "DCLIPID C";
  auto add = [&](std::string name, double value, std::string unit, std::string from,
                 ParameterType type = ParameterType::kFloat) {
    plan.parameters.push_back({.name = std::move(name), .value = value, .type = type, .min = -INFINITY,
                               .max = INFINITY, .unit = std::move(unit), .derivation = std::move(from)});
  };
  auto add3 = [&](const std::string& name, const Eigen::Vector3d& v, const std::string& unit, const std::string& from) {
    for (int i = 0; i < 3; ++i) add(name + "[" + std::to_string(i) + "]", v[i], unit, from);
  };
  const LoopRates& rates = g.loop_rates_hz;
  add("rate_dt_s", 1.0 / rates.rate_hz, "s", "1 / loop_rates_hz.rate");
  add("position_dt_s", 1.0 / rates.position_hz, "s", "1 / loop_rates_hz.position");
  add("attitude_every", WholeRatio(rates.rate_hz, rates.attitude_hz, "loop_rates_hz.attitude"), "",
      "loop_rates_hz.rate / loop_rates_hz.attitude", ParameterType::kInt);
  add("position_every", WholeRatio(rates.attitude_hz, rates.position_hz, "loop_rates_hz.position"), "",
      "loop_rates_hz.attitude / loop_rates_hz.position", ParameterType::kInt);

  const double w_max = airframe.motor.speed_max_rad_s, w_min = airframe.motor.speed_min_rad_s;
  add("mass_kg", airframe.mass_kg, "kg", "airframe mass_kg");
  add("gravity_m_s2", airframe.gravity_m_s2, "m/s^2", "airframe gravity_m_s2");
  add3("inertia_kg_m2", airframe.inertia_kg_m2, "kg m^2", "airframe inertia_kg_m2 (x, y, z)");
  add("rotor_inertia_kg_m2", airframe.rotor_inertia_kg_m2, "kg m^2", "airframe rotor_inertia_kg_m2");
  for (int i = 0; i < 4; ++i) {
    add("spin[" + std::to_string(i) + "]", airframe.rotors[i].spin_direction, "", "airframe rotors[].spin (+1 ccw)");
  }
  add("max_thrust_N", airframe.MaxTotalThrust_N(), "N", "4 c_T W_max^2");
  add("speed_squared_min", w_min * w_min, "rad^2/s^2", "motor.speed_min_rad_s^2");
  add("speed_squared_max", w_max * w_max, "rad^2/s^2", "motor.speed_max_rad_s^2");
  add("hover_speed_rad_s", airframe.HoverSpeed(), "rad/s", "sqrt(m g / (4 c_T))");
  const Eigen::Matrix4d inverse = Mixer(airframe).matrix().inverse();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      add("inverse_mixer[" + std::to_string(r) + "][" + std::to_string(c) + "]", inverse(r, c), "",
          "inverse of the mixer of the rotor positions, spins, c_T and c_Q");
    }
  }
  add3("position_gain_1_s", g.position_gain_1_s, "1/s", "position_tanh.{x,y,z}.gain_1_s");
  add3("position_limit_m_s", g.position_speed_limit_m_s, "m/s", "position_tanh.{x,y,z}.limit_m_s");
  const VelocityLoopParams& v = g.velocity;
  add3("velocity_kp", {v.x.kp, v.y.kp, v.z.kp}, "1/s", "velocity_pid.{x,y,z}.kp");
  add3("velocity_ki", {v.x.ki, v.y.ki, v.z.ki}, "1/s^2", "velocity_pid.{x,y,z}.ki");
  add3("velocity_kd", {v.x.kd, v.y.kd, v.z.kd}, "", "velocity_pid.{x,y,z}.kd");
  add("velocity_derivative_cutoff_rad_s", v.limits.derivative_cutoff_rad_s, "rad/s", "velocity_pid.derivative_cutoff_rad_s");
  add("velocity_integrator_limit_m_s2", v.limits.integrator_limit, "m/s^2", "velocity_pid.integrator_limit_m_s2");
  add("velocity_output_limit_m_s2", v.limits.output_limit, "m/s^2", "velocity_pid.output_limit_m_s2");
  add("tilt_limit_rad", v.tilt_limit_rad, "rad", "velocity_pid.tilt_limit_deg in rad");
  add3("attitude_gain_1_s", g.attitude_gain_1_s, "1/s", "attitude_tanh.{roll,pitch,yaw}.gain_1_s");
  add3("attitude_limit_rad_s", g.attitude_rate_limit_rad_s, "rad/s", "attitude_tanh.{roll,pitch,yaw}.limit_rad_s");
  add3("hsic_kp", {g.rate_roll.kp, g.rate_pitch.kp, g.rate_yaw.kp}, "1/s", "hsic.{roll,pitch,yaw}.kp");
  add3("hsic_ki", {g.rate_roll.ki, g.rate_pitch.ki, g.rate_yaw.ki}, "1/s^2", "hsic.{roll,pitch,yaw}.ki");
  add3("hsic_kd", {g.rate_roll.kd, g.rate_pitch.kd, g.rate_yaw.kd}, "", "hsic.{roll,pitch,yaw}.kd");
  add("hsic_k1", g.k1, "", "hsic.k1");
  add("hsic_k2", g.k2, "", "hsic.k2");
  add("hsic_error_small_rad_s", g.error_small_rad_s, "rad/s", "hsic.error_small_rad_s (M_min)");
  add("hsic_error_large_rad_s", g.error_large_rad_s, "rad/s", "hsic.error_large_rad_s (M_max)");
  add("hsic_output_limit_rad_s2", g.output_limit_rad_s2, "rad/s^2", "hsic.output_limit_rad_s2");
  add("hsic_preset", g.preset == HsicPreset::kPaperLiteral ? 1 : 0, "",
      g.preset == HsicPreset::kPaperLiteral ? "hsic.preset paper_literal" : "hsic.preset canonical",
      ParameterType::kInt);

  std::vector<std::string>& n = plan.notes;
  n.push_back("Parameters of the DCLIPID C99 reference implementation (firmware/dclipid/dclipid.{h,c}) for airframe '" +
              airframe.name + "'.");
  n.push_back("No stock firmware runs DCLIPID: a firmware module includes this header in one translation unit,");
  n.push_back("keeps a dclipid_state_t, calls dclipid_reset(&state, &DCLIPID_PARAMS) when arming and");
  n.push_back("dclipid_step(&state, &DCLIPID_PARAMS, &input, rotor_speed_cmd) every " + Short(1000.0 / rates.rate_hz) +
              " ms (the rate loop), and maps");
  n.push_back("the rotor speed commands [rad/s] to its ESC protocol with the motor's own throttle map.");
  n.push_back("The step is float32, as the simulator's C++ DclipidController in double: inputs are the estimator's");
  n.push_back("position, velocity (world ENU), attitude quaternion (w, x, y, z) body FLU -> world and body rates.");
  n.push_back("Rotor order and spins are the airframe file's; the mixer inverse below encodes them.");
  return plan;
}

}  // namespace quadtune
