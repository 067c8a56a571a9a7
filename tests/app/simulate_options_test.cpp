// simulate's physics-rate option and the throttle-command replay through the airframe's throttle map
// (paper Eq. 3: Ω = k·Γ + p).
#include <gtest/gtest.h>

#include "tests/app/app_test_util.hpp"
#include "tests/test_data.hpp"

namespace quadtune::app::test {
namespace {

TEST(SimulateOptions, PhysicsRateSetsTheStepAndMustDivideByTheControllerRate) {
  ScratchDir dir;
  const CliRun run = Cli({"simulate", "--physics-rate", "2000", "--duration", "1", "--out", (dir / "t.csv").string()});
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_EQ(CountLines(ReadFile(dir / "t.csv")), 1 + 2001);  // header + rows at 0.5 ms for 1 s
  const CliRun bad = Cli({"simulate", "--physics-rate", "1500"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--physics-rate"), std::string::npos) << bad.err;
  EXPECT_ONE_LINE(bad.err.substr(0, bad.err.size() - 1));
}

TEST(SimulateOptions, ThrottleReplayGoesThroughTheThrottleMap) {
  ScratchDir dir;
  const std::string airframe_text = Replace(ReadFile(quadtune::test::SourceDir() / "configs/airframes/paper_table1.yaml"),
                                            "  speed_max_rad_s: 800", "  speed_max_rad_s: 800\n  throttle_slope_rad_s: 700\n"
                                                                      "  throttle_offset_rad_s: 50");
  const auto airframe = WriteFile(dir / "throttled.yaml", airframe_text);
  const auto commands = WriteFile(dir / "thr.csv", "t_s,thr1,thr2,thr3,thr4\n0,0.5,0.5,0.5,0.5\n0.001,0.5,0.5,0.5,0.5\n"
                                                  "0.002,0.25,0.5,0.75,1\n0.003,0.25,0.5,0.75,1\n");
  const CliRun run = Cli({"simulate", "--airframe", airframe.string(), "--commands", commands.string(), "--out",
                          (dir / "replay.csv").string()});
  ASSERT_EQ(run.code, 0) << run.err;
  // Ideal motors: the command column is k·Γ + p exactly (700·0.25 + 50 = 225 rad/s, …).
  const std::string csv = ReadFile(dir / "replay.csv");
  EXPECT_NE(csv.find(",225,400,575,750,"), std::string::npos) << csv;
  // Without a throttle map the replay is refused, naming the airframe key.
  const CliRun refused = Cli({"simulate", "--commands", commands.string()});
  EXPECT_EQ(refused.code, 1);
  EXPECT_NE(refused.err.find("motor.throttle_slope_rad_s"), std::string::npos) << refused.err;
  // A throttle outside [0, 1] names the file, line and column.
  const auto bad = WriteFile(dir / "bad.csv", "t_s,thr1,thr2,thr3,thr4\n0,0.5,0.5,0.5,0.5\n0.001,1.5,0.5,0.5,0.5\n");
  const CliRun out_of_range = Cli({"simulate", "--airframe", airframe.string(), "--commands", bad.string()});
  EXPECT_EQ(out_of_range.code, 1);
  EXPECT_NE(out_of_range.err.find("bad.csv:3:7: thr1: expected a normalised throttle in [0, 1]"), std::string::npos)
      << out_of_range.err;
}

TEST(SimulateOptions, PlotAlsoWritesTheInnerLoopStepFigures) {
  ScratchDir dir;
  const CliRun run = Cli({"simulate", "--duration", "1", "--plot", (dir / "x.png").string(), "--json"});
  if (run.code == 1 && run.err.find("gnuplot") != std::string::npos) GTEST_SKIP() << "gnuplot not usable here: " << run.err;
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"x.png", "x_attitude.png", "x_rate.png"}));
  for (const char* name : {"x.png", "x_rate.png", "x_attitude.png"}) {
    EXPECT_EQ(ReadFile(dir / name).substr(1, 3), "PNG") << name;
  }
  // Listed in the human table (stderr with --json) and in the JSON outputs, with the figures.
  EXPECT_NE(run.err.find((dir / "x_rate.png").string() + " (rate steps)"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find((dir / "x_attitude.png").string() + " (attitude steps)"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("inner-loop steps from hover"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("\nrate      roll "), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("\nattitude  yaw "), std::string::npos) << run.err;
  EXPECT_NE(run.out.find("\"plot_rate_steps\":\"" + (dir / "x_rate.png").string() + "\""), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("\"inner_loop_steps\":{\"rate\":{\"roll\":{\"amplitude\":1,"), std::string::npos) << run.out;
  // An existing step figure is not replaced without --force; pid (no rate loop) writes no rate figure.
  std::filesystem::remove(dir / "x.png");
  const CliRun again = Cli({"simulate", "--duration", "1", "--plot", (dir / "x.png").string()});
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.err.find("x_rate.png"), std::string::npos) << again.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
  ScratchDir pid_dir;
  const CliRun pid = Cli({"simulate", "--controller", "pid", "--duration", "1", "--plot", (pid_dir / "p.svg").string()});
  ASSERT_EQ(pid.code, 0) << pid.err;
  EXPECT_EQ(pid_dir.Entries(), (std::vector<std::string>{"p.svg", "p_attitude.svg"}));
  EXPECT_NE(pid.out.find("rate      (none: pid has no rate loop)"), std::string::npos) << pid.out;
}

}  // namespace
}  // namespace quadtune::app::test
