// `quadtune init` and the path from an airframe to a parameter file for each firmware: init writes a
// problem tune runs as it is, whose start gains are the firmware's defaults on the airframe; the tuned
// gains export without --clamp and, for PX4 and ArduPilot, fly the step as the firmware's own laws do
// within 1 % (export's check). Budgets are tiny: the path is under test, not the optimum.
#include <gtest/gtest.h>

#include "app/cli.hpp"
#include "firmware/search_space.hpp"
#include "io/gains_file.hpp"
#include "io/problem_file.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/test_data.hpp"

namespace quadtune::app {
namespace {

using test::Cli;
using test::ReadFile;
using test::ScratchDir;

std::string Airframe(const std::string& name) {
  return (quadtune::test::SourceDir() / "configs" / "airframes" / (name + ".yaml")).string();
}

// The largest position difference of export's "Check (...)" line, in mm (NaN without one).
double CheckMm(const std::string& text) {
  const std::string key = "largest position difference ";
  const std::size_t at = text.find(key);
  return at == std::string::npos ? NAN : std::stod(text.substr(at + key.size()));
}

// The PX4 parameters export would write from a problem's start gains.
std::map<std::string, double> Px4Values(const ProblemFile& file) {
  std::map<std::string, double> values;
  const auto& gains = std::get<CascadeParams>(file.problem.initial);
  for (const FirmwareParameter& p : FirmwareValues(Firmware::kPx4, gains, file.problem.airframe)) values[p.name] = p.value;
  return values;
}

TEST(InitCli, StartGainsAreTheFirmwaresDefaultsOnTheAirframe) {
  ScratchDir dir;
  const auto problem = dir / "x500.yaml";
  const auto run = Cli({"init", "--airframe", Airframe("px4_x500"), "--firmware", "px4", "--out", problem.string()});
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.out.find("rate_pid.roll.kp = 29.1264 from MC_ROLLRATE_P 0.15"), std::string::npos) << run.out;
  const ProblemFile file = ReadProblemFile(problem);
  EXPECT_EQ(file.problem.firmware, Firmware::kPx4);
  EXPECT_EQ(file.firmware_gyro_cutoff_hz, 40.0);
  EXPECT_EQ(file.gains_path.filename(), "x500_start_gains.yaml");
  EXPECT_EQ(file.problem.scenarios.size(), 3u);
  EXPECT_TRUE(file.problem.limits.HasMarginLimits());
  // Exported again, the start gains are PX4's defaults (what a fresh vehicle flies).
  const auto px4 = Px4Values(file);
  EXPECT_NEAR(px4.at("MC_ROLLRATE_P"), 0.15, 1e-12);
  EXPECT_NEAR(px4.at("MC_PITCHRATE_I"), 0.2, 1e-12);
  EXPECT_NEAR(px4.at("MC_YAW_P"), 2.8, 1e-12);
  EXPECT_NEAR(px4.at("MPC_XY_VEL_P_ACC"), 1.8, 1e-12);
  EXPECT_NEAR(px4.at("IMU_DGYRO_CUTOFF"), 20.0, 1e-9);
  // Not overwritten without --force; bad command lines are usage errors.
  EXPECT_EQ(Cli({"init", "--airframe", Airframe("px4_x500"), "--firmware", "px4", "--out", problem.string()}).code, 1);
  EXPECT_EQ(Cli({"init", "--firmware", "px4"}).code, 2);
  EXPECT_EQ(Cli({"init", "--airframe", Airframe("px4_x500"), "--firmware", "none"}).code, 2);
  // An airframe the firmware cannot fly with any gains is refused before anything is written.
  const auto ardupilot = Cli({"init", "--airframe", Airframe("px4_x500"), "--firmware", "ardupilot", "--out",
                              (dir / "ap.yaml").string()});
  EXPECT_EQ(ardupilot.code, 1);
  EXPECT_NE(ardupilot.err.find("PSC_ACCZ_FF"), std::string::npos) << ardupilot.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "ap.yaml"));
  // A vehicle value no gain can take (1e308) is refused naming it; it leaked an internal error before.
  const auto huge = test::WriteFile(dir / "huge.params", "1\t1\tMC_ROLLRATE_P\t1e308\t9\n");
  const auto absurd = Cli({"init", "--airframe", Airframe("px4_x500"), "--firmware", "px4", "--current",
                           huge.string(), "--out", (dir / "h.yaml").string()});
  EXPECT_EQ(absurd.code, 1);
  EXPECT_NE(absurd.err.find("huge.params: MC_ROLLRATE_P: expected a value that gives rate_pid.roll.kp in"),
            std::string::npos)
      << absurd.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "h.yaml"));
}

