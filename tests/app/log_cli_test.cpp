// `quadtune log` (info, csv, params, airframe), `identify --log` on flight logs and `export --current`
// from flight logs and PX4 airframe files, on the real logs in ../shared/data.
#include <sstream>

#include <gtest/gtest.h>

#include "app/log_command.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/test_data.hpp"

namespace quadtune::app {
namespace {

using test::Cli;
using test::ReadFile;
using test::ScratchDir;
using test::WriteFile;

std::string Shared(const std::string& relative) { return quadtune::test::SharedPath(relative).string(); }
std::string Source(const std::string& relative) { return (quadtune::test::SourceDir() / relative).string(); }

TEST(LogCli, InfoListsEveryTopicOfAUlogWithRowsAndRate) {
  const std::string ulog = Shared("data/ulog/sample.ulg");
  QUADTUNE_REQUIRE_SHARED_FILE(std::filesystem::path(ulog));
  const auto run = Cli({"log", "info", ulog});
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.out.find("PX4 ULog version 0"), std::string::npos) << run.out;  // a 2016 log
  EXPECT_NE(run.out.find("parameters: 493"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("dropouts: 4"), std::string::npos) << run.out;
  // sample_reference.csv: sensor_combined 17070 rows over 112.614..181.494 s: 247.8 Hz.
  EXPECT_NE(run.out.find("sensor_combined:0"), std::string::npos);
  EXPECT_NE(run.out.find("17070    247.8"), std::string::npos) << run.out;
}

TEST(LogCli, InfoJsonIsOneObjectWithEveryTopic) {
  const std::string bin = Shared("data/dataflash/backend_log_80k.bin");
  QUADTUNE_REQUIRE_SHARED_FILE(std::filesystem::path(bin));
  const auto run = Cli({"log", "info", bin, "--json"});
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_EQ(run.out.front(), '{');
  EXPECT_EQ(test::CountLines(run.out), 1);
  EXPECT_NE(run.out.find("\"format\":\"dataflash\""), std::string::npos);
  EXPECT_NE(run.out.find("\"name\":\"PARM\""), std::string::npos);
  EXPECT_NE(run.out.find("\"truncated_at_byte\":81918"), std::string::npos) << run.out.substr(0, 400);
}

TEST(LogCli, CsvWritesOneTopicWithTimeInSeconds) {
  const std::string ulog = Shared("data/ulog/sample.ulg");
  QUADTUNE_REQUIRE_SHARED_FILE(std::filesystem::path(ulog));
  ScratchDir dir;
  const auto run = Cli({"log", "csv", ulog, "--topic", "sensor_combined:0", "--out", (dir / "gyro.csv").string()});
  ASSERT_EQ(run.code, 0) << run.err;
  const std::string csv = ReadFile(dir / "gyro.csv");
  EXPECT_EQ(csv.rfind("time_s,timestamp,", 0), 0u) << csv.substr(0, 200);
  EXPECT_EQ(test::CountLines(csv), 1 + 17070);
  // The first row's time is its timestamp in seconds (112614307 us in the reference).
  EXPECT_EQ(csv.substr(csv.find('\n') + 1, 21), "112.614307,112614307,");
  // Without --out to stdout; a second run refuses to overwrite without --force.
  const auto again = Cli({"log", "csv", ulog, "--topic", "sensor_combined", "--out", (dir / "gyro.csv").string()});
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.err.find("--force"), std::string::npos) << again.err;
}

TEST(LogCli, CsvOfAnAbsentTopicNamesTheTopicsThatExist) {
  const std::string ulog = Shared("data/ulog/sample.ulg");
  QUADTUNE_REQUIRE_SHARED_FILE(std::filesystem::path(ulog));
  const auto run = Cli({"log", "csv", ulog, "--topic", "sensor_gyro_fft"});
  EXPECT_EQ(run.code, 1);
  EXPECT_ONE_LINE(run.err.substr(0, run.err.size() - 1));
  EXPECT_NE(run.err.find("sensor_combined"), std::string::npos) << run.err;
}

TEST(LogCli, CsvReadsStandardInput) {
  const std::string bin = Shared("data/dataflash/backend_log_80k.bin");
  QUADTUNE_REQUIRE_SHARED_FILE(std::filesystem::path(bin));
  std::istringstream in(ReadFile(bin));
  std::ostringstream out, err;
  ASSERT_EQ(RunLog({"csv", "-", "--topic", "IMU:1"}, in, out, err), 0) << err.str();
  // backend_log_80k: IMU instance 1 has 10 rows.
  EXPECT_EQ(test::CountLines(out.str()), 1 + 10) << out.str();
  EXPECT_NE(out.str().find("GyrX"), std::string::npos);
}

TEST(LogCli, ParamsPrintsTheRealValues) {
  const std::string ulog = Shared("data/ulog/sample.ulg");
  const std::string bin = Shared("data/dataflash/backend_log_80k.bin");
  QUADTUNE_REQUIRE_SHARED_FILE(std::filesystem::path(ulog));
  QUADTUNE_REQUIRE_SHARED_FILE(std::filesystem::path(bin));
  const auto px4 = Cli({"log", "params", ulog});
  ASSERT_EQ(px4.code, 0) << px4.err;
  // float32 parameters at float32 precision: the shortest text that reads back as the same float.
  EXPECT_NE(px4.out.find("\nMC_ROLLRATE_P 0.14\n"), std::string::npos);
  EXPECT_NE(px4.out.find("\nSYS_AUTOSTART 10020\n"), std::string::npos);
  const auto ap = Cli({"log", "params", bin, "--json"});
  ASSERT_EQ(ap.code, 0) << ap.err;
  EXPECT_NE(ap.out.find("\"ATC_RAT_RLL_P\":0.121,"), std::string::npos) << ap.out.substr(0, 300);
}

TEST(LogCli, AirframeDraftTakesTheRotorsFromPx4ControlAllocation) {
  const std::string ulog = Shared("data/ulog/sample_px4_events.ulg");
  QUADTUNE_REQUIRE_SHARED_FILE(std::filesystem::path(ulog));
  ScratchDir dir;
  const auto run = Cli({"log", "airframe", ulog, "--out", (dir / "draft.yaml").string()});
  ASSERT_EQ(run.code, 0) << run.err;
  const std::string yaml = ReadFile(dir / "draft.yaml");
  // The SITL quad (CA_ROTOR0_PX 0.1515, PY 0.245, KM 0.05 in FRD): front-right, ccw; FLU y = -PY,
  // printed at the float precision the parameters have.
  EXPECT_NE(yaml.find("position_m: [0.1515, -0.245, 0]"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("spin: ccw"), std::string::npos);
  EXPECT_NE(yaml.find("spin: cw"), std::string::npos);
  EXPECT_NE(yaml.find("mass_kg: null"), std::string::npos);
  // The draft is refused by the airframe loader until the nulls are filled, naming the first one.
  const auto simulate = Cli({"simulate", "--airframe", (dir / "draft.yaml").string()});
  EXPECT_EQ(simulate.code, 1);
  EXPECT_NE(simulate.err.find("mass_kg"), std::string::npos) << simulate.err;
}

TEST(LogCli, AirframeDraftTakesTheLayoutFromArduPilotFrameClassAndType) {
  const std::string bin = Shared("data/dataflash/backend_log_80k.bin");
  QUADTUNE_REQUIRE_SHARED_FILE(std::filesystem::path(bin));
  ScratchDir dir;
  const auto run = Cli({"log", "airframe", bin, "--out", (dir / "draft.yaml").string()});
  ASSERT_EQ(run.code, 0) << run.err;
  const std::string yaml = ReadFile(dir / "draft.yaml");
  EXPECT_NE(yaml.find("# Frame: ArduPilot FRAME_CLASS 1 (quad)"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("# Filter: INS_GYRO_FILTER"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("# Hover throttle"), std::string::npos) << yaml;
}

TEST(LogCli, BadInputIsOneLineAndExitOne) {
  ScratchDir dir;
  const std::string junk = WriteFile(dir / "junk.ulg", "ULog\x01\x12\x36 not really").string();
  const auto run = Cli({"log", "info", junk});
  EXPECT_EQ(run.code, 1);
  EXPECT_EQ(test::CountLines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find("junk.ulg"), std::string::npos);
  EXPECT_EQ(Cli({"log", "frobnicate", junk}).code, 2);
  EXPECT_EQ(Cli({"log", "csv", junk}).code, 2);  // no --topic
}

// identify on each kind of flight log: the SITL ULog's ESC telemetry (4 Hz) cannot resolve the motor
// lag and says so with the rate; the blackbox CSV fits in the range of its PROVENANCE.md.
TEST(LogIdentify, SlowRotorSpeedIsRefusedWithTheRateAndHowToLogFaster) {
  const std::string ulog = Shared("data/ulog/sample_px4_events.ulg");
  QUADTUNE_REQUIRE_SHARED_FILE(std::filesystem::path(ulog));
  const auto run = Cli({"identify", "--log", ulog});
  EXPECT_EQ(run.code, 1);
  EXPECT_EQ(test::CountLines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find("esc_status.esc[0].esc_rpm"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("found 4.03 Hz"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("cannot be resolved"), std::string::npos);
  EXPECT_NE(run.err.find("SDLOG_PROFILE"), std::string::npos);
}

TEST(LogIdentify, LogsWithoutRotorSpeedSaySo) {
  const std::string ulog = Shared("data/ulog/sample.ulg");
  const std::string bin = Shared("data/dataflash/backend_log_80k.bin");
  QUADTUNE_REQUIRE_SHARED_FILE(std::filesystem::path(ulog));
  QUADTUNE_REQUIRE_SHARED_FILE(std::filesystem::path(bin));
  const auto px4 = Cli({"identify", "--log", ulog});
  EXPECT_EQ(px4.code, 1);
  EXPECT_NE(px4.err.find("esc_status"), std::string::npos) << px4.err;
  const auto ap = Cli({"identify", "--log", bin});
  EXPECT_EQ(ap.code, 1);
  EXPECT_NE(ap.err.find("message ESC"), std::string::npos) << ap.err;
}

TEST(LogIdentify, BlackboxCsvIsRecognisedAndFitsInTheProvenanceRange) {
  const std::string csv = Shared("data/flight-logs/LOG00258_flight.csv");
  QUADTUNE_REQUIRE_SHARED_FILE(std::filesystem::path(csv));
  const auto run = Cli({"identify", "--log", csv, "--start", "1.3", "--end", "2.1", "--json"});
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.err.find("blackbox-csv, 4280 rows, 4 motors (command as dshot, speed in rad_s)"), std::string::npos)
      << run.err;
  // PROVENANCE.md (motor-logs): T_m 24-28 ms per motor, delay 0-2 ms (at most one log sample).
  const auto number_after = [&](const std::string& key) {
    const std::size_t at = run.out.find(key);
    EXPECT_NE(at, std::string::npos) << key;
    return std::stod(run.out.substr(at + key.size()));
  };
  const double rise_s = number_after("\"time_constant_s\":{\"value\":");
  const double delay_s = number_after("\"delay_s\":{\"value\":");
  EXPECT_GT(rise_s, 0.022);
  EXPECT_LT(rise_s, 0.032);
  EXPECT_GE(delay_s, 0.0);
  EXPECT_LT(delay_s, 0.004);
}

// export --current against what is on the vehicle: a ULog's PX4 parameters, a DataFlash log's PARM.
TEST(LogExport, CurrentFromAUlogDiffsAgainstTheLoggedParameters) {
  const std::string ulog = Shared("data/ulog/sample.ulg");
  QUADTUNE_REQUIRE_SHARED_FILE(std::filesystem::path(ulog));
  ScratchDir dir;
  const auto run = Cli({"export", "--gains", Source("configs/gains/cascade_px4_x500.yaml"), "--airframe",
                        Source("configs/airframes/px4_x500.yaml"), "--format", "px4", "--current", ulog, "--out",
                        (dir / "x500.params").string()});
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.out.find("MC_ROLLRATE_P     0.14 "), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("MC_YAWRATE_P      0.2 "), std::string::npos) << run.out;
  // The rollback file holds the logged values.
  EXPECT_NE(ReadFile(dir / "x500.rollback.params").find("MC_ROLLRATE_P\t0.14"), std::string::npos);
  // A ULog is PX4's: with --format ardupilot it is refused.
  const auto wrong = Cli({"export", "--gains", Source("configs/gains/cascade_px4_x500.yaml"), "--airframe",
                          Source("configs/airframes/px4_x500.yaml"), "--format", "ardupilot", "--clamp", "--current",
                          ulog, "--out", (dir / "x.param").string()});
  EXPECT_EQ(wrong.code, 1);
  EXPECT_NE(wrong.err.find("a ULog goes with px4"), std::string::npos) << wrong.err;
}

TEST(LogExport, CurrentFromADataflashLogDiffsAgainstItsParm) {
  const std::string bin = Shared("data/dataflash/backend_log_80k.bin");
  QUADTUNE_REQUIRE_SHARED_FILE(std::filesystem::path(bin));
  ScratchDir dir;
  const auto run = Cli({"export", "--gains", Source("configs/gains/cascade_paper_table1_ardupilot.yaml"),
                        "--airframe", Source("configs/airframes/paper_table1.yaml"), "--format", "ardupilot",
                        "--current", bin, "--out", (dir / "paper.param").string()});
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.out.find("ATC_RAT_RLL_P     0.121 "), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("apply in stages"), std::string::npos);
}

TEST(LogExport, CurrentFromAPx4AirframeFileSkipsItsShellLines) {
  ScratchDir dir;
  const std::string airframe = WriteFile(dir / "4001_quad_x",
                                         "#!/bin/sh\n"
                                         "# @name Generic Quadcopter\n"
                                         "# @type Quadrotor x\n"
                                         ". ${R}etc/init.d/rc.mc_defaults\n"
                                         "set VEHICLE_TYPE mc\n"
                                         "param set-default CA_ROTOR_COUNT 4\n"
                                         "param set-default MC_ROLLRATE_P 0.18\n"
                                         "param set MC_PITCHRATE_P 0.16\n"
                                         "if [ $AUTOCNF = yes ]\nthen\n  param set-default -s MPC_XY_P 0.9\nfi\n")
                                   .string();
  const auto run = Cli({"export", "--gains", Source("configs/gains/cascade_px4_x500.yaml"), "--airframe",
                        Source("configs/airframes/px4_x500.yaml"), "--format", "px4", "--current", airframe, "--out",
                        (dir / "x500.params").string()});
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.out.find("MC_ROLLRATE_P     0.18 "), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("MPC_XY_P          0.9 "), std::string::npos) << run.out;
  EXPECT_NE(run.err.find("5 lines"), std::string::npos) << run.err;  // ., set, if, then, fi
}

}  // namespace
}  // namespace quadtune::app
