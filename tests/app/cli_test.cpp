// `quadtune` run in-process through RunCli: outputs, exit codes, one-line errors, the golden replay.
#include "app/cli.hpp"

#include <cstdlib>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "io/airframe_file.hpp"
#include "io/gains_file.hpp"
#include "io/trajectory_csv.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/test_data.hpp"

namespace quadtune::app {
namespace {

using test::Cli;
using test::CountLines;
using test::ReadFile;
using test::ScratchDir;
using test::WriteFile;

std::string Config(const std::string& relative) {
  return (quadtune::test::SourceDir() / "configs" / relative).string();
}

// The last data row of a CSV, by header name.
std::map<std::string, double> LastRow(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string header, line, last;
  std::getline(in, header);
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  std::map<std::string, double> row;
  std::istringstream names(header), values(last);
  std::string name, value;
  while (std::getline(names, name, ',')) {
    if (!name.empty() && name.back() == '\r') name.pop_back();
    std::getline(values, value, ',');
    row[name] = value.empty() ? NAN : std::stod(value);
  }
  return row;
}

TEST(Cli, HelpListsEveryCommand) {
  const auto run = Cli({"--help"});
  EXPECT_EQ(run.code, kExitOk);
  for (const char* command : {"simulate", "tune", "compare", "identify", "export", "log", "init", "validate"}) {
    const std::string row = std::string("\n  ") + command + " ";
    EXPECT_NE(run.out.find(row), std::string::npos) << command;
  }
  EXPECT_NE(run.out.find("Exit codes: 0 ok, 1 bad input"), std::string::npos);
  EXPECT_EQ(Cli({}).code, kExitUsage);
}

TEST(Cli, SimulateHelpTeachesEveryOption) {
  const auto run = Cli({"simulate", "--help"});
  EXPECT_EQ(run.code, kExitOk);
  for (const char* option : {"--airframe", "--controller", "--gains", "--scenario", "--duration", "--commands",
                             "--out", "--plot", "--json", "--force", "--help"}) {
    EXPECT_NE(run.out.find(option), std::string::npos) << option;
  }
  EXPECT_NE(run.out.find("Default: cascade"), std::string::npos);
  EXPECT_NE(run.out.find("paper_table1.yaml"), std::string::npos);
  EXPECT_NE(run.out.find("Exit codes: 0 ok; 1 bad input"), std::string::npos);
  EXPECT_NE(run.out.find("3 the run diverged"), std::string::npos);
  const std::string examples = run.out.substr(run.out.find("Examples:"));
  EXPECT_GE(std::count(examples.begin(), examples.end(), '\n') - 1, 2);
  EXPECT_NE(examples.find("  quadtune simulate --"), std::string::npos);
}

TEST(Cli, UnknownCommandIsAUsageError) {
  const auto unknown = Cli({"fly"});
  EXPECT_EQ(unknown.code, kExitUsage);
  EXPECT_NE(unknown.err.find("found 'fly'"), std::string::npos) << unknown.err;
}

TEST(Cli, UsageErrorsExitTwoWithOneLine) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"simulate", "--scenario", "loop"}, {"simulate", "--bogus"},
        {"simulate", "--duration", "ten"}, {"simulate", "--duration", "-1"}, {"simulate", "--controller", "lqr"},
        {"simulate", "--plot", "fig.jpg"}, {"simulate", "--controller", "cascade.yaml", "--gains", "x.yaml"},
        {"simulate", "--commands", "c.csv", "--scenario", "sine"}}) {
    const auto run = Cli(args);
    EXPECT_EQ(run.code, kExitUsage) << args.back() << ": " << run.err;
    EXPECT_EQ(CountLines(run.err), 1) << run.err;
  }
}