TEST(InitCli, TheVehiclesParametersAreTheStartGains) {
  const auto ulog = quadtune::test::SharedPath("data/ulog/sample.ulg");
  QUADTUNE_REQUIRE_SHARED_FILE(ulog);
  ScratchDir dir;
  const auto run = Cli({"init", "--airframe", Airframe("px4_x500"), "--firmware", "px4", "--current", ulog.string(),
                        "--out", (dir / "p.yaml").string()});
  ASSERT_EQ(run.code, 0) << run.err;
  const ProblemFile file = ReadProblemFile(dir / "p.yaml");
  const auto px4 = Px4Values(file);
  EXPECT_NEAR(px4.at("MC_ROLLRATE_P"), 0.14, 1e-7);  // the log's value (float32)
  EXPECT_NEAR(px4.at("MC_PITCH_P"), 6.0, 1e-6);
}

struct PathCase {
  const char* firmware;
  const char* airframe;
  bool has_check;  // PX4 and ArduPilot: export flies the firmware's laws against the cascade
};

class TuneYourOwnDrone : public ::testing::TestWithParam<PathCase> {};

TEST_P(TuneYourOwnDrone, InitTuneExportWithoutClampAndTheRoundTripWithinOnePercent) {
  const PathCase c = GetParam();
  ScratchDir dir;
  const auto problem = dir / "problem.yaml";
  const auto init = Cli({"init", "--airframe", Airframe(c.airframe), "--firmware", c.firmware, "--out", problem.string()});
  ASSERT_EQ(init.code, 0) << init.err;
  const auto tune = Cli({"tune", "--problem", problem.string(), "--budget", "8", "--out", (dir / "tune").string(),
                         "--quiet", "--json"});
  ASSERT_EQ(tune.code, 0) << tune.err;
  EXPECT_NE(tune.out.find(std::string("\"firmware\":{\"name\":\"") + c.firmware + "\""), std::string::npos);
  const std::string format = c.firmware;
  const auto out = dir / (format == "betaflight" ? "bf.txt" : format == "px4" ? "x.params" : "x.param");
  const auto exported = Cli({"export", "--gains", (dir / "tune" / "gains.yaml").string(), "--airframe",
                             Airframe(c.airframe), "--format", format, "--out", out.string()});
  ASSERT_EQ(exported.code, 0) << exported.err;
  EXPECT_EQ(exported.err.find("rounds to 0"), std::string::npos) << exported.err;
  EXPECT_EQ(exported.err.find("clamped"), std::string::npos) << exported.err;
  if (c.has_check) {
    const double mm = CheckMm(ReadFile(out));
    EXPECT_LT(mm, 10.0) << "1 m step, largest position difference " << mm << " mm";
  }
}

INSTANTIATE_TEST_SUITE_P(EachFirmware, TuneYourOwnDrone,
                         ::testing::Values(PathCase{"px4", "px4_x500", true}, PathCase{"ardupilot", "paper_table1", true},
                                           PathCase{"betaflight", "paper_table1", false}),
                         [](const auto& test) { return std::string(test.param.firmware); });

}  // namespace
}  // namespace quadtune::app
