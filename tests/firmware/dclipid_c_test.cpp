// The C99 reference implementation (firmware/dclipid) beside the C++ DclipidController: a closed-loop run
// of the C++ simulator (the C++ controller flies), and at every control update the C step gets the same
// measured state (rounded to float) and must command the same rotor speeds to float precision.
//
// Tolerance, and why: float32 carries 24 bits (ε = 1.19e-7). The commands are Ω = sqrt(Ω²) ≈ 400 rad/s,
// one ulp 3e-5 rad/s; they are computed through ~50 float operations from inputs rounded to float, and
// the controller's memories (velocity integrators, the incremental HSIC output u(t) = u(t−1) + Δu summed
// over 10^4 steps, the tanh laws near their slope) accumulate rounding like a random walk,
// ≈ sqrt(10^4)·ε·|u| ≈ 1e-4 rad/s² in u, i.e. 1e-6 N·m of torque and ~1e-4 rad/s of rotor speed. The
// bound below, 2e-3 rad/s absolute (5e-6 of hover speed, ~70 ulps), leaves room for one HSIC rule
// decision taken one sample apart (a slope sign at rounding level at an extremum), which moves u by
// Ki·dt·e ≈ 1e-3 rad/s² and Ω by ~1e-3 rad/s.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include <gtest/gtest.h>

#include "io/airframe_file.hpp"
#include "firmware/c_form.hpp"
#include "io/gains_file.hpp"
#include "core/dclipid_controller.hpp"
#include "core/hsic.hpp"
#include "core/simulator.hpp"
#include "dclipid.h"
#include "dclipid_module_example.h"
#include "tests/test_data.hpp"

namespace quadtune {
namespace {

constexpr double kCommandTolerance_rad_s = 2e-3;

std::string Sci(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", v);
  return buffer;
}

std::filesystem::path Config(const std::string& relative) { return test::SourceDir() / "configs" / relative; }

// dclipid_params_t from the export plan (the same values `quadtune export --format c` writes).
dclipid_params_t ParamsFromPlan(const quadtune::ExportPlan& plan) {
  std::map<std::string, double> v;
  for (const quadtune::FirmwareParameter& p : plan.parameters) v[p.name] = p.value;
  auto f = [&](const std::string& name) {
    EXPECT_TRUE(v.count(name)) << name;
    return static_cast<float>(v[name]);
  };
  auto f3 = [&](float* out, const std::string& name) {
    for (int i = 0; i < 3; ++i) out[i] = f(name + "[" + std::to_string(i) + "]");
  };
  dclipid_params_t p{};
  p.rate_dt_s = f("rate_dt_s");
  p.position_dt_s = f("position_dt_s");
  p.attitude_every = static_cast<int32_t>(v["attitude_every"]);
  p.position_every = static_cast<int32_t>(v["position_every"]);
  p.mass_kg = f("mass_kg");
  p.gravity_m_s2 = f("gravity_m_s2");
  f3(p.inertia_kg_m2, "inertia_kg_m2");
  p.rotor_inertia_kg_m2 = f("rotor_inertia_kg_m2");
  for (int i = 0; i < 4; ++i) p.spin[i] = f("spin[" + std::to_string(i) + "]");
  p.max_thrust_N = f("max_thrust_N");
  p.speed_squared_min = f("speed_squared_min");
  p.speed_squared_max = f("speed_squared_max");
  p.hover_speed_rad_s = f("hover_speed_rad_s");
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) p.inverse_mixer[r][c] = f("inverse_mixer[" + std::to_string(r) + "][" + std::to_string(c) + "]");
  }
  f3(p.position_gain_1_s, "position_gain_1_s");
  f3(p.position_limit_m_s, "position_limit_m_s");
  f3(p.velocity_kp, "velocity_kp");
  f3(p.velocity_ki, "velocity_ki");
  f3(p.velocity_kd, "velocity_kd");
  p.velocity_derivative_cutoff_rad_s = f("velocity_derivative_cutoff_rad_s");
  p.velocity_integrator_limit_m_s2 = f("velocity_integrator_limit_m_s2");
  p.velocity_output_limit_m_s2 = f("velocity_output_limit_m_s2");
  p.tilt_limit_rad = f("tilt_limit_rad");
  f3(p.attitude_gain_1_s, "attitude_gain_1_s");
  f3(p.attitude_limit_rad_s, "attitude_limit_rad_s");
  f3(p.hsic_kp, "hsic_kp");
  f3(p.hsic_ki, "hsic_ki");
  f3(p.hsic_kd, "hsic_kd");
  p.hsic_k1 = f("hsic_k1");
  p.hsic_k2 = f("hsic_k2");
  p.hsic_error_small_rad_s = f("hsic_error_small_rad_s");
  p.hsic_error_large_rad_s = f("hsic_error_large_rad_s");
  p.hsic_output_limit_rad_s2 = f("hsic_output_limit_rad_s2");
  p.hsic_preset = static_cast<int32_t>(v["hsic_preset"]);
  return p;
}

