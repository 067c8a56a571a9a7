// Problem YAML: the bundled problems load as written; every bad input gives ONE line naming the file,
// the line and the key (the loader's own checks, and Problem/TunerOptions validation located at the key).
#include "io/problem_file.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "io/input_error.hpp"
#include "io/sha256.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/test_data.hpp"

namespace quadtune::app {
namespace {

using test::LineContaining;
using test::ReadFile;
using test::Replace;
using test::ScratchDir;
using test::WriteFile;

std::filesystem::path Config(const std::string& relative) { return quadtune::test::SourceDir() / "configs" / relative; }

// The bundled default problem with its paths made absolute, so that a copy can live anywhere.
std::string DefaultText() {
  std::string text = ReadFile(Config("problems/dclipid_paper.yaml"));
  text = Replace(text, "../airframes/paper_table1.yaml", Config("airframes/paper_table1.yaml").string());
  return Replace(text, "../gains/dclipid_paper_table1.yaml", Config("gains/dclipid_paper_table1.yaml").string());
}

struct Failure {
  std::string message;
  std::filesystem::path path;
  std::string text;
};

// Loads `text` as a problem file and returns the error (the test fails if there is none).
Failure Error(const ScratchDir& dir, const std::string& text) {
  const auto path = WriteFile(dir / "problem.yaml", text);
  try {
    (void)ReadProblemFile(path);
  } catch (const InputError& e) {
    EXPECT_ONE_LINE(std::string(e.what()));
    return {e.what(), path, text};
  }
  ADD_FAILURE() << "loaded without error";
  return {"", path, text};
}

// The message starts with FILE:LINE: KEY: where LINE is the first line of the text containing `at`.
void ExpectAt(const Failure& f, const std::string& at, const std::string& key) {
  const int line = LineContaining(f.text, at);
  ASSERT_GT(line, 0) << at;
  EXPECT_EQ(f.message.rfind(f.path.string() + ":" + std::to_string(line) + ": " + key + ": ", 0), 0u) << f.message;
}

void ExpectContains(const Failure& f, const std::string& part) {
  EXPECT_NE(f.message.find(part), std::string::npos) << f.message;
}

TEST(ProblemFile, DefaultProblemLoadsAsWritten) {
  const ProblemFile file = ReadProblemFile(DefaultProblemPath());
  const Problem& p = file.problem;
  EXPECT_EQ(p.name, "dclipid_paper");
  EXPECT_EQ(FamilyName(p.initial), "dclipid");
  EXPECT_EQ(p.airframe.name, "paper_table1");
  EXPECT_EQ(p.tuned_parameters.size(), 12u);
  EXPECT_EQ(p.tuned_parameters.front(), "position_tanh.x.gain_1_s");
  ASSERT_EQ(p.ties.size(), 4u);
  EXPECT_EQ(p.ties[0], std::make_pair(std::string("position_tanh.y.gain_1_s"), std::string("position_tanh.x.gain_1_s")));
  EXPECT_TRUE(p.bounds.empty());
  ASSERT_EQ(p.scenarios.size(), 2u);
  EXPECT_EQ(p.scenarios[0].scenario.name, "step");
  EXPECT_EQ(p.scenarios[0].scenario.duration_s, 10.0);
  EXPECT_EQ(p.scenarios[1].scenario.kind, ScenarioKind::kSine);
  EXPECT_EQ(p.scenarios[1].scenario.duration_s, 19.0);
  EXPECT_EQ(p.spread.samples, 1);
  EXPECT_EQ(p.spread.mass_fraction, 0.1);
  EXPECT_EQ(p.limits.max_overshoot_percent, 30.0);
  EXPECT_EQ(p.limits.max_saturated_fraction, 0.05);
  EXPECT_EQ(file.options.threads, 2);
  EXPECT_TRUE(file.options.run_global && file.options.run_local);
  EXPECT_EQ(file.options.global.algorithm, "GN_DIRECT_L");
  EXPECT_GT(file.options.global.max_evaluations, 0);
  EXPECT_EQ(file.options.local.algorithm, "LN_BOBYQA");
  EXPECT_EQ(file.options.global.relative_x_tolerance, 0.0);  // TunerOptions' default kept: spend the budget
  EXPECT_EQ(file.airframe_path, Config("airframes/paper_table1.yaml").lexically_normal());
  EXPECT_TRUE(file.notes.empty()) << file.notes.front();
}

TEST(ProblemFile, EveryBundledProblemLoads) {
  for (const char* name :
       {"dclipid_paper", "cascade_paper", "cascade_robust_lag", "cascade_px4_x500", "cascade_lag_margins"}) {
    const std::filesystem::path path = ResolveProblemPath(name);
    EXPECT_EQ(path, Config(std::string("problems/") + name + ".yaml")) << name;
    ProblemFile file;
    ASSERT_NO_THROW(file = ReadProblemFile(path)) << name;
    EXPECT_EQ(file.problem.name, name);
    EXPECT_FALSE(file.problem.scenarios.empty());
  }
  const ProblemFile robust = ReadProblemFile(ResolveProblemPath("cascade_robust_lag"));
  EXPECT_EQ(robust.problem.scenarios[1].scenario.kind, ScenarioKind::kHover);
  EXPECT_EQ(robust.problem.scenarios[1].scenario.duration_s, 50.0);
  EXPECT_EQ(robust.problem.spread.samples, 5);
  EXPECT_EQ(robust.options.global.algorithm, "GN_CRS2_LM");
}

TEST(ProblemFile, OptionalSectionsAndOverrides) {
  ScratchDir dir;
  std::string text = DefaultText();
  text = Replace(text, "  - {name: step, weight: 1.0}",
                 "  - {name: step, weight: 2.5, amplitude_m: [0.5, 0, 1], duration_s: 8}\n"
                 "  - {name: step, label: small-step, amplitude_m: [0.1, 0.1, 0.1]}\n"
                 "  - {name: wind-hover, duration_s: 45, seed: 3}");
  text = Replace(text, "bounds: {}", "bounds: {hsic.k1: [1.2, 2.5], position_tanh.x.gain_1_s: [1, 8]}");
  text = Replace(text, "  threads: 2\n", "  threads: 1\n");
  text = Replace(text, "  local: {algorithm: LN_BOBYQA", "  local: {enabled: false, algorithm: LN_SBPLX");
  text += "simulation: {physics_rate_hz: 2000, max_tilt_deg: 80}\n";
  const ProblemFile file = ReadProblemFile(WriteFile(dir / "p.yaml", text));
  const Problem& p = file.problem;
  ASSERT_EQ(p.scenarios.size(), 4u);
  EXPECT_EQ(p.scenarios[0].weight, 2.5);
  EXPECT_EQ(p.scenarios[0].scenario.amplitude_m, Eigen::Vector3d(0.5, 0.0, 1.0));
  EXPECT_EQ(p.scenarios[0].scenario.duration_s, 8.0);
  EXPECT_EQ(p.scenarios[1].scenario.name, "small-step");
  EXPECT_EQ(p.scenarios[1].weight, 1.0);
  EXPECT_EQ(p.scenarios[2].scenario.kind, ScenarioKind::kHover);
  EXPECT_EQ(p.scenarios[2].scenario.environment.seed, 3u);
  ASSERT_EQ(p.bounds.size(), 2u);
  EXPECT_EQ(p.bounds[0].first, "hsic.k1");
  EXPECT_EQ(p.bounds[0].second, std::make_pair(1.2, 2.5));
  EXPECT_EQ(p.simulation.physics_rate_hz, 2000.0);
  EXPECT_DOUBLE_EQ(p.simulation.max_tilt_rad, 80.0 * M_PI / 180.0);
  EXPECT_EQ(file.options.threads, 1);
  EXPECT_FALSE(file.options.run_local);
  EXPECT_EQ(file.options.local.algorithm, "LN_SBPLX");
}

TEST(ProblemFile, InitialGainsOutsideTheBoundsAreANote) {
  ScratchDir dir;
  const std::string text = Replace(DefaultText(), "bounds: {}", "bounds: {hsic.k1: [2.5, 3]}");
  const ProblemFile file = ReadProblemFile(WriteFile(dir / "p.yaml", text));
  ASSERT_EQ(file.notes.size(), 1u);
  EXPECT_NE(file.notes[0].find("hsic.k1 = 2 lies outside its search bounds [2.5, 3]"), std::string::npos)
      << file.notes[0];
}

TEST(ProblemFile, UnknownScenario) {
  ScratchDir dir;
  const auto f = Error(dir, Replace(DefaultText(), "{name: step, weight: 1.0}", "{name: stairs, weight: 1.0}"));
  ExpectAt(f, "{name: stairs", "scenarios[0].name");
  ExpectContains(f, "expected step, sine, waypoint or wind-hover, found 'stairs'");
}

TEST(ProblemFile, NegativeWeight) {
  ScratchDir dir;
  const auto f = Error(dir, Replace(DefaultText(), "{name: sine, weight: 1.0", "{name: sine, weight: -1"));
  ExpectAt(f, "{name: sine, weight: -1", "scenarios[1].weight");
  ExpectContains(f,
                 "expected a weight from 0 to 1e+06 (only ratios matter; far larger ones overflow the cost), found -1");
}

TEST(ProblemFile, WeightsThatOverflowTheCostOrZeroItAreRefused) {
  ScratchDir dir;
  // 1e308 makes every cost inf (and the tuner's report "inf -> inf").
  for (const std::string& weight : std::vector<std::string>{"1e308", "1.0e7"}) {
    const auto f = Error(dir, Replace(DefaultText(), "{name: sine, weight: 1.0", "{name: sine, weight: " + weight));
    ExpectAt(f, "{name: sine, weight: " + weight, "scenarios[1].weight");
    ExpectContains(f, "expected a weight from 0 to 1e+06");
  }
  // A weight of 1e6 is the most there is; 0 leaves a scenario out, but not all of them.
  const std::string largest = Replace(DefaultText(), "{name: sine, weight: 1.0", "{name: sine, weight: 1e6");
  EXPECT_EQ(ReadProblemFile(WriteFile(dir / "largest.yaml", largest)).problem.scenarios[1].weight, 1e6);
  const std::string one_zero = Replace(DefaultText(), "{name: sine, weight: 1.0", "{name: sine, weight: 0");
  EXPECT_EQ(ReadProblemFile(WriteFile(dir / "zero.yaml", one_zero)).problem.scenarios[1].weight, 0.0);
  const auto f = Error(dir, Replace(one_zero, "{name: step, weight: 1.0}", "{name: step, weight: 0.0}"));
  ExpectAt(f, "scenarios:", "scenarios");
  ExpectContains(f, "expected a scenario with a weight above 0 (all weights 0 make every cost 0), found all 0");
}

TEST(ProblemFile, NameIsPlainAscii) {
  ScratchDir dir;
  // Letters outside ASCII, bytes that are no UTF-8, and a folder's own names would all name the output folder.
  const std::vector<std::string> names = {"caf\xC3\xA9", "bad\xFF", "a b", "a/b", "..", "\"x\\u0001\""};
  for (const std::string& name : names) {
    const auto f = Error(dir, Replace(DefaultText(), "name: dclipid_paper", "name: " + name));
    ExpectAt(f, "name: " + name, "name");
    ExpectContains(f, "expected a name of letters, digits, '.', '_' or '-' in ASCII (it names the output folder)");
  }
  EXPECT_EQ(ReadProblemFile(WriteFile(dir / "p.yaml", Replace(DefaultText(), "name: dclipid_paper", "name: v1.2_A-b")))
                .problem.name,
            "v1.2_A-b");
}

TEST(ProblemFile, BoundLowerAboveUpper) {
  ScratchDir dir;
  const auto f = Error(dir, Replace(DefaultText(), "bounds: {}", "bounds:\n  hsic.k1: [2.5, 1.5]"));
  ExpectAt(f, "hsic.k1: [2.5, 1.5]", "bounds.hsic.k1");
  ExpectContains(f, "expected [lower, upper] with lower <= upper, found [2.5, 1.5]");
}

TEST(ProblemFile, BoundOutsideTheValidRangeOrOfAnUnsearchedParameter) {
  ScratchDir dir;
  auto f = Error(dir, Replace(DefaultText(), "bounds: {}", "bounds:\n  hsic.k2: [0.1, 1.5]"));
  ExpectAt(f, "hsic.k2: [0.1, 1.5]", "bounds.hsic.k2");
  ExpectContains(f, "inside the valid range [0, 1]");
  f = Error(dir, Replace(DefaultText(), "bounds: {}", "bounds:\n  position_tanh.y.gain_1_s: [1, 2]"));
  ExpectAt(f, "position_tanh.y.gain_1_s: [1, 2]", "bounds.position_tanh.y.gain_1_s");
  ExpectContains(f, "not searched");
  f = Error(dir, Replace(DefaultText(), "bounds: {}", "bounds:\n  hsic.k1: [1, two]"));
  ExpectAt(f, "hsic.k1: [1, two]", "bounds.hsic.k1[1]");
}

TEST(ProblemFile, UnknownParameterName) {
  ScratchDir dir;
  auto f = Error(dir, Replace(DefaultText(), "  - hsic.k2\n", "  - hsic.kk2\n"));
  ExpectAt(f, "  - hsic.kk2", "tune[9]");
  ExpectContains(f, "expected a tunable parameter of dclipid, found 'hsic.kk2' (did you mean 'hsic.k2'?)");
  f = Error(dir, Replace(DefaultText(), "  - hsic.k2\n", "  - loop_rates_hz.rate\n"));
  ExpectAt(f, "  - loop_rates_hz.rate", "tune[9]");
  ExpectContains(f, "a field of dclipid that is not tunable");
  f = Error(dir, Replace(DefaultText(), "  - hsic.k2\n", "  - hsic.k1\n"));
  ExpectContains(f, "each parameter once");
}

TEST(ProblemFile, TieErrors) {
  ScratchDir dir;
  auto f = Error(dir, Replace(DefaultText(), "position_tanh.y.gain_1_s: position_tanh.x.gain_1_s",
                              "position_tanh.y.gain_1_s: position_tanh.x.gain"));
  ExpectAt(f, "position_tanh.y.gain_1_s: position_tanh.x.gain", "tie.position_tanh.y.gain_1_s");
  f = Error(dir, Replace(DefaultText(), "position_tanh.y.gain_1_s: position_tanh.x.gain_1_s",
                         "hsic.k2: position_tanh.x.gain_1_s"));
  ExpectAt(f, "hsic.k2: position_tanh.x.gain_1_s", "tie.hsic.k2");
  ExpectContains(f, "not also in tune");
  f = Error(dir, Replace(DefaultText(), "position_tanh.y.gain_1_s: position_tanh.x.gain_1_s",
                         "position_tanh.y.gain_1_s: position_tanh.x.limit_m_s"));
  ExpectContains(f, "expected a leader in the follower's unit (1/s)");
}

TEST(ProblemFile, MarginLimits) {
  const ProblemFile bundled = ReadProblemFile(ResolveProblemPath("cascade_lag_margins"));
  const HardLimits& l = bundled.problem.limits;
  EXPECT_TRUE(l.HasMarginLimits());
  EXPECT_EQ(l.margins.min_gain_margin_db, 6.0);
  EXPECT_EQ(l.margins.min_phase_margin_deg, 45.0);
  EXPECT_EQ(l.margins.max_peak_sensitivity_db, 6.0);
  const std::vector<LoopId> rate = {{LoopId::Kind::kRate, 0}, {LoopId::Kind::kRate, 1}, {LoopId::Kind::kRate, 2}};
  EXPECT_EQ(l.margin_loops, rate);
  EXPECT_FALSE(ReadProblemFile(ResolveProblemPath("dclipid_paper")).problem.limits.HasMarginLimits());

  ScratchDir dir;
  const std::string limits = "  max_saturated_fraction: 0.05\n";
  auto with = [&](const std::string& extra) { return Replace(DefaultText(), limits, limits + extra); };
  // Only a phase-margin limit, on two named loops; margin_loops defaults to the rate loops.
  ProblemFile file = ReadProblemFile(
      WriteFile(dir / "p.yaml", with("  min_phase_margin_deg: 40\n  margin_loops: [rate_roll, position_z]\n")));
  EXPECT_EQ(file.problem.limits.margins.min_phase_margin_deg, 40.0);
  EXPECT_FALSE(std::isfinite(file.problem.limits.margins.min_gain_margin_db));  // off
  const std::vector<LoopId> two = {{LoopId::Kind::kRate, 0}, {LoopId::Kind::kPosition, 2}};
  EXPECT_EQ(file.problem.limits.margin_loops, two);
  file = ReadProblemFile(WriteFile(dir / "p.yaml", with("  max_peak_sensitivity_db: 6\n  margin_loops: position\n")));
  EXPECT_EQ(file.problem.limits.margin_loops.size(), 3u);
  EXPECT_EQ(file.problem.limits.margin_loops[2], (LoopId{LoopId::Kind::kPosition, 2}));
  file = ReadProblemFile(WriteFile(dir / "p.yaml", with("  min_gain_margin_db: 6\n")));
  EXPECT_EQ(file.problem.limits.margin_loops, rate);

  // Bad values and keys: one line at the key.
  auto f = Error(dir, with("  min_gain_margin_db: -3\n"));
  ExpectAt(f, "min_gain_margin_db: -3", "limits.min_gain_margin_db");
  ExpectContains(f, "expected a value in [0, 1000] dB, found -3");
  f = Error(dir, with("  min_phase_margin_deg: 200\n"));
  ExpectAt(f, "min_phase_margin_deg: 200", "limits.min_phase_margin_deg");
  f = Error(dir, with("  max_peak_sensitivity_db: -1\n"));
  ExpectAt(f, "max_peak_sensitivity_db: -1", "limits.max_peak_sensitivity_db");
  f = Error(dir, with("  min_gain_margin: 6\n"));
  ExpectAt(f, "min_gain_margin: 6", "limits.min_gain_margin");
  ExpectContains(f, "found an unknown key");
  ExpectContains(f, "min_gain_margin_db");  // the known keys are listed
  f = Error(dir, with("  min_gain_margin_db: 6\n  margin_loops: [rate, velocity]\n"));
  ExpectAt(f, "margin_loops", "limits.margin_loops[1]");
  ExpectContains(f, "found 'velocity'");
  f = Error(dir, with("  min_gain_margin_db: 6\n  margin_loops: [rate, rate_yaw]\n"));
  ExpectContains(f, "expected each loop once");
  f = Error(dir, with("  margin_loops: [rate]\n"));
  ExpectAt(f, "margin_loops", "limits.margin_loops");
  ExpectContains(f, "margin_loops alone");
}

TEST(ProblemFile, UnknownKey) {
  ScratchDir dir;
  auto f = Error(dir, DefaultText() + "colour: blue\n");
  ExpectAt(f, "colour: blue", "colour");
  ExpectContains(f, "found an unknown key");
  ExpectContains(f, "tune");  // the known keys are listed
  f = Error(dir, Replace(DefaultText(), "{name: sine, weight: 1.0, duration_s: 19.0}",
                         "{name: sine, weight: 1.0, duraton_s: 19.0}"));
  ExpectAt(f, "duraton_s", "scenarios[1].duraton_s");
  f = Error(dir, Replace(DefaultText(), "  mass_fraction: 0.1\n", "  mass_fractoin: 0.1\n"));
  ExpectAt(f, "mass_fractoin", "spread.mass_fractoin");
  f = Error(dir, Replace(DefaultText(), "{algorithm: LN_BOBYQA,", "{algorithm: LN_BOBYQA, tolerance: 1,"));
  ExpectAt(f, "tolerance: 1", "optimizer.local.tolerance");
}

TEST(ProblemFile, MissingAirframeFile) {
  ScratchDir dir;
  const auto f = Error(dir, Replace(DefaultText(), Config("airframes/paper_table1.yaml").string(), "no/such/airframe.yaml"));
  ExpectAt(f, "airframe: no/such", "airframe");
  ExpectContains(f, "expected an existing airframe file, found no such file 'no/such/airframe.yaml'");
  ExpectContains(f, (dir / "no/such/airframe.yaml").string());  // resolved against the problem's folder
}

TEST(ProblemFile, GainsFileForAnotherFamily) {
  ScratchDir dir;
  auto f = Error(dir, Replace(DefaultText(), "gains: ", "controller: cascade\ngains: "));
  ExpectAt(f, "gains: ", "gains");
  ExpectContains(f, "expected a gains file for cascade (controller: cascade), found");
  ExpectContains(f, "a gains file for dclipid");
  // Without controller: the tuned names give it away.
  f = Error(dir, Replace(DefaultText(), "dclipid_paper_table1.yaml", "cascade_paper_table1.yaml"));
  ExpectAt(f, "  - position_tanh.x.gain_1_s", "tune[0]");
  ExpectContains(f, "expected a tunable parameter of cascade, found 'position_tanh.x.gain_1_s', a parameter of dclipid");
}

TEST(ProblemFile, OptimizerErrors) {
  ScratchDir dir;
  auto f = Error(dir, Replace(DefaultText(), "algorithm: GN_DIRECT_L", "algorithm: GN_DIRECTISSIMO"));
  ExpectAt(f, "GN_DIRECTISSIMO", "optimizer.global.algorithm");
  ExpectContains(f, "expected one of ");
  ExpectContains(f, "GN_CRS2_LM");
  f = Error(dir, Replace(DefaultText(), "max_evaluations: 400", "max_evaluations: 0"));
  ExpectAt(f, "max_evaluations: 0", "optimizer.local.max_evaluations");
  ExpectContains(f, "expected an evaluation budget (a whole number from 1 to 100000000), found 0");
  f = Error(dir, Replace(DefaultText(), "  threads: 2\n", "  threads: 0.5\n"));
  ExpectAt(f, "threads: 0.5", "optimizer.threads");
  f = Error(dir, Replace(Replace(DefaultText(), "global: {", "global: {enabled: false, "), "local: {",
                         "local: {enabled: false, "));
  ExpectContains(f, "at least one stage enabled");
}

TEST(ProblemFile, ValidationMessagesAreLocated) {
  ScratchDir dir;
  // Problem::Validate's message (the airframe has no identified motor intervals) at the key's line.
  const auto f = Error(dir, Replace(DefaultText(), "  seed: 1\nlimits:", "  seed: 1\n  motor_from_identified_intervals: true\nlimits:"));
  ExpectAt(f, "motor_from_identified_intervals", "spread.motor_from_identified_intervals");
  ExpectContains(f, "run quadtune identify");
}

TEST(ProblemFile, AirframeIntervalsFlag) {
  ScratchDir dir;
  // The key parses (default false), with an airframe that carries an identified c_T interval.
  const std::string airframe =
      Replace(ReadFile(Config("airframes/paper_table1.yaml")), "\nthrust_coefficient_N_per_rad2_s2:",
              "\nthrust_coefficient_ci95_N_per_rad2_s2: [3.0e-5, 3.2e-5]\n"
              "thrust_coefficient_N_per_rad2_s2:");
  const auto airframe_path = WriteFile(dir / "identified.yaml", airframe);
  const std::string text =
      Replace(DefaultText(), Config("airframes/paper_table1.yaml").string(), airframe_path.string());
  EXPECT_FALSE(ReadProblemFile(WriteFile(dir / "p.yaml", text)).problem.spread.airframe_from_identified_intervals);
  const std::string on =
      Replace(text, "  seed: 1\nlimits:", "  seed: 1\n  airframe_from_identified_intervals: true\nlimits:");
  const ProblemFile file = ReadProblemFile(WriteFile(dir / "p.yaml", on));
  EXPECT_TRUE(file.problem.spread.airframe_from_identified_intervals);
  EXPECT_FALSE(file.problem.spread.motor_from_identified_intervals);
  ASSERT_TRUE(file.problem.airframe.thrust_coefficient_ci95_N_per_rad2_s2.has_value());
  EXPECT_EQ(file.problem.airframe.thrust_coefficient_ci95_N_per_rad2_s2->hi, 3.2e-5);
  const std::string off =
      Replace(text, "  seed: 1\nlimits:", "  seed: 1\n  airframe_from_identified_intervals: false\nlimits:");
  EXPECT_FALSE(ReadProblemFile(WriteFile(dir / "p.yaml", off)).problem.spread.airframe_from_identified_intervals);
  auto f = Error(dir, Replace(on, "airframe_from_identified_intervals: true", "airframe_from_identified_intervals: 1"));
  ExpectAt(f, "airframe_from_identified_intervals", "spread.airframe_from_identified_intervals");
  ExpectContains(f, "expected true or false, found '1'");

  // Problem::Validate's message (the bundled airframe has no body intervals) at the key's line.
  f = Error(dir, Replace(DefaultText(),
                         "  seed: 1\nlimits:", "  seed: 1\n  airframe_from_identified_intervals: true\nlimits:"));
  ExpectAt(f, "airframe_from_identified_intervals", "spread.airframe_from_identified_intervals");
  ExpectContains(f, "the airframe has no inertia/thrust/torque *_ci95 intervals (run quadtune identify --vehicle)");
}

TEST(ProblemFile, ScenarioErrors) {
  ScratchDir dir;
  auto f = Error(dir, Replace(DefaultText(), "duration_s: 19.0", "duration_s: 9"));
  ExpectAt(f, "duration_s: 9", "scenarios[1].duration_s");
  ExpectContains(f, "at least two periods");
  f = Error(dir, Replace(DefaultText(), "duration_s: 19.0", "duration_s: -3"));
  ExpectAt(f, "duration_s: -3", "scenarios[1].duration_s");
  f = Error(dir, Replace(DefaultText(), "{name: sine, weight: 1.0, duration_s: 19.0}", "{name: step}"));
  ExpectContains(f, "each scenario once (add label: to tell two step scenarios apart)");
  f = Error(dir, Replace(DefaultText(), "{name: step, weight: 1.0}", "{name: wind-hover, amplitude_m: [1, 1, 1]}"));
  ExpectAt(f, "amplitude_m", "scenarios[0].amplitude_m");  // a hover has no amplitude
  std::string no_scenarios = DefaultText();
  no_scenarios = Replace(no_scenarios, "  - {name: step, weight: 1.0}", "");
  no_scenarios = Replace(no_scenarios, "  - {name: sine, weight: 1.0, duration_s: 19.0}", "");
  f = Error(dir, no_scenarios);
  ExpectContains(f, "scenarios: expected a list of scenarios");
}

TEST(ProblemFile, SimulationRateMustFitTheLoops) {
  ScratchDir dir;
  const auto f = Error(dir, DefaultText() + "simulation: {physics_rate_hz: 1500}\n");
  ExpectAt(f, "physics_rate_hz: 1500", "simulation.physics_rate_hz");
  ExpectContains(f, "whole multiple of the controller's innermost loop rate");
}

TEST(ProblemFile, WrongKindsOfFile) {
  ScratchDir dir;
  Failure f = Error(dir, ReadFile(Config("airframes/paper_table1.yaml")));
  ExpectContains(f, "an airframe file");
  f = Error(dir, ReadFile(Config("gains/dclipid_paper_table1.yaml")));
  ExpectContains(f, "a gains file");
  f = Error(dir, "name: [unclosed\n");
  ExpectContains(f, "expected valid YAML");
  try {
    (void)ReadProblemFile(dir / "absent.yaml");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos) << e.what();
  }
}

TEST(Sha256, KnownDigests) {
  // FIPS 180-4 examples, and a message that crosses the 56-byte padding boundary.
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

}  // namespace
}  // namespace quadtune::app