// A stray word on the command line is refused by every command, before any file is read (it was ignored).
TEST(Cli, AnUnexpectedArgumentIsAUsageErrorInEveryCommand) {
  ScratchDir dir;
  const std::string missing = (dir / "missing.yaml").string();
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"simulate", "extra"}, {"simulate", "--airframe", missing, "extra"},
        {"tune", "--problem", missing, "extra"}, {"compare", "--problem", missing, "extra"},
        {"identify", "--log", missing, "extra"}, {"identify", "--vehicle", "--log", missing, "extra"},
        {"identify", "--log", missing, "--command", "a", "extra", "--speed", "b"},
        {"export", "--gains", missing, "--airframe", missing, "--format", "px4", "extra"},
        {"log", "info", missing, "extra"}}) {
    const auto run = Cli(args);
    EXPECT_EQ(run.code, kExitUsage) << args.front() << ": " << run.err;
    EXPECT_EQ(CountLines(run.err), 1) << run.err;
    EXPECT_EQ(run.err.rfind("quadtune " + args.front() + " usage: unexpected argument 'extra': expected options only (--name value)", 0), 0u)
        << run.err;
  }
}

// `--out ''` (or any empty value) is a usage error in every command: identify wrote into the current
// folder with exit 0, the others failed naming no file.
TEST(Cli, AnEmptyValueIsAUsageErrorInEveryCommand) {
  ScratchDir dir;
  const std::string missing = (dir / "missing.yaml").string();
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"simulate", "--out", ""}, {"tune", "--problem", missing, "--out", ""},
        {"identify", "--log", missing, "--out", ""}, {"log", "csv", missing, "--topic", "a", "--out", ""},
        {"export", "--gains", missing, "--airframe", missing, "--format", "px4", "--out", ""},
        {"validate", "--gains", missing, "--problem", missing, "--out", ""},
        {"init", "--airframe", missing, "--firmware", "px4", "--out", ""}, {"simulate", "--airframe", ""}}) {
    const auto run = Cli(args);
    EXPECT_EQ(run.code, kExitUsage) << args.front() << ": " << run.err;
    EXPECT_NE(run.err.find(": expected a value, found an empty one ('')"), std::string::npos) << run.err;
  }
  EXPECT_TRUE(dir.Entries().empty());
}

TEST(Cli, StepWritesOneRowPerMillisecond) {
  ScratchDir dir;
  const auto out = dir / "traj.csv";
  const auto run = Cli({"simulate", "--controller", "cascade", "--scenario", "step", "--out", out.string()});
  ASSERT_EQ(run.code, kExitOk) << run.err;
  const std::string csv = ReadFile(out);
  EXPECT_EQ(CountLines(csv), 10001 + 1);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), TrajectoryHeader());
  EXPECT_NE(run.out.find("status:     completed"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("10001 rows"), std::string::npos);
  EXPECT_TRUE(run.err.empty()) << run.err;
  const auto last = LastRow(out);
  EXPECT_EQ(last.at("t_s"), 10.0);
  EXPECT_EQ(last.at("x_sp_m"), 1.0);
  EXPECT_NEAR(last.at("z_m"), 1.0, 0.02);
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"traj.csv"});
}

TEST(Cli, RefusesToOverwriteWithoutForce) {
  ScratchDir dir;
  const auto out = WriteFile(dir / "traj.csv", "precious\n");
  const auto run = Cli({"simulate", "--out", out.string()});
  EXPECT_EQ(run.code, kExitBadInput);
  EXPECT_EQ(CountLines(run.err), 1);
  EXPECT_NE(run.err.find("pass --force to overwrite it"), std::string::npos) << run.err;
  EXPECT_EQ(ReadFile(out), "precious\n");
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"traj.csv"});  // no temporary file left
  const auto forced = Cli({"simulate", "--out", out.string(), "--force"});
  EXPECT_EQ(forced.code, kExitOk) << forced.err;
  EXPECT_EQ(CountLines(ReadFile(out)), 10002);
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"traj.csv"});
}

TEST(Cli, FailedRunLeavesNoOutput) {
  ScratchDir dir;
  const auto gains = WriteFile(dir / "bad.yaml", "controller: cascade\n");
  const auto run = Cli({"simulate", "--controller", gains.string(), "--out", (dir / "traj.csv").string(), "--plot",
                        (dir / "fig.png").string()});
  EXPECT_EQ(run.code, kExitBadInput);
  EXPECT_EQ(CountLines(run.err), 1) << run.err;
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"bad.yaml"});
}