dclipid_input_t Input(const PlantState& s, const Setpoint& sp) {
  dclipid_input_t in{};
  for (int i = 0; i < 3; ++i) {
    in.position_W_m[i] = static_cast<float>(s.position_W_m[i]);
    in.velocity_W_m_s[i] = static_cast<float>(s.velocity_W_m_s[i]);
    in.rate_B_rad_s[i] = static_cast<float>(s.rate_B_rad_s[i]);
    in.position_sp_W_m[i] = static_cast<float>(sp.position_W_m[i]);
  }
  for (int i = 0; i < 4; ++i) in.attitude_WB[i] = static_cast<float>(s.attitude_WB[i]);
  in.yaw_sp_rad = static_cast<float>(sp.yaw_rad);
  return in;
}

// Flies the C++ controller and runs the C step beside it on the same inputs.
class Twin {
 public:
  using Step = void (*)(const dclipid_input_t*, float*, void*);
  Twin(const Airframe& airframe, const DclipidParams& params, Step c_step, void* context)
      : cpp_(airframe, params), c_step_(c_step), context_(context) {}
  Eigen::Vector4d Update(const PlantState& state, const Setpoint& setpoint, const LoopInjection& = {}) {
    const Eigen::Vector4d cpp = cpp_.Update(state, setpoint);
    const dclipid_input_t in = Input(state, setpoint);
    float c[4];
    c_step_(&in, c, context_);
    for (int i = 0; i < 4; ++i) {
      const double d = std::abs(static_cast<double>(c[i]) - cpp[i]);
      if (d > max_difference_) {
        max_difference_ = d;
        at_update_ = updates_;
      }
    }
    ++updates_;
    return cpp;
  }
  void Reset() { cpp_.Reset(); }
  [[nodiscard]] double update_rate_hz() const { return cpp_.update_rate_hz(); }
  [[nodiscard]] const ControllerTelemetry& telemetry() const { return cpp_.telemetry(); }
  [[nodiscard]] double max_difference() const { return max_difference_; }
  [[nodiscard]] long at_update() const { return at_update_; }
  [[nodiscard]] long updates() const { return updates_; }
  [[nodiscard]] const DclipidController& cpp() const { return cpp_; }

 private:
  DclipidController cpp_;
  Step c_step_;
  void* context_;
  double max_difference_ = 0.0;
  long at_update_ = 0, updates_ = 0;
};

struct TwinRun {
  double max_difference = 0.0;
  long updates = 0;
  bool diverged = false;
  std::array<std::uint64_t, 7> roll_states{};
};

TwinRun FlyStep(const Airframe& airframe, const DclipidParams& params, Twin::Step c_step, void* context,
            const Eigen::Vector3d& step, double duration_s) {
  Twin twin(airframe, params, c_step, context);
  Plant plant(airframe, 1e-3);
  plant.ResetToHover(Eigen::Vector3d::Zero());
  SimulationOptions options;
  options.duration_s = duration_s;
  Setpoint sp;
  sp.position_W_m = step;
  const SimulationResult result = Simulate(plant, twin, [&](double) { return sp; }, options, [](const Sample&) {});
  TwinRun run{.max_difference = twin.max_difference(), .updates = twin.updates(), .diverged = result.diverged()};
  run.roll_states = twin.cpp().hsic(0).state_counts();
  ::testing::Test::RecordProperty("max_command_difference_rad_s", Sci(twin.max_difference()));
  ::testing::Test::RecordProperty("at_update", std::to_string(twin.at_update()));
  return run;
}