namespace quadtune::app {
namespace {

TEST(ProblemFile, FirmwareKeys) {
  ScratchDir dir;
  const std::string text = DefaultText();
  const auto unknown = Error(dir, Replace(text, "name: dclipid_paper", "name: dclipid_paper\nfirmware: inav"));
  ExpectAt(unknown, "firmware: inav", "firmware");
  ExpectContains(unknown, "expected px4, ardupilot, betaflight or none, found 'inav'");
  const auto cutoff = Error(dir, Replace(text, "name: dclipid_paper", "name: dclipid_paper\nfirmware_gyro_cutoff_hz: 40"));
  ExpectAt(cutoff, "firmware_gyro_cutoff_hz", "firmware_gyro_cutoff_hz");
  ExpectContains(cutoff, "expected a firmware: px4, ardupilot or betaflight beside it");
  // Named, it is read as it is; the DCLIPID gains are refused for PX4 only when tuning (firmware/search_space).
  const auto path = WriteFile(dir / "named.yaml", Replace(text, "name: dclipid_paper",
                                                          "name: dclipid_paper\nfirmware: none"));
  EXPECT_EQ(ReadProblemFile(path).problem.firmware, Firmware::kNone);
}


TEST(ProblemFileValidation, TheValidationSectionIsReadWithItsCorrelations) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "problem.yaml",
                              DefaultText() +
                                  "validation:\n"
                                  "  latency_s: {distribution: uniform, min: 0, max: 0.002}\n"
                                  "  mass_factor: {distribution: normal, sigma: 0.05, max: 1.2}\n"
                                  "  inertia_factor: {distribution: normal, sigma: 0.05}\n"
                                  "  correlations: {mass_factor: {inertia_factor: 0.6}}\n");
  const ProblemFile file = ReadProblemFile(path);
  ASSERT_TRUE(file.validation.has_value());
  const Dispersions& d = *file.validation;
  ASSERT_EQ(d.quantities.size(), 3u);
  EXPECT_EQ(d.quantities[0].kind, DispersedKind::kMassFactor);  // the order of DispersibleQuantities
  EXPECT_EQ(d.quantities[0].distribution, DispersedQuantity::Distribution::kNormal);
  EXPECT_EQ(d.quantities[0].upper, 1.2);
  EXPECT_TRUE(std::isnan(d.quantities[0].mean));  // the nominal value, filled when resolved
  EXPECT_EQ(d.quantities[2].kind, DispersedKind::kLatency);
  EXPECT_EQ(d.quantities[2].upper, 0.002);
  ASSERT_EQ(d.correlations.size(), 1u);
  EXPECT_EQ(d.correlations[0].rho, 0.6);
  EXPECT_FALSE(ReadProblemFile(WriteFile(dir / "plain.yaml", DefaultText())).validation.has_value());
}