TEST(Cli, JsonIsOneObjectWithTheFigures) {
  const auto run = Cli({"simulate", "--controller", "dclipid", "--json"});
  ASSERT_EQ(run.code, kExitOk) << run.err;
  ASSERT_FALSE(run.out.empty());
  EXPECT_EQ(run.out.front(), '{');
  EXPECT_EQ(run.out.substr(run.out.size() - 2), "}\n");
  EXPECT_EQ(CountLines(run.out), 1);
  for (const char* key : {"\"status\":\"completed\"", "\"diverged\":false", "\"step\":{\"x\":{\"rise_time_s\":",
                          "\"overshoot_percent\":", "\"settling_time_s\":", "\"oscillation_count\":",
                          "\"final_error_m\":", "\"saturated_fraction\":", "\"hsic_state_counts\":{\"roll\":[",
                          "\"sine\":null", "\"family\":\"dclipid\"", "\"rows\":10001"}) {
    EXPECT_NE(run.out.find(key), std::string::npos) << key << " in " << run.out;
  }
  EXPECT_EQ(run.out.find("nan"), std::string::npos);
  EXPECT_NE(run.err.find("HSIC states"), std::string::npos);  // the table goes to stderr with --json
  const auto sine = Cli({"simulate", "--scenario", "sine", "--duration", "12", "--json"});
  ASSERT_EQ(sine.code, kExitOk) << sine.err;
  EXPECT_NE(sine.out.find("\"sine\":{\"x\":{\"delay_s\":"), std::string::npos) << sine.out;
  EXPECT_NE(sine.out.find("\"max_error_m\":"), std::string::npos);
  EXPECT_NE(sine.out.find("\"duration_s\":12"), std::string::npos);
}

TEST(Cli, WindScenariosReportTheirFigures) {
  const auto waypoint = Cli({"simulate", "--scenario", "waypoint", "--duration", "12", "--json"});
  ASSERT_EQ(waypoint.code, kExitOk) << waypoint.err;
  EXPECT_NE(waypoint.out.find("\"arrival\":{\"arrival_time_s\":"), std::string::npos) << waypoint.out;
  EXPECT_NE(waypoint.out.find("\"control_effort_rad_s\":"), std::string::npos);
  EXPECT_NE(waypoint.err.find("waypoint arrival"), std::string::npos);
  const auto hover = Cli({"simulate", "--scenario", "wind-hover", "--duration", "50", "--json"});
  ASSERT_EQ(hover.code, kExitOk) << hover.err;
  EXPECT_NE(hover.out.find("\"hover\":[{\"start_s\":0,\"end_s\":40,\"max_error_m\":["), std::string::npos)
      << hover.out;
  EXPECT_NE(hover.err.find("hover in wind, per wind level"), std::string::npos);
}

TEST(Cli, GainsForTheWrongControllerExitOne) {
  const auto run = Cli({"simulate", "--controller", "dclipid", "--gains", Config("gains/cascade_paper_table1.yaml")});
  EXPECT_EQ(run.code, kExitBadInput);
  EXPECT_EQ(CountLines(run.err), 1) << run.err;
  EXPECT_EQ(run.err, Config("gains/cascade_paper_table1.yaml") +
                         ":3: controller: expected a gains file for dclipid, found one for cascade\n");
  EXPECT_TRUE(run.out.empty());
}

TEST(Cli, ControllerCanBeAGainsFile) {
  const auto run = Cli({"simulate", "--controller", Config("gains/pid_paper_table1.yaml"), "--duration", "2"});
  EXPECT_EQ(run.code, kExitOk) << run.err;
  EXPECT_NE(run.out.find("controller: pid"), std::string::npos) << run.out;
}