// The bundled module: firmware/dclipid/dclipid_params.h compiled as C99.
void ModuleStep(const dclipid_input_t* in, float* out, void*) { dclipid_module_tick(in, out); }

struct LocalC {
  dclipid_params_t params;
  dclipid_state_t state;
};
void LocalStep(const dclipid_input_t* in, float* out, void* context) {
  auto* c = static_cast<LocalC*>(context);
  dclipid_step(&c->state, &c->params, in, out);
}

TEST(DclipidC, Atan2IsWithinAFewFloatUlpsOverAllQuadrants) {
  double worst = 0.0, worst_asin = 0.0;
  for (int k = 0; k <= 20000; ++k) {
    const double angle = -M_PI + 2.0 * M_PI * k / 20000.0;
    for (double r : {1e-3, 0.37, 1.0, 13.0}) {
      const float y = static_cast<float>(r * std::sin(angle)), x = static_cast<float>(r * std::cos(angle));
      worst = std::max(worst, std::abs(dclipid_atan2f(y, x) - std::atan2(static_cast<double>(y), static_cast<double>(x))));
    }
    const float s = static_cast<float>(std::sin(angle / 2.0));
    worst_asin = std::max(worst_asin, std::abs(dclipid_asinf(s) - std::asin(static_cast<double>(s))));
  }
  RecordProperty("atan2_max_error_rad", Sci(worst));
  RecordProperty("asin_max_error_rad", Sci(worst_asin));
  EXPECT_LT(worst, 5e-7);       // π·ε ≈ 3.7e-7 is one ulp at ±π
  EXPECT_LT(worst_asin, 5e-7);
  EXPECT_EQ(dclipid_atan2f(0.0f, 0.0f), 0.0f);
  EXPECT_FLOAT_EQ(dclipid_atan2f(1.0f, 0.0f), static_cast<float>(M_PI / 2));
  EXPECT_FLOAT_EQ(dclipid_atan2f(0.0f, -1.0f), static_cast<float>(M_PI));
  EXPECT_FLOAT_EQ(dclipid_atan2f(-1.0f, -1.0f), static_cast<float>(-3.0 * M_PI / 4));
}

// The C module's HSIC rule (dclipid_hsic_update, float) against HsicStep (core/hsic.hpp, double), the rule the
// C++ controllers and lanes fly, over a random walk of rate errors that reaches all seven states. The errors
// are multiples of 1/64 rad/s below 16 and the bands 0.5 and 5 rad/s, so e, Δe, e·Δe and Δe·Δe(t−1) are exact
// in float and double alike: every state decision must be the same, step by step. The outputs then differ by
// float rounding only: ~10 operations per step at |u| <= 200 rad/s² (one float ulp 1.5e-5), accumulated over
// the steps between two clamps at ±u_max (where both restart from the same value); 1e-3 rad/s² is ~70 ulps.
TEST(DclipidC, TheHsicRuleIsHsicStepStateByStateForBothPresets) {
  for (const HsicPreset preset : {HsicPreset::kCanonical, HsicPreset::kPaperLiteral}) {
    const HsicParams cpp{.kp = 20.0, .ki = 2.0, .kd = 0.01, .k1 = 2.0, .k2 = 0.5, .error_small_rad_s = 0.5,
                         .error_large_rad_s = 5.0, .output_limit_rad_s2 = 200.0, .preset = preset};
    const double dt_s = 1e-3;
    dclipid_params_t c{};
    c.rate_dt_s = static_cast<float>(dt_s);
    c.hsic_kp[0] = 20.0f, c.hsic_ki[0] = 2.0f, c.hsic_kd[0] = 0.01f, c.hsic_k1 = 2.0f, c.hsic_k2 = 0.5f;
    c.hsic_error_small_rad_s = 0.5f, c.hsic_error_large_rad_s = 5.0f, c.hsic_output_limit_rad_s2 = 200.0f;
    c.hsic_preset = preset == HsicPreset::kCanonical ? DCLIPID_PRESET_CANONICAL : DCLIPID_PRESET_PAPER_LITERAL;
    dclipid_hsic_state_t c_state{};
    double u = 0.0, e1 = 0.0, e2 = 0.0, de1 = 0.0, extremum = 0.0;
    std::mt19937 random(7);
    std::uniform_int_distribution<int> step(-40, 40);
    int e_64ths = 0;
    std::array<int, 7> seen{};
    double worst_output_difference = 0.0;
    for (int k = 0; k < 20000; ++k) {
      if (k % 7 != 0) e_64ths = std::clamp(e_64ths + step(random), -1000, 1000);  // every 7th step: Δe = 0
      const double e = e_64ths / 64.0;
      const int lambda = HsicStep(cpp, dt_s, e, u, e1, e2, de1, extremum);
      const float c_u = dclipid_hsic_update(&c_state, &c, 0, static_cast<float>(e));
      ASSERT_EQ(c_state.state, lambda + 1) << "step " << k << ", e = " << e;
      ++seen[static_cast<std::size_t>(lambda)];
      worst_output_difference = std::max(worst_output_difference, std::abs(c_u - u));
    }
    EXPECT_LT(worst_output_difference, 1e-3);
    for (int lambda = 0; lambda < 7; ++lambda) EXPECT_GT(seen[static_cast<std::size_t>(lambda)], 0) << "lambda" << lambda + 1;
  }
}

