// `quadtune tune` run in-process: bad input and bad command lines give one line and the right exit
// code before any tuning; a short run of the default problem lowers the cost below the bundled gains'
// and writes gains that fly every run of the problem; results are bit-identical for the seed and for
// any thread count; --resume replays the checkpoint (after a smaller budget, or after Ctrl-C).
// Budgets are small (24-60 evaluations of the default problem, 1-2 s of CPU each) to keep the file fast.
#include "app/tune_command.hpp"

#include <atomic>
#include <chrono>
#include <csignal>
#include <thread>

#include <gtest/gtest.h>

#include "app/cli.hpp"
#include "io/gains_file.hpp"
#include "io/problem_file.hpp"
#include "io/sha256.hpp"
#include "analysis/margins.hpp"
#include "cost/objective.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/test_data.hpp"

namespace quadtune::app {
namespace {

using test::Cli;
using test::CliRun;
using test::CountLines;
using test::ReadFile;
using test::Replace;
using test::ScratchDir;
using test::WriteFile;

std::filesystem::path Config(const std::string& relative) { return quadtune::test::SourceDir() / "configs" / relative; }

CliRun Tune(const std::filesystem::path& out, std::vector<std::string> args) {
  std::vector<std::string> all = {"tune", "--out", out.string(), "--quiet"};
  all.insert(all.end(), args.begin(), args.end());
  return Cli(all);
}

// The first number after "key": at or after `from` in a JSON text (NaN if absent).
double JsonNumber(const std::string& json, const std::string& key, std::size_t from = 0) {
  const std::string needle = "\"" + key + "\":";
  const std::size_t at = json.find(needle, from);
  if (at == std::string::npos) return NAN;
  return std::stod(json.substr(at + needle.size()));
}
double StageNumber(const std::string& json, const std::string& stage, const std::string& key) {
  return JsonNumber(json, key, json.find("\"" + stage + "\":{\"enabled\""));
}

// The default problem with absolute paths, written to `dir` after `edit`.
std::filesystem::path EditedProblem(const ScratchDir& dir, const std::string& from, const std::string& to) {
  std::string text = ReadFile(Config("problems/dclipid_paper.yaml"));
  text = Replace(text, "../airframes/paper_table1.yaml", Config("airframes/paper_table1.yaml").string());
  text = Replace(text, "../gains/dclipid_paper_table1.yaml", Config("gains/dclipid_paper_table1.yaml").string());
  return WriteFile(dir / "problem.yaml", Replace(text, from, to));
}

void ExpectOneLineError(const CliRun& run, int code, const std::string& part) {
  EXPECT_EQ(run.code, code) << run.err;
  EXPECT_EQ(CountLines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find(part), std::string::npos) << run.err;
}

TEST(TuneCli, HelpTeachesEveryOption) {
  const auto run = Cli({"tune", "--help"});
  EXPECT_EQ(run.code, kExitOk);
  for (const char* option : {"--problem", "--budget", "--seed", "--threads", "--global", "--local", "--out", "--json",
                             "--force", "--resume", "--quiet", "dclipid_paper.yaml", "split 2:1", "checkpoint.csv",
                             "130 interrupted"}) {
    EXPECT_NE(run.out.find(option), std::string::npos) << option;
  }
}

TEST(TuneCli, BadCommandLinesAreUsageErrors) {
  ScratchDir dir;
  const auto out = dir / "out";
  ExpectOneLineError(Tune(out, {"--budget", "0"}), kExitUsage, "--budget: expected a total of 2..100000000 evaluations");
  ExpectOneLineError(Tune(out, {"--budget", "1"}), kExitUsage, "--budget");
  ExpectOneLineError(Tune(out, {"--global", "GN_NOPE"}), kExitUsage, "--global: expected one of AUGLAG, GN_CRS2_LM");
  ExpectOneLineError(Tune(out, {"--local", "LN_NOPE"}), kExitUsage, "--local: expected one of");
  ExpectOneLineError(Tune(out, {"--global", "none", "--local", "none"}), kExitUsage, "at least one stage");
  ExpectOneLineError(Tune(out, {"--threads", "0"}), kExitUsage, "--threads: expected 1..256, found 0");
  ExpectOneLineError(Tune(out, {"--seed", "-1"}), kExitUsage, "--seed");
  ExpectOneLineError(Tune(out, {"--bogus"}), kExitUsage, "bogus");
  EXPECT_FALSE(std::filesystem::exists(out));  // nothing was written
}

TEST(TuneCli, BadProblemFilesGiveOneLineNamingFileAndKey) {
  ScratchDir dir;
  const auto out = dir / "out";
  struct Case {
    std::string from, to, key;
  };
  const Case cases[] = {
      {"bounds: {}", "bounds: {hsic.k1: [2.5, 1.5]}", ": bounds.hsic.k1: expected [lower, upper] with lower <= upper"},
      {"algorithm: GN_DIRECT_L", "algorithm: GN_DIRECTISSIMO", ": optimizer.global.algorithm: expected one of"},
      {"max_evaluations: 400", "max_evaluations: 0", ": optimizer.local.max_evaluations: expected an evaluation budget"},
      {"{name: sine, weight: 1.0", "{name: sine, weight: -2",
       ": scenarios[1].weight: expected a weight from 0 to 1e+06"},
      {"{name: step,", "{name: hop,", ": scenarios[0].name: expected step, sine, waypoint or wind-hover"},
      {"  - hsic.k1\n", "  - hsic.k7\n", ": tune[8]: expected a tunable parameter of dclipid"},
  };
  for (const Case& c : cases) {
    const auto problem = EditedProblem(dir, c.from, c.to);
    const auto run = Tune(out, {"--problem", problem.string()});
    ExpectOneLineError(run, kExitBadInput, problem.string() + ":");
    EXPECT_NE(run.err.find(c.key), std::string::npos) << run.err;
  }
  ExpectOneLineError(Tune(out, {"--problem", (dir / "absent.yaml").string()}), kExitBadInput, "no such file");
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(TuneCli, OutputFolderRules) {
  ScratchDir dir;
  const auto out = dir / "out";
  std::filesystem::create_directories(out);
  WriteFile(out / "precious.txt", "keep me");
  ExpectOneLineError(Tune(out, {"--budget", "2"}), kExitBadInput, "pass --force");
  const auto empty = dir / "empty";
  std::filesystem::create_directories(empty);
  ExpectOneLineError(Tune(empty, {"--resume"}), kExitBadInput, "checkpoint.csv: expected the checkpoint of a stopped run");
  ExpectOneLineError(Cli({"tune", "--out", (out / "precious.txt").string()}), kExitBadInput,
                     "expected a folder for the outputs");
  EXPECT_EQ(ReadFile(out / "precious.txt"), "keep me");
}

// Loads gains.yaml of `out` and flies every scenario of the default problem on every airframe of its
// spread; returns the objective's cost of those gains.
double FlyEveryRun(const std::filesystem::path& out) {
  ProblemFile file = ReadProblemFile(DefaultProblemPath());
  const GainsFile gains = ReadGainsFile(out / "gains.yaml", "dclipid", &file.problem.airframe);
  const Problem& p = file.problem;
  int runs = 0;
  for (const ScenarioTerm& term : p.scenarios) {
    for (const Airframe& plant : SpreadAirframes(p.airframe, p.spread)) {
      const ScenarioFigures f = RunScenario(plant, p.airframe, gains.params, term.scenario, p.simulation, [](const Sample&) {});
      EXPECT_FALSE(f.result.diverged()) << term.scenario.name << ": " << ToString(f.result.status);
      ++runs;
    }
  }
  EXPECT_EQ(runs, 4);
  file.problem.initial = gains.params;
  const Objective objective(file.problem);
  return objective.Evaluate(objective.InitialVector());
}

TEST(TuneCli, ShortRunLowersTheCostFliesEveryRunAndIsTheSameForOneAndTwoThreads) {
  ScratchDir dir;
  const auto a = dir / "a";
  const auto run = Cli({"tune", "--budget", "60", "--threads", "2", "--out", a.string(), "--json"});
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_EQ(run.out.rfind("{\"command\":\"tune\"", 0), 0u) << run.out;
  EXPECT_EQ(CountLines(run.out), 1);
  EXPECT_NE(run.err.find("without divergence"), std::string::npos) << run.err;  // the report goes to stderr
  EXPECT_NE(run.err.find("before/after"), std::string::npos);
  const std::string summary = ReadFile(a / "summary.json");
  EXPECT_EQ(summary, run.out);
  for (const char* name : {"gains.yaml", "before_after.csv", "summary.json", "manifest.yaml", "checkpoint.csv"}) {
    EXPECT_TRUE(std::filesystem::exists(a / name)) << name;
  }
  EXPECT_TRUE(std::filesystem::exists(a / "step.png") || run.err.find("plots not drawn") != std::string::npos);

  // Lower than the bundled gains, and gains.yaml is exactly the tuned point.
  const double initial = JsonNumber(summary, "initial_gains_cost"), best = JsonNumber(summary, "best_cost");
  EXPECT_LT(best, initial);
  // --budget 60 splits 2:1; each stage also evaluates its starting point, the search the initial gains.
  EXPECT_EQ(StageNumber(summary, "global", "max_evaluations"), 40.0);
  EXPECT_EQ(StageNumber(summary, "local", "max_evaluations"), 20.0);
  EXPECT_LE(JsonNumber(summary, "evaluations"), 62.0);
  EXPECT_EQ(FlyEveryRun(a), best);
  EXPECT_EQ(Cli({"simulate", "--controller", (a / "gains.yaml").string(), "--scenario", "sine"}).code, kExitOk);

  const std::string csv = ReadFile(a / "before_after.csv");
  EXPECT_EQ(csv.rfind("scenario,metric,axis,unit,initial,tuned\n", 0), 0u);
  for (const char* row : {"\nstep,cost,,,", "\nstep,overshoot_percent,x,%,", "\nstep,itae_m_s2,z,m*s^2,",
                          "\nsine,delay_s,y,s,", "\nsine,max_error_m,z,m,", "\nsine,control_effort_rad_s,,rad/s,"}) {
    EXPECT_NE(csv.find(row), std::string::npos) << row;
  }
  const std::string manifest = ReadFile(a / "manifest.yaml");
  EXPECT_NE(manifest.find(Sha256Hex(ReadFile(DefaultProblemPath()))), std::string::npos);
  EXPECT_NE(manifest.find(Sha256Hex(ReadFile(Config("gains/dclipid_paper_table1.yaml")))), std::string::npos);
  EXPECT_NE(manifest.find(Sha256Hex(ReadFile(a / "gains.yaml"))), std::string::npos);
  EXPECT_NE(manifest.find("version: 0.1.0"), std::string::npos);
  EXPECT_NE(manifest.find("max_evaluations: 40"), std::string::npos);
  EXPECT_NE(manifest.find("command_line: \"quadtune tune --budget 60 --threads 2"), std::string::npos) << manifest;

  const auto b = dir / "b";
  ASSERT_EQ(Tune(b, {"--budget", "60", "--threads", "1"}).code, kExitOk);
  EXPECT_EQ(ReadFile(b / "gains.yaml"), ReadFile(a / "gains.yaml"));
  EXPECT_EQ(ReadFile(b / "before_after.csv"), csv);

  // Resuming a finished run with the same budget replays every point and evaluates only the start.
  ASSERT_EQ(Tune(a, {"--budget", "60", "--resume"}).code, kExitOk);
  EXPECT_EQ(ReadFile(a / "gains.yaml"), ReadFile(b / "gains.yaml"));
  const std::string resumed = ReadFile(a / "summary.json");
  for (const char* stage : {"global", "local"}) {
    EXPECT_EQ(StageNumber(resumed, stage, "cached_evaluations"), StageNumber(resumed, stage, "evaluations")) << stage;
  }
  EXPECT_GE(JsonNumber(resumed, "resumed_evaluations"), JsonNumber(summary, "evaluations") - 2.0);
}

// Margin limits: a small problem on the lag airframe whose bundled gains sit at PM 46.0° (full sweep)
// and whose step cost falls with the rate gain; the search must keep the rate roll loop at PM ≥ 45°
// (its coarse estimate at ≥ 46.5° with the guard) and the tuned gains are re-checked with the full sweep.
TEST(TuneCli, MarginLimitsHoldOnTheFullSweepOfTheTunedGains) {
  ScratchDir dir;
  const std::string text = "name: margins_test\n"
                           "airframe: " + Config("airframes/paper_table1_lag.yaml").string() + "\n"
                           "gains: " + Config("gains/cascade_paper_table1_lag.yaml").string() + "\n"
                           "tune: [rate_pid.roll.kp, attitude_p.roll]\n"
                           "bounds: {rate_pid.roll.kp: [10, 60]}\n"
                           "scenarios:\n  - {name: step, duration_s: 4, amplitude_m: [1, 0, 0]}\n"
                           "limits: {min_phase_margin_deg: 45, min_gain_margin_db: 6, margin_loops: [rate_roll]}\n"
                           "optimizer: {threads: 2, global: {algorithm: GN_DIRECT_L, max_evaluations: 16},\n"
                           "            local: {algorithm: LN_BOBYQA, max_evaluations: 8}}\n";
  const auto problem = WriteFile(dir / "margins.yaml", text);
  const auto out = dir / "out";
  const CliRun run = Cli({"tune", "--problem", problem.string(), "--out", out.string(), "--json"});
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_NE(run.err.find("margins:    GM >= 6 dB, PM >= 45 deg on rate_roll"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("met by the tuned gains"), std::string::npos) << run.err;
  EXPECT_EQ(run.err.find("warning: the tuned gains do not meet"), std::string::npos) << run.err;
  const std::string& summary = run.out;
  const std::size_t limits = summary.find("\"margin_limits\":{\"hold\":true");
  ASSERT_NE(limits, std::string::npos) << summary;
  EXPECT_EQ(JsonNumber(summary, "best_violation"), 0.0);  // feasible by the coarse estimate too
  const std::size_t tuned = summary.find("\"tuned\":{\"valid\":true", limits);
  ASSERT_NE(tuned, std::string::npos) << summary.substr(limits);
  const double reported_pm = JsonNumber(summary, "phase_margin_deg", tuned);
  EXPECT_GE(reported_pm, 45.0);
  EXPECT_GE(JsonNumber(summary, "gain_margin_db", tuned), 6.0);

  // The written gains, measured again here with the full sweep: the same margin.
  const ProblemFile file = ReadProblemFile(problem);
  const GainsFile gains = ReadGainsFile(out / "gains.yaml", "cascade", &file.problem.airframe);
  const LoopMargins full = MeasureRateLoopMargins(file.problem.airframe, gains.params, 0,
                                                  FullMarginOptions(gains.params, 1000.0));
  ASSERT_TRUE(full.valid) << full.note;
  EXPECT_EQ(full.phase_margin_deg, reported_pm);
  EXPECT_NE(std::get<CascadeParams>(gains.params).rate_roll.kp, 20.0);  // the search moved it

  EXPECT_NE(ReadFile(out / "before_after.csv").find("\nrate_roll,phase_margin_deg,,deg,46.0"), std::string::npos);
  EXPECT_NE(ReadFile(out / "manifest.yaml").find("margin_limits:\n  checked_by: full sweep"), std::string::npos);
  EXPECT_NE(ReadFile(out / "manifest.yaml").find("  hold: true\n"), std::string::npos);
}

TEST(TuneCli, SameSeedSameGainsWithAStochasticGlobalStage) {
  ScratchDir dir;
  const std::vector<std::string> options = {"--budget", "30", "--global", "GN_CRS2_LM"};
  auto with = [&](std::vector<std::string> more) {
    more.insert(more.begin(), options.begin(), options.end());
    return more;
  };
  ASSERT_EQ(Tune(dir / "a", with({"--seed", "3"})).code, kExitOk);
  ASSERT_EQ(Tune(dir / "b", with({"--seed", "3"})).code, kExitOk);
  ASSERT_EQ(Tune(dir / "c", with({"--seed", "4"})).code, kExitOk);
  EXPECT_EQ(ReadFile(dir / "a/gains.yaml"), ReadFile(dir / "b/gains.yaml"));
  EXPECT_NE(ReadFile(dir / "a/gains.yaml"), ReadFile(dir / "c/gains.yaml"));  // the seed is used
  EXPECT_NE(ReadFile(dir / "a/manifest.yaml").find("seed: 3"), std::string::npos);
}

void IgnoreSignal(int) {}

// `quadtune tune ARGS --out OUT` sent `signal` once its checkpoint holds 10 evaluations. (The test's own
// handler catches a signal that would arrive after the run.)
CliRun TuneStoppedBy(int signal, const std::filesystem::path& out, const std::vector<std::string>& args) {
  struct sigaction ignore {}, previous {};
  ignore.sa_handler = IgnoreSignal;
  sigemptyset(&ignore.sa_mask);
  EXPECT_EQ(::sigaction(signal, &ignore, &previous), 0);
  std::atomic<bool> done{false};
  std::thread stopper([&] {
    while (!done.load()) {
      if (CountLines(ReadFile(out / "checkpoint.csv")) >= 12) {
        std::raise(signal);
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  const CliRun run = Tune(out, args);
  done.store(true);
  stopper.join();
  ::sigaction(signal, &previous, nullptr);
  return run;
}

TEST(TuneCli, StoppedRunsResumeExactly) {
  ScratchDir dir;
  ASSERT_EQ(Tune(dir / "fresh", {"--budget", "45"}).code, kExitOk);
  const std::string fresh = ReadFile(dir / "fresh/gains.yaml");

  // A run stopped by a smaller budget, continued with the full one.
  const auto small = dir / "small";
  ASSERT_EQ(Tune(small, {"--budget", "24"}).code, kExitOk);
  ASSERT_EQ(Tune(small, {"--budget", "45", "--resume"}).code, kExitOk);
  EXPECT_EQ(ReadFile(small / "gains.yaml"), fresh);
  const std::string summary = ReadFile(small / "summary.json");
  EXPECT_GE(StageNumber(summary, "global", "cached_evaluations"), 16.0);  // the first 16 global points replayed

  // A run stopped by Ctrl-C: SIGINT once the checkpoint holds 10 evaluations.
  const auto stopped = dir / "stopped";
  const CliRun interrupted = TuneStoppedBy(SIGINT, stopped, {"--budget", "45"});
  EXPECT_EQ(interrupted.code, kExitInterrupted) << interrupted.err;
  EXPECT_NE(interrupted.err.find("interrupted after"), std::string::npos) << interrupted.err;
  EXPECT_NE(interrupted.err.find("--resume"), std::string::npos);
  EXPECT_NE(ReadFile(stopped / "summary.json").find("\"interrupted\":true"), std::string::npos);
  EXPECT_NE(ReadFile(stopped / "manifest.yaml").find("interrupted: true"), std::string::npos);
  EXPECT_NE(ReadFile(stopped / "gains.yaml").find("Interrupted"), std::string::npos);  // the best so far
  EXPECT_LT(JsonNumber(ReadFile(stopped / "summary.json"), "evaluations"), 47.0);

  ASSERT_EQ(Tune(stopped, {"--budget", "45", "--resume"}).code, kExitOk);
  EXPECT_EQ(ReadFile(stopped / "gains.yaml"), fresh);
  EXPECT_GE(JsonNumber(ReadFile(stopped / "summary.json"), "resumed_evaluations"), 10.0);
}

// SIGTERM (kill, a batch system's time limit) stops the search like Ctrl-C, with exit 143.
TEST(TuneCli, SigtermWritesTheBestSoFarAndExits143) {
  ScratchDir dir;
  const auto stopped = dir / "stopped";
  const CliRun terminated = TuneStoppedBy(SIGTERM, stopped, {"--budget", "45"});
  EXPECT_EQ(terminated.code, kExitTerminated) << terminated.err;
  EXPECT_NE(ReadFile(stopped / "summary.json").find("\"interrupted\":true"), std::string::npos);
  EXPECT_EQ(Tune(stopped, {"--budget", "45", "--resume"}).code, kExitOk);
}

TEST(TuneCli, TunedGainsThatDivergeExitThree) {
  ScratchDir dir;
  // Bounds that leave the search no stable point: attitude gains far beyond what the lagged motors follow.
  const auto problem = WriteFile(
      dir / "diverging.yaml",
      "name: diverging\n"
      "airframe: " + Config("airframes/paper_table1_lag.yaml").string() + "\n"
      "gains: " + Config("gains/dclipid_paper_table1.yaml").string() + "\n"
      "tune: [attitude_tanh.roll.gain_1_s, attitude_tanh.roll.limit_rad_s]\n"
      "bounds: {attitude_tanh.roll.gain_1_s: [300, 300], attitude_tanh.roll.limit_rad_s: [40, 40]}\n"
      "scenarios: [{name: step}]\n");
  const auto out = dir / "out";
  const CliRun run = Tune(out, {"--problem", problem.string(), "--budget", "2"});
  EXPECT_EQ(run.code, kExitDiverged) << run.err;
  EXPECT_NE(run.err.find("the tuned gains diverge in step (nominal airframe)"), std::string::npos) << run.err;
  EXPECT_TRUE(std::filesystem::exists(out / "gains.yaml"));  // written for inspection
  EXPECT_NE(ReadFile(out / "summary.json").find("\"check\":{\"diverged\":true"), std::string::npos);
}

TEST(TuneCli, ACheckpointOfOtherInputsIsRefused) {
  ScratchDir dir;
  const auto out = dir / "out";
  ASSERT_EQ(Tune(out, {"--budget", "2"}).code, kExitOk);
  const auto problem = EditedProblem(dir, "max_overshoot_percent: 30", "max_overshoot_percent: 25");
  ExpectOneLineError(Tune(out, {"--problem", problem.string(), "--budget", "2", "--resume"}), kExitBadInput,
                     "checkpoint.csv:1: fingerprint: expected the checkpoint of this problem");
}

TEST(TuneCli, ResumeRefusesACheckpointCostNoEvaluationWrote) {
  ScratchDir dir;
  const auto out = dir / "out";
  ASSERT_EQ(Tune(out, {"--budget", "2"}).code, kExitOk);
  // The cost cell of the first evaluation (line 3) edited: trusted, -inf would make its point the "best".
  const std::string text = ReadFile(out / "checkpoint.csv");
  const std::size_t header = text.find('\n') + 1, row = text.find('\n', header) + 1;
  // The header: the parameters' names, cost, g.
  const long parameters =
      std::count(text.begin() + static_cast<long>(header), text.begin() + static_cast<long>(row), ',') - 1;
  std::size_t cell = row;
  for (long i = 0; i < parameters; ++i) cell = text.find(',', cell) + 1;
  const std::string column = std::to_string(cell - row + 1);
  for (const char* bad : {"-inf", "nan"}) {
    WriteFile(out / "checkpoint.csv", text.substr(0, cell) + bad + text.substr(text.find(',', cell)));
    const CliRun run = Tune(out, {"--budget", "2", "--resume"});
    ExpectOneLineError(run, kExitBadInput,
                       (out / "checkpoint.csv").string() + ":3:" + column + ": cost: expected a finite cost");
    EXPECT_NE(run.err.find("found '" + std::string(bad) + "'"), std::string::npos) << run.err;
  }
}

TEST(TuneCli, JsonIsValidUtf8WhateverTheDescriptionHolds) {
  ScratchDir dir;
  const auto out = dir / "out";
  // A lone continuation byte, an overlong '/', a cut-short sequence and an encoded surrogate, beside
  // valid UTF-8 (é) and a control character.
  const auto problem = EditedProblem(
      dir, "description: DCLIPID on the paper airframe, step and sine (paper Fig. 8), shared baseline PID gains",
      "description: \"caf\xC3\xA9 \x80 \xC0\xAF \xE2\x82 \xED\xA0\x80 \\x01\"");
  const CliRun run = Tune(out, {"--problem", problem.string(), "--budget", "2", "--json"});
  ASSERT_EQ(run.code, kExitOk) << run.err;
  const std::string expected = "caf\xC3\xA9 \xEF\xBF\xBD \xEF\xBF\xBD\xEF\xBF\xBD \xEF\xBF\xBD "
                               "\xEF\xBF\xBD\xEF\xBF\xBD\xEF\xBF\xBD \\u0001";
  for (const std::string& json : {run.out, ReadFile(out / "summary.json")}) {
    EXPECT_NE(json.find(expected), std::string::npos) << json;
  }
}

}  // namespace
}  // namespace quadtune::app

namespace quadtune::app {
namespace {

// --firmware: the tuned gains export without --clamp, summary.json lists the firmware's values, and a
// checkpoint of the same files tuned without the firmware is not resumed (another search space).
TEST(TuneCli, FirmwareTunedGainsExportWithoutClampAndNameTheirValues) {
  ScratchDir dir;
  const auto run = Tune(dir / "px4", {"--problem", "cascade_paper", "--firmware", "px4", "--budget", "24", "--json"});
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.err.find("note: px4: velocity_pid.thrust_form px4"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("note: px4: bounds position_p.x: [0.2, 5] -> [0.2, 2] 1/s (MPC_XY_P [0, 2])"),
            std::string::npos)
      << run.err;
  EXPECT_NE(run.out.find("\"firmware\":{\"name\":\"px4\",\"parameters\":[{\"name\":\"MC_ROLLRATE_P\""),
            std::string::npos);
  const auto exported = Cli({"export", "--gains", (dir / "px4" / "gains.yaml").string(), "--airframe",
                             Config("airframes/paper_table1.yaml").string(), "--format", "px4", "--out",
                             (dir / "px4.params").string()});
  EXPECT_EQ(exported.code, 0) << exported.err;
  const auto resumed = Tune(dir / "px4", {"--problem", "cascade_paper", "--firmware", "none", "--budget", "30", "--resume"});
  EXPECT_EQ(resumed.code, 1);
  EXPECT_NE(resumed.err.find("checkpoint"), std::string::npos) << resumed.err;
  const auto ardupilot_x500 = Tune(dir / "ap", {"--problem", "cascade_px4_x500", "--firmware", "ardupilot"});
  EXPECT_EQ(ardupilot_x500.code, 1);
  EXPECT_NE(ardupilot_x500.err.find("PSC_ACCZ_FF = 0.584892 (range [0, 0.5]), which no gain changes"),
            std::string::npos)
      << ardupilot_x500.err;
  EXPECT_EQ(Tune(dir / "bad", {"--firmware", "inav"}).code, 2);
  // --resume and --force mean opposite things: a usage error, not one silently winning.
  const auto both = Tune(dir / "px4", {"--problem", "cascade_paper", "--resume", "--force"});
  EXPECT_EQ(both.code, 2);
  EXPECT_NE(both.err.find("--resume and --force: expected one of them"), std::string::npos) << both.err;
}

}  // namespace
}  // namespace quadtune::app