TEST(Cli, MissingBundledGainsNamesTheFile) {
  ScratchDir dir;
  AirframeFile frame = ReadAirframeFile(Config("airframes/paper_table1.yaml"));
  frame.airframe.name = "no_gains_frame";
  SaveAirframe(dir / "frame.yaml", frame);
  const auto run = Cli({"simulate", "--airframe", (dir / "frame.yaml").string(), "--controller", "pid"});
  EXPECT_EQ(run.code, kExitBadInput);
  EXPECT_EQ(CountLines(run.err), 1);
  EXPECT_NE(run.err.find("gains/pid_no_gains_frame.yaml: expected the bundled pid gains for airframe "
                         "'no_gains_frame', found no such file"),
            std::string::npos)
      << run.err;
}

TEST(Cli, DivergedRunExitsThree) {
  ScratchDir dir;
  CascadeParams p;
  p.loop_rates_hz = {.position_hz = 10.0, .attitude_hz = 10.0, .rate_hz = 10.0};
  p.rate_roll.kp = p.rate_pitch.kp = p.rate_yaw.kp = 80.0;  // far too much gain for a 10 Hz rate loop
  SaveGains(dir / "wild.yaml", p);
  const auto run = Cli({"simulate", "--controller", (dir / "wild.yaml").string(), "--out", (dir / "t.csv").string()});
  EXPECT_EQ(run.code, kExitDiverged) << run.out << run.err;
  EXPECT_NE(run.out.find("status:     diverged"), std::string::npos) << run.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "t.csv"));  // the trajectory up to the divergence
}

TEST(Cli, PlotNeedsAKnownExtension) {
  ScratchDir dir;
  const auto run = Cli({"simulate", "--duration", "1", "--plot", (dir / "fig.svg").string()});
  if (run.code == kExitBadInput && run.err.find("gnuplot") != std::string::npos) {
    GTEST_SKIP() << "gnuplot not usable here: " << run.err;
  }
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_NE(ReadFile(dir / "fig.svg").find("<svg"), std::string::npos);
  // With the inner-loop step figures beside it (tests/app/simulate_options_test.cpp).
  EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"fig.svg", "fig_attitude.svg", "fig_rate.svg"}));
}

TEST(Cli, SwappedAirframeAndGainsFiles) {
  const auto gains_as_airframe = Cli({"simulate", "--airframe", Config("gains/cascade_paper_table1.yaml")});
  EXPECT_EQ(gains_as_airframe.code, kExitBadInput);
  EXPECT_NE(gains_as_airframe.err.find(":3: controller: expected an airframe file"), std::string::npos)
      << gains_as_airframe.err;
  const auto airframe_as_gains = Cli({"simulate", "--controller", Config("airframes/px4_x500.yaml")});
  EXPECT_EQ(airframe_as_gains.code, kExitBadInput);
  EXPECT_NE(airframe_as_gains.err.find("mass_kg: expected a gains file"), std::string::npos) << airframe_as_gains.err;
  EXPECT_EQ(CountLines(airframe_as_gains.err), 1);
}

TEST(Cli, MissingGnuplotIsOneClearLine) {
  ScratchDir dir;
  const std::string path = std::getenv("PATH") != nullptr ? std::getenv("PATH") : "";
  ::setenv("PATH", dir.path().c_str(), 1);  // a folder without gnuplot
  const auto run = Cli({"simulate", "--duration", "1", "--plot", (dir / "fig.png").string(), "--out",
                        (dir / "t.csv").string()});
  ::setenv("PATH", path.c_str(), 1);
  EXPECT_EQ(run.code, kExitBadInput);
  EXPECT_EQ(run.err, "gnuplot: expected the gnuplot program on PATH for --plot (Debian package gnuplot-nox), found none\n");
  EXPECT_TRUE(dir.Entries().empty());  // neither the plot nor the CSV
}