TEST(DclipidC, ResetStartsInHover) {
  dclipid_module_arm();
  const dclipid_state_t* s = dclipid_module_state();
  const dclipid_params_t* p = dclipid_module_params();
  for (int i = 0; i < 4; ++i) EXPECT_EQ(s->last_command_rad_s[i], p->hover_speed_rad_s);
  // At rest at the setpoint the step commands the hover speed (all four rotors alike).
  dclipid_input_t in{};
  in.attitude_WB[0] = 1.0f;
  float out[4];
  dclipid_module_tick(&in, out);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(out[i], p->hover_speed_rad_s, 1e-3f);
}

// The bundled header (generated from the bundled gains) compiled into the C module, against the C++
// controller built from the same gains file: the whole path gains YAML → export → C compiler → step.
TEST(DclipidC, BundledModuleAgreesWithCppOnThePaperStep) {
  const Airframe airframe = quadtune::LoadAirframe(Config("airframes/paper_table1.yaml"));
  const auto params = std::get<DclipidParams>(quadtune::LoadGains(Config("gains/dclipid_paper_table1.yaml"), "dclipid", &airframe));
  dclipid_module_arm();
  const TwinRun run = FlyStep(airframe, params, ModuleStep, nullptr, {1, 1, 1}, 10.0);
  EXPECT_FALSE(run.diverged);
  EXPECT_EQ(run.updates, 10001);
  EXPECT_LT(run.max_difference, kCommandTolerance_rad_s);
  // The run exercises more than the small-error band of the rule base.
  EXPECT_GT(run.roll_states[0], 0u);
  EXPECT_GT(run.roll_states[2] + run.roll_states[5] + run.roll_states[6], 0u);
}

// Loops at 50/250/500 Hz (the schedule) and the paper_literal rule table, through the export plan.
TEST(DclipidC, AgreesWithCppWithDividedLoopRatesAndBothPresets) {
  const Airframe airframe = quadtune::LoadAirframe(Config("airframes/px4_x500.yaml"));
  auto params = std::get<DclipidParams>(quadtune::LoadGains(Config("gains/dclipid_px4_x500.yaml"), "dclipid", &airframe));
  for (HsicPreset preset : {HsicPreset::kCanonical, HsicPreset::kPaperLiteral}) {
    params.preset = preset;
    LocalC c{.params = ParamsFromPlan(quadtune::ConvertToDclipidC(params, airframe)), .state = {}};
    EXPECT_EQ(c.params.attitude_every, 2);
    EXPECT_EQ(c.params.position_every, 5);
    dclipid_reset(&c.state, &c.params);
    const TwinRun run = FlyStep(airframe, params, LocalStep, &c, {1, 1, 1}, 10.0);
    EXPECT_FALSE(run.diverged);
    EXPECT_LT(run.max_difference, kCommandTolerance_rad_s) << (preset == HsicPreset::kCanonical ? "canonical" : "paper_literal");
  }
}

}  // namespace
}  // namespace quadtune