TEST(ProblemFileValidation, BadDispersionsAreOneLineAtTheirKey) {
  ScratchDir dir;
  const std::string base = DefaultText() + "validation:\n";
  ExpectAt(Error(dir, base + "  mass_factor: {distribution: uniform, min: 0.9}\n"), "mass_factor:", "validation.mass_factor.max");
  ExpectAt(Error(dir, base + "  mass_factor: {distribution: uniform, min: 1.2, max: 0.9}\n"), "mass_factor:",
           "validation.mass_factor");
  ExpectAt(Error(dir, base + "  battery_sag: {distribution: normal, sigma: 0.1, mean: 0.95}\n"), "battery_sag:",
           "validation.battery_sag.mean");
  ExpectAt(Error(dir, base + "  motor_delay_s: {distribution: uniform, from_identified: true}\n"), "motor_delay_s:",
           "validation.motor_delay_s.from_identified");
  ExpectContains(Error(dir, base + "  mass_factor: {distribution: uniform, min: 0.9, max: 1.1}\n"
                                   "  correlations: {mass_factor: {mass_factor: 0.5}}\n"),
                 "expected two different quantities, found mass_factor twice");
}

TEST(ProblemFileSensors, TheProblemsSensorsReachEveryScenarioAndAScenarioMayChangeThem) {
  ScratchDir dir;
  std::string text = DefaultText();
  text = Replace(text, "  - {name: sine, weight: 1.0, duration_s: 19.0}",
                 "  - {name: sine, weight: 1.0, duration_s: 19.0, sensors: {latency_s: 0.004, gyro_noise_rad_s: 0}}");
  text += "sensors: {gyro_noise_rad_s: 0.01, gyro_cutoff_hz: 80}\n";
  const ProblemFile file = ReadProblemFile(WriteFile(dir / "problem.yaml", text));
  ASSERT_EQ(file.problem.scenarios.size(), 2u);
  const SensorParams& step = file.problem.scenarios[0].scenario.environment.sensors;
  EXPECT_EQ(step.gyro_noise_rad_s, 0.01);
  EXPECT_EQ(step.gyro_cutoff_hz, 80.0);
  EXPECT_EQ(step.latency_s, 0.0);
  const SensorParams& sine = file.problem.scenarios[1].scenario.environment.sensors;
  EXPECT_EQ(sine.gyro_noise_rad_s, 0.0);
  EXPECT_EQ(sine.gyro_cutoff_hz, 80.0);
  EXPECT_EQ(sine.latency_s, 0.004);
  // Without the key the sensors are ideal, as the bundled problems fly.
  EXPECT_TRUE(ReadProblemFile(WriteFile(dir / "plain.yaml", DefaultText())).problem.scenarios[0].scenario.environment.sensors.IsIdeal());
}

TEST(ProblemFileSensors, BadSensorsAreOneLineAtTheirKey) {
  ScratchDir dir;
  ExpectAt(Error(dir, DefaultText() + "sensors: {gyro_noise_rad_s: -1}\n"), "sensors:", "sensors.gyro_noise_rad_s");
  ExpectAt(Error(dir, DefaultText() + "sensors: {gyro_lpf: 1}\n"), "sensors:", "sensors.gyro_lpf");
  // 0.4 ms at 1 kHz physics would be rounded to no latency at all.
  ExpectContains(Error(dir, DefaultText() + "sensors: {latency_s: 0.0004}\n"),
                 "sensors.latency_s: expected a whole number of physics steps (1 ms at 1000 Hz), found 0.4 ms");
  // A cut-off above the Nyquist frequency of the 1 kHz physics, on the scenario that has it.
  const Failure nyquist = Error(dir, Replace(DefaultText(), "  - {name: step, weight: 1.0}",
                                             "  - {name: step, weight: 1.0, sensors: {gyro_cutoff_hz: 600}}"));
  ExpectContains(nyquist, "scenarios[0].sensors.gyro_cutoff_hz: expected 0 (off) or a cutoff below half the physics rate");
}

}  // namespace
}  // namespace quadtune::app