// srun --ntasks=2 without an MPI plugin starts two lone processes: both would do all the work into the
// same files. Each refuses; task 0 says why, the other says nothing.
TEST(Cli, SrunTasksThatNoMpiPluginJoinedAreRefused) {
  ::setenv("SLURM_STEP_NUM_TASKS", "2", 1);
  ::setenv("SLURM_PROCID", "0", 1);
  const auto first = Cli({"validate", "--help"});
  ::setenv("SLURM_PROCID", "1", 1);
  const auto second = Cli({"simulate", "--duration", "1"});
  ::unsetenv("SLURM_STEP_NUM_TASKS");
  ::unsetenv("SLURM_PROCID");
  EXPECT_EQ(first.code, kExitUsage);
  EXPECT_NE(first.err.find("started by srun as one of 2 tasks that no MPI plugin joined"), std::string::npos)
      << first.err;
  EXPECT_NE(first.err.find("srun --mpi=pmix"), std::string::npos) << first.err;
  EXPECT_EQ(CountLines(first.err), 1);
  EXPECT_EQ(second.code, kExitUsage);
  EXPECT_EQ(second.err, "");
  // One task alone is an ordinary run.
  ::setenv("SLURM_STEP_NUM_TASKS", "1", 1);
  const auto alone = Cli({"simulate", "--duration", "0.01", "--json"});
  ::unsetenv("SLURM_STEP_NUM_TASKS");
  EXPECT_EQ(alone.code, kExitOk) << alone.err;
}

TEST(Cli, BadCommandCsvIsLocated) {
  ScratchDir dir;
  const auto csv = WriteFile(dir / "cmd.csv", "t_s,cmd1_rad_s,cmd2_rad_s,cmd3_rad_s,cmd4_rad_s\n0,1,2,3,4\n0.001,1,2,x,4\n");
  const auto run = Cli({"simulate", "--commands", csv.string()});
  EXPECT_EQ(run.code, kExitBadInput);
  EXPECT_EQ(run.err, csv.string() + ":3:11: cmd3_rad_s: expected a number, found 'x'\n");
}

// docs/golden.md: the open-loop manoeuvres of the paper airframe with T_m = 0.02 s and τ = 4 ms (the bundled
// paper_table1_lag airframe), replayed straight from the golden file; the end state must match its last
// row (and docs/golden.md §7).
TEST(Cli, GoldenReplayReachesTheGoldenFinalState) {
  const auto golden = quadtune::test::SharedPath("data/golden/open_loop_maneuvers.csv");
  QUADTUNE_REQUIRE_SHARED_FILE(golden);
  ScratchDir dir;
  const Airframe lag = LoadAirframe(Config("airframes/paper_table1_lag.yaml"));
  EXPECT_EQ(lag.motor.time_constant_s, 0.02);  // docs/golden.md §2
  EXPECT_EQ(lag.motor.delay_s, 0.004);
  const auto out = dir / "replay.csv";
  const auto run = Cli({"simulate", "--airframe", Config("airframes/paper_table1_lag.yaml"), "--commands",
                        golden.string(), "--out", out.string(), "--json"});
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_NE(run.out.find("\"mode\":\"replay\""), std::string::npos);
  EXPECT_NE(run.out.find("\"rows\":3001"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("\"end_state\":{\"t_s\":3,"), std::string::npos) << run.out;
  const auto expected = LastRow(golden);
  const auto actual = LastRow(out);
  EXPECT_EQ(actual.at("t_s"), 3.0);
  for (const char* column : {"x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s", "qw", "qx", "qy", "qz", "p_rad_s",
                             "q_rad_s", "r_rad_s", "w1_rad_s", "w2_rad_s", "w3_rad_s", "w4_rad_s", "cmd1_rad_s",
                             "cmd4_rad_s"}) {
    EXPECT_NEAR(actual.at(column), expected.at(column), 1e-6) << column;
  }
  // docs/golden.md §7, as printed there (rounded).
  EXPECT_NEAR(actual.at("x_m"), 13.476, 5e-4);
  EXPECT_NEAR(actual.at("y_m"), -11.358, 5e-4);
  EXPECT_NEAR(actual.at("z_m"), -23.628, 5e-4);
  EXPECT_NEAR(actual.at("qw"), -0.6984, 5e-5);
  EXPECT_NEAR(actual.at("r_rad_s"), 3.815, 5e-4);
  EXPECT_TRUE(std::isnan(actual.at("x_sp_m")));  // replays leave the setpoint columns empty
}

}  // namespace
}  // namespace quadtune::app
