// `quadtune export --current`: the diff against the vehicle's saved parameters (every change over 30 %
// flagged), the rollback file next to the output, and the readers of each firmware's saved format
// (each reads back what its writer wrote).
#include <cmath>

#include <gtest/gtest.h>

#include "app/cli.hpp"
#include "firmware/ardupilot_file.hpp"
#include "firmware/betaflight_file.hpp"
#include "firmware/c_file.hpp"
#include "firmware/parameters.hpp"
#include "firmware/px4_file.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/test_data.hpp"

namespace quadtune::app {
namespace {

using test::Cli;
using test::ReadFile;
using test::Replace;
using test::ScratchDir;
using test::WriteFile;

std::string Source(const std::string& relative) { return (quadtune::test::SourceDir() / relative).string(); }
const std::string kPaper = Source("configs/airframes/paper_table1.yaml");
const std::string kCascade = Source("configs/gains/cascade_paper_table1.yaml");

// A .params file as QGroundControl saves it from a vehicle with system id 7 (PX4 defaults, 18 digits).
const char* kSavedPx4 =
    "# Onboard parameters for Vehicle 7\n#\n# Stack: PX4 Pro\n# Vehicle: Multi-Rotor\n# Version: 1.14.0 dev\n"
    "# Git Revision: a2ba0b9982000000\n#\n# Vehicle-Id Component-Id Name Value Type\n"
    "7\t1\tMC_ROLLRATE_P\t0.150000005960464478\t9\r\n"
    "7\t1\tMC_ROLLRATE_I\t0.200000002980232239\t9\n"
    "7\t1\tMC_ROLL_P\t6.500000000000000000\t9\n"
    "7\t1\tMPC_XY_P\t0.949999988079071045\t9\n"
    "7\t1\tMPC_ACC_DECOUPLE\t1\t6\n"
    "7\t1\tMPC_TILTMAX_AIR\t45.000000000000000000\t9\n"
    "7\t1\tMPC_XY_VEL_P_ACC\t2.000000000000000000\t9\n"
    "7\t1\tSDLOG_PROFILE\t25\t6\n";

TEST(ExportCurrent, Px4DiffFlagsLargeChangesAndWritesTheRollback) {
  ScratchDir dir;
  const std::string current = WriteFile(dir / "saved.params", kSavedPx4).string();
  const std::string out = (dir / "tuned.params").string();
  const auto run = Cli({"export", "--gains", kCascade, "--airframe", kPaper, "--format", "px4", "--clamp", "--current",
                        current, "--out", out});
  ASSERT_EQ(run.code, kExitOk) << run.err;
  // MC_ROLLRATE_P 0.15 → 0.0271: −81.9 %, flagged; MPC_XY_P 0.95 → 1: +5.3 %, not; MPC_XY_VEL_P_ACC same.
  EXPECT_NE(run.out.find("diff against " + current + " (PX4):"), std::string::npos) << run.out;
  auto row = [&](const std::string& name) {
    const std::size_t at = run.out.find("\n  " + name + " ");
    return at == std::string::npos ? std::string() : run.out.substr(at + 1, run.out.find('\n', at + 1) - at - 1);
  };
  EXPECT_NE(row("MC_ROLLRATE_P").find("-81.9 %  > 30 %: apply in stages"), std::string::npos) << row("MC_ROLLRATE_P");
  EXPECT_NE(row("MPC_XY_P").find("+5.3 %"), std::string::npos) << row("MPC_XY_P");
  EXPECT_EQ(row("MPC_XY_P").find("apply in stages"), std::string::npos);
  EXPECT_NE(row("MPC_XY_VEL_P_ACC").find("same"), std::string::npos);
  EXPECT_NE(row("MPC_ACC_DECOUPLE").find("-100.0 %  > 30 %"), std::string::npos);
  EXPECT_NE(row("MPC_Z_P").find("not in the current file"), std::string::npos);
  EXPECT_NE(run.out.find("6 of 43 parameters change, 3 by more than 30 % (apply those in stages: e.g. half-way first, "
                          "fly, then the rest), 36 not in the current file"),
            std::string::npos)
      << run.out;
  // The output takes the saved file's vehicle id, so that QGC accepts it.
  EXPECT_NE(ReadFile(out).find("\n7\t1\tMC_ROLLRATE_P\t0.027115116\t9\n"), std::string::npos);
  // The rollback: the current values of the exported parameters found in the saved file, same format.
  const std::string rollback = (dir / "tuned.rollback.params").string();
  EXPECT_NE(run.out.find("rollback: " + rollback + " (the current values of 7 of the 43 parameters)"), std::string::npos);
  const CurrentFile back = ReadPx4Current(rollback);
  ASSERT_EQ(back.parameters.size(), 7u);
  EXPECT_DOUBLE_EQ(back.Find("MC_ROLLRATE_P")->value, 0.15);
  EXPECT_EQ(back.Find("MPC_ACC_DECOUPLE")->value, 1.0);
  EXPECT_EQ(back.Find("SDLOG_PROFILE"), nullptr);  // not something the export changes
  EXPECT_EQ(*back.vehicle_id, 7);
  EXPECT_NE(ReadFile(rollback).find("Not in the current file, so not restored by this file: MC_ROLLRATE_D"),
            std::string::npos);
  // Both files exist; a second run refuses to overwrite either without --force.
  const auto again = Cli({"export", "--gains", kCascade, "--airframe", kPaper, "--format", "px4", "--clamp",
                          "--current", current, "--out", out});
  EXPECT_EQ(again.code, kExitBadInput);
}

TEST(ExportCurrent, RollbackPathSitsBesideTheOutput) {
  EXPECT_EQ(RollbackPath("/a/b/x.params"), std::filesystem::path("/a/b/x.rollback.params"));
  EXPECT_EQ(RollbackPath("tuned.param"), std::filesystem::path("tuned.rollback.param"));
  EXPECT_EQ(RollbackPath("dir/noext"), std::filesystem::path("dir/noext.rollback"));
}

TEST(ExportCurrent, ChangesFromZeroAreFlagged) {
  ExportPlan plan;
  plan.parameters.push_back({.name = "A", .value = 0.1});
  plan.parameters.push_back({.name = "B", .value = 0.0});
  plan.parameters.push_back({.name = "C", .value = 1.29});
  plan.parameters.push_back({.name = "D", .value = 1.31});
  CurrentFile current;
  current.Add("A", 0.0, 1);
  current.Add("B", 0.0, 2);
  current.Add("C", 1.0, 3);
  current.Add("D", 1.0, 4);
  const std::vector<DiffRow> rows = Diff(plan, current);
  EXPECT_TRUE(rows[0].large);
  EXPECT_FALSE(rows[1].large);
  EXPECT_FALSE(rows[2].large);  // +29 %
  EXPECT_TRUE(rows[3].large);   // +31 %
  EXPECT_NE(DiffText(rows, "v.params", "PX4").find("from 0  > 30 %: apply in stages"), std::string::npos);
}

TEST(ExportCurrent, AChangeWithoutAPercentageIsStillAChange) {
  ExportPlan plan;
  plan.parameters.push_back({.name = "A", .value = 0.2});
  plan.parameters.push_back({.name = "B", .value = 5.0, .type = ParameterType::kInt});
  CurrentFile current;
  current.Add("A", 1e308, 1);   // float32 inf: the change is inf/inf
  current.Add("B", 1e-310, 2);  // 5/1e-310 overflows: not a change from 0
  const std::vector<DiffRow> rows = Diff(plan, current);
  EXPECT_TRUE(rows[0].large);
  EXPECT_TRUE(rows[1].large);
  const std::string text = DiffText(rows, "v.params", "PX4");
  auto change = [&](const std::string& name) {  // the row's text after its "new" column
    const std::size_t at = text.find("\n  " + name + " ");
    return at == std::string::npos ? std::string() : text.substr(at + 37, text.find('\n', at + 1) - at - 37);
  };
  EXPECT_EQ(change("A"), "changed  > 30 %: apply in stages") << text;  // was "-nan %", not flagged
  EXPECT_EQ(change("B"), "changed  > 30 %: apply in stages") << text;  // was "from 0"
  EXPECT_NE(text.find("2 of 2 parameters change, 2 by more than 30 %"), std::string::npos) << text;
}

TEST(ExportCurrent, CurrentValuesTheFirmwareCannotHoldAreRefused) {
  ScratchDir dir;
  const std::string out = (dir / "tuned.params").string();
  struct Case {
    std::string from, to, expected;
  };
  const Case cases[] = {
      {"MC_ROLLRATE_P\t0.150000005960464478", "MC_ROLLRATE_P\t1e308",
       "MC_ROLLRATE_P: expected a current value a float32 parameter holds (|x| <= 3.4028234663852886e+38), found "
       "1e+308"},
      {"MC_ROLL_P\t6.500000000000000000", "MC_ROLL_P\t-3.5e38",
       "MC_ROLL_P: expected a current value a float32 parameter holds (|x| <= 3.4028234663852886e+38), found -3.5e+38"},
  };
  for (const Case& c : cases) {
    const std::string text = Replace(kSavedPx4, c.from, c.to);
    const std::string current = WriteFile(dir / "saved.params", text).string();
    const auto run = Cli({"export", "--gains", kCascade, "--airframe", kPaper, "--format", "px4", "--clamp",
                          "--current", current, "--out", out});
    EXPECT_EQ(run.code, kExitBadInput) << run.out;
    EXPECT_EQ(run.err, current + ":" + std::to_string(test::LineContaining(text, c.to)) + ": " + c.expected + "\n");
    EXPECT_EQ(dir.Entries(), std::vector<std::string>{"saved.params"});  // no output, no rollback
  }
  // An integer parameter (PX4 type 6 in a .params row; any value on a param set line) must be a whole int32.
  const std::string set_lines = "param set MPC_ACC_DECOUPLE 0.5\nparam set MC_ROLLRATE_P 0.15\n";
  const std::string current = WriteFile(dir / "saved.params", set_lines).string();
  const auto run = Cli({"export", "--gains", kCascade, "--airframe", kPaper, "--format", "px4", "--clamp", "--current",
                        current, "--out", out});
  EXPECT_EQ(run.code, kExitBadInput) << run.out;
  EXPECT_EQ(run.err, current + ":1: MPC_ACC_DECOUPLE: expected a current value an int32 parameter holds (a whole "
                               "number from -2147483648 to 2147483647), found 0.5\n");
  WriteFile(dir / "saved.params", Replace(set_lines, "0.5", "1"));
  EXPECT_EQ(Cli({"export", "--gains", kCascade, "--airframe", kPaper, "--format", "px4", "--clamp", "--current",
                 current, "--out", out}).code,
            kExitOk);
}

TEST(ExportCurrent, ArduPilotReadsMissionPlannerMavproxyAndQgcFiles) {
  ScratchDir dir;
  const std::string saved = WriteFile(dir / "saved.param",
                                      "# Mission Planner\nATC_RAT_RLL_P,0.135\nATC_RAT_RLL_I 0.135\n"
                                      "ATC_RAT_RLL_D=0.0036 @READONLY\nPSC_POSXY_P\t1.0 # comment\n"
                                      "1\t1\tMOT_THST_HOVER\t0.35\t9\n")
                                .string();
  const CurrentFile f = ReadArduPilotCurrent(saved);
  ASSERT_EQ(f.parameters.size(), 5u);
  EXPECT_DOUBLE_EQ(f.Find("ATC_RAT_RLL_D")->value, 0.0036);
  EXPECT_DOUBLE_EQ(f.Find("MOT_THST_HOVER")->value, 0.35);
  EXPECT_EQ(f.Find("PSC_POSXY_P")->line, 5);
  const std::string out = (dir / "tuned.param").string();
  const auto run = Cli({"export", "--gains", kCascade, "--airframe", kPaper, "--format", "ardupilot", "--clamp",
                        "--current", saved, "--out", out});
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_NE(run.out.find("ATC_RAT_RLL_P     0.135"), std::string::npos) << run.out;
  const CurrentFile rollback = ReadArduPilotCurrent(dir / "tuned.rollback.param");
  EXPECT_EQ(rollback.parameters.size(), 5u);
  EXPECT_DOUBLE_EQ(rollback.Find("ATC_RAT_RLL_P")->value, 0.135);
}

TEST(ExportCurrent, BetaflightReadsTheChosenProfileOfADiff) {
  ScratchDir dir;
  const std::string diff = WriteFile(dir / "diff.txt",
                                     "# version\n# Betaflight / STM32F7X2 4.4.2\nboard_name MATEKF722\nfeature -AIRMODE\n"
                                     "set gyro_lpf1_type = PT1\nbatch start\n\nprofile 0\nset p_roll = 45\nset i_roll = 80\n"
                                     "profile 1\nset p_roll = 60\n\nrateprofile 0\nset roll_rc_rate = 7\n"
                                     "# restore original profile selection\nprofile 0\nbatch end\nsave\n")
                               .string();
  const CurrentFile p0 = ReadBetaflightCurrent(diff, 0);
  EXPECT_DOUBLE_EQ(p0.Find("p_roll")->value, 45.0);
  EXPECT_DOUBLE_EQ(p0.Find("i_roll")->value, 80.0);
  EXPECT_EQ(p0.Find("gyro_lpf1_type"), nullptr);  // not a number, not a gain: skipped
  const CurrentFile p1 = ReadBetaflightCurrent(diff, 1);
  EXPECT_DOUBLE_EQ(p1.Find("p_roll")->value, 60.0);
  EXPECT_EQ(p1.Find("i_roll"), nullptr);
  const std::string out = (dir / "tuned.txt").string();
  const auto run = Cli({"export", "--gains", kCascade, "--airframe", kPaper, "--format", "betaflight", "--profile", "1",
                        "--current", diff, "--out", out});
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_NE(ReadFile(out).find("\nprofile 1\nset p_roll = 11\n"), std::string::npos);
  EXPECT_NE(run.out.find("-81.7 %  > 30 %: apply in stages"), std::string::npos) << run.out;
  EXPECT_NE(ReadFile(dir / "tuned.rollback.txt").find("profile 1\nset p_roll = 60\nsave\n"), std::string::npos);
}

TEST(ExportCurrent, CHeaderDiffAndAPartialCurrentIsRefused) {
  ScratchDir dir;
  const std::string bundled = Source("firmware/dclipid/dclipid_params.h");
  const std::string gains = Source("configs/gains/dclipid_paper_table1.yaml");
  const std::string out = (dir / "new.h").string();
  const auto run = Cli({"export", "--gains", gains, "--airframe", kPaper, "--format", "c", "--current", bundled, "--out", out});
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_NE(run.out.find("0 of 74 parameters change, 0 by more than 30 %"), std::string::npos) << run.out;
  const CurrentFile rollback = ReadCCurrent(dir / "new.rollback.h"), next = ReadCCurrent(out);
  ASSERT_EQ(rollback.parameters.size(), 74u);
  for (const CurrentParameter& p : next.parameters) EXPECT_EQ(rollback.Find(p.name)->value, p.value) << p.name;
  // A header missing fields would roll back to zeros: refused.
  const std::string partial = WriteFile(dir / "partial.h", "static const dclipid_params_t P = {\n    .mass_kg = 2.0f,\n};\n").string();
  const auto refused = Cli({"export", "--gains", gains, "--airframe", kPaper, "--format", "c", "--current", partial,
                            "--out", (dir / "x.h").string()});
  EXPECT_EQ(refused.code, kExitBadInput);
  EXPECT_NE(refused.err.find("partial.h: expected every field of dclipid_params_t"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("73 values missing"), std::string::npos) << refused.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.h"));
  EXPECT_FALSE(std::filesystem::exists(dir / "x.rollback.h"));
}

TEST(ExportCurrent, EveryWriterIsReadBackByItsReader) {
  ExportPlan plan;
  plan.firmware = "test";
  plan.parameters = {{.name = "MC_ROLL_P", .value = 6.25},
                     {.name = "MPC_ACC_DECOUPLE", .value = 0, .type = ParameterType::kInt},
                     {.name = "MC_ROLLRATE_I", .value = 0.0027115117}};
  const ExportSource source{.gains_file = "g.yaml", .family = "cascade", .gains_airframe = "", .airframe_file = "a.yaml",
                            .airframe_name = "a"};
  ScratchDir dir;
  for (Px4Style style : {Px4Style::kParams, Px4Style::kConfig}) {
    const auto path = WriteFile(dir / "p", Px4FileText(plan, source, {.style = style, .vehicle_id = 3, .component_id = 1}));
    const CurrentFile f = ReadPx4Current(path);
    ASSERT_EQ(f.parameters.size(), 3u);
    EXPECT_FLOAT_EQ(static_cast<float>(f.Find("MC_ROLLRATE_I")->value), 0.0027115117f);
    if (style == Px4Style::kParams) {
      EXPECT_EQ(*f.vehicle_id, 3);
    }
  }
  EXPECT_EQ(ReadArduPilotCurrent(WriteFile(dir / "a", ArduPilotFileText(plan, source))).Find("MC_ROLL_P")->value, 6.25);
  ExportPlan ints = plan;
  for (auto& p : ints.parameters) p.value = std::round(p.value);
  EXPECT_EQ(ReadBetaflightCurrent(WriteFile(dir / "b", BetaflightFileText(ints, source, 2)), 2).Find("MC_ROLL_P")->value, 6.0);
  ExportPlan c;
  c.parameters = {{.name = "mass_kg", .value = 2.0},
                  {.name = "m[0][0]", .value = 1.5}, {.name = "m[0][1]", .value = -2}, {.name = "m[1][0]", .value = 3},
                  {.name = "m[1][1]", .value = 4}, {.name = "v[0]", .value = 0.25}, {.name = "v[1]", .value = 1e-5},
                  {.name = "n", .value = 3, .type = ParameterType::kInt}};
  const CurrentFile h = ReadCCurrent(WriteFile(dir / "h", CHeaderText(c, source)));
  ASSERT_EQ(h.parameters.size(), 8u);
  EXPECT_EQ(h.Find("m[1][0]")->value, 3.0);
  EXPECT_FLOAT_EQ(static_cast<float>(h.Find("v[1]")->value), 1e-5f);
  EXPECT_EQ(h.Find("n")->value, 3.0);
}

TEST(ExportCurrent, ADirectoryIsSaidToBeOne) {
  ScratchDir dir;
  std::filesystem::create_directories(dir / "params");
  const auto run = Cli({"export", "--gains", Source("configs/gains/cascade_px4_x500.yaml"), "--airframe",
                        Source("configs/airframes/px4_x500.yaml"), "--format", "px4", "--current",
                        (dir / "params").string(), "--out", (dir / "x.params").string()});
  EXPECT_EQ(run.code, 1);
  EXPECT_NE(run.err.find("--current: expected a parameter file or a flight log, found a directory"), std::string::npos)
      << run.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.params"));
}

// A parameter set twice in a saved file: the last value is compared (the firmware keeps it), and said.
TEST(ExportCurrent, AParameterSetTwiceIsWarnedAboutAndTheLastValueTaken) {
  ScratchDir dir;
  const auto current = WriteFile(dir / "twice.params", "1\t1\tMC_ROLLRATE_P\t0.15\t9\n1\t1\tMC_ROLLRATE_P\t0.2\t9\n");
  const auto run = Cli({"export", "--gains", Source("configs/gains/cascade_px4_x500.yaml"), "--airframe",
                        Source("configs/airframes/px4_x500.yaml"), "--format", "px4", "--current", current.string(),
                        "--out", (dir / "x.params").string()});
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.err.find("twice.params:2: MC_ROLLRATE_P set again (before at line 1, 0.15): the last value, 0.2"),
            std::string::npos)
      << run.err;
  EXPECT_NE(run.out.find("MC_ROLLRATE_P     0.2 "), std::string::npos) << run.out;
}

}  // namespace
}  // namespace quadtune::app
