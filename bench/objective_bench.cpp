// Cost of one objective evaluation for the default problem (DCLIPID on the paper airframe, step and
// 19 s sine, nominal + 1 perturbed airframe), split by scenario, and the price of measuring next to
// simulating (the one-pass ScenarioMeter per sample). BM_ObjectiveEvaluation_cascade_robust: a paper-form
// cascade on the lagged airframe over nominal + 5 spread airframes × (10 s step, 20 s wind hover) = 12
// runs, with the runs flown one by one (lanes:0) or eight at a time as SIMD lanes (lanes:1), 1 thread.
#include <benchmark/benchmark.h>

#include "cost/objective.hpp"
#include "cost/run.hpp"
#include "tests/core/paper_airframe.hpp"

namespace quadtune {
namespace {

Scenario ShortSine() {
  Scenario s = PaperSineScenario();
  s.duration_s = 19.0;
  return s;
}

Problem DefaultProblem() {
  Problem p;
  p.airframe = test::PaperAirframe();
  p.initial = DclipidParams{};
  p.tuned_parameters = {"position_tanh.x.gain_1_s", "hsic.k1"};
  p.scenarios = {{PaperStepScenario(), 1.0}, {ShortSine(), 1.0}};
  p.spread = {.samples = 1, .mass_fraction = 0.1, .inertia_fraction = 0.1, .seed = 1};
  p.limits.max_overshoot_percent = 30;
  p.limits.max_saturated_fraction = 0.05;
  return p;
}

void RunOne(benchmark::State& state, const Scenario& scenario) {
  const Airframe airframe = test::PaperAirframe();
  const ControllerParams params = DclipidParams{};
  for (auto _ : state) benchmark::DoNotOptimize(RunScenario(airframe, params, scenario).result.end_time_s);
  state.SetItemsProcessed(state.iterations() * std::lround(scenario.duration_s * 1000.0));
}

void BM_ObjectiveScenario_step(benchmark::State& s) { RunOne(s, PaperStepScenario()); }
void BM_ObjectiveScenario_sine19s(benchmark::State& s) { RunOne(s, ShortSine()); }

void BM_ObjectiveEvaluation(benchmark::State& state) {
  const Objective objective(DefaultProblem());
  const Eigen::VectorXd x = objective.InitialVector();
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(objective.Evaluate(x, threads));
  state.counters["runs"] = objective.runs_per_evaluation();
}

Problem CascadeRobustProblem() {
  Problem p;
  p.airframe = test::GoldenAirframe();
  p.initial = CascadeParams{};
  p.tuned_parameters = {"position_p.x", "velocity_pid.x.kp", "rate_pid.roll.kp"};
  Scenario hover = PaperWindHoverScenario();
  hover.duration_s = 20.0;
  p.scenarios = {{PaperStepScenario(), 1.0}, {hover, 1.0}};
  p.spread = {.samples = 5, .mass_fraction = 0.15, .inertia_fraction = 0.15, .motor_time_constant_fraction = 0.4,
              .motor_delay_fraction = 0.4, .seed = 7};
  return p;
}

void BM_ObjectiveEvaluation_cascade_robust(benchmark::State& state) {
  Objective objective(CascadeRobustProblem());
  objective.set_use_lanes(state.range(0) != 0);
  const Eigen::VectorXd x = objective.InitialVector();
  for (auto _ : state) benchmark::DoNotOptimize(objective.Evaluate(x, 1));
  state.counters["runs"] = objective.runs_per_evaluation();
}

// The meter alone on a synthetic sample stream: what measuring adds to each physics step.
void BM_ScenarioMeterPerSample(benchmark::State& state) {
  const Scenario scenario = PaperStepScenario();
  const Airframe airframe = test::PaperAirframe();
  ScenarioMeter meter(scenario, airframe);
  PlantState s;
  Setpoint sp;
  sp.position_W_m = Eigen::Vector3d::Ones();
  const Eigen::Vector4d command = Eigen::Vector4d::Constant(airframe.HoverSpeed());
  double t = 0.0;
  for (auto _ : state) {
    s.position_W_m.setConstant(1.0 - std::exp(-t));
    meter.Add(Sample{t, s, sp, command});
    t += 1e-3;
  }
  benchmark::DoNotOptimize(meter.Result({}).step);
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_ObjectiveScenario_step)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ObjectiveScenario_sine19s)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ObjectiveEvaluation)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ObjectiveEvaluation_cascade_robust)->ArgName("lanes")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ScenarioMeterPerSample);

}  // namespace
}  // namespace quadtune
