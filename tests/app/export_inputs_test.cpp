// `quadtune export` with bad input: gains of another family, gains a firmware cannot represent, a
// missing airframe quantity, values outside the documented ranges, a malformed --current file (each
// one clear line naming the file and place, non-zero exit), and the output rules (atomic, --force).
#include <gtest/gtest.h>

#include "app/cli.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/test_data.hpp"

namespace quadtune::app {
namespace {

using test::Cli;
using test::CliRun;
using test::CountLines;
using test::LineContaining;
using test::ReadFile;
using test::Replace;
using test::ScratchDir;
using test::WriteFile;

std::string Source(const std::string& relative) { return (quadtune::test::SourceDir() / relative).string(); }
const std::string kPaper = Source("configs/airframes/paper_table1.yaml");
const std::string kCascade = Source("configs/gains/cascade_paper_table1.yaml");
const std::string kDclipid = Source("configs/gains/dclipid_paper_table1.yaml");
const std::string kPid = Source("configs/gains/pid_paper_table1.yaml");

CliRun Export(const std::string& gains, const std::string& format, std::vector<std::string> more = {},
              const std::string& airframe = kPaper) {
  std::vector<std::string> args = {"export", "--gains", gains, "--airframe", airframe, "--format", format};
  args.insert(args.end(), more.begin(), more.end());
  return Cli(args);
}

void ExpectOneLineError(const CliRun& run, int code, const std::vector<std::string>& parts) {
  EXPECT_EQ(run.code, code) << run.err;
  EXPECT_EQ(CountLines(run.err), 1) << run.err;
  for (const std::string& part : parts) EXPECT_NE(run.err.find(part), std::string::npos) << part << " in: " << run.err;
}

TEST(ExportInputs, GainsOfAnotherFamilyAreRefusedAtTheControllerLine) {
  const int line = LineContaining(ReadFile(kDclipid), "controller:");
  ExpectOneLineError(Export(kDclipid, "px4", {"--clamp"}), kExitBadInput,
                     {kDclipid + ":" + std::to_string(line) + ": controller: expected cascade gains for --format px4",
                      "export with --format c", "found dclipid"});
  ExpectOneLineError(Export(kPid, "ardupilot"), kExitBadInput,
                     {"expected cascade gains for --format ardupilot", "found pid", "no rate loop"});
  ExpectOneLineError(Export(kDclipid, "betaflight"), kExitBadInput, {"expected cascade gains for --format betaflight"});
  ExpectOneLineError(Export(kCascade, "c"), kExitBadInput,
                     {"controller: expected dclipid gains for --format c", "found cascade"});
}

TEST(ExportInputs, GainsTheFirmwareCannotRepresentAreRefused) {
  ScratchDir dir;
  // PX4 and ArduPilot have one horizontal gain for x and y.
  const std::string text = Replace(ReadFile(kCascade), "position_p:\n  x: 1  # 1/s\n  y: 1", "position_p:\n  x: 1  # 1/s\n  y: 0.8");
  const std::string gains = WriteFile(dir / "xy.yaml", text).string();
  ExpectOneLineError(Export(gains, "px4", {"--clamp"}), kExitBadInput,
                     {"xy.yaml: position_p.y: expected the value of position_p.x (PX4 has one MPC_XY_P", "found 0.8"});
  ExpectOneLineError(Export(gains, "ardupilot", {"--clamp"}), kExitBadInput, {"ArduPilot has one PSC_POSXY_P"});
}

TEST(ExportInputs, AMissingAirframeQuantityIsNamedWithItsPlace) {
  ScratchDir dir;
  // The conversions need the maximum rotor speed (T_max = c_T Ω_max², the allocation scale).
  const std::string text = ReadFile(kPaper);
  const std::string airframe =
      WriteFile(dir / "no_max.yaml", Replace(text, "  speed_max_rad_s: 800     # docs/model.md §1.2 [SPEC]: T/W ≈ 4.1, saturation rarely binds\n", ""))
          .string();
  for (const char* format : {"px4", "ardupilot", "betaflight"}) {
    ExpectOneLineError(Export(kCascade, format, {"--clamp"}, airframe), kExitBadInput,
                       {"no_max.yaml:", "motor.speed_max_rad_s"});
  }
  const std::string no_inertia = WriteFile(dir / "no_j.yaml", Replace(text, "  z: 0.0124605\n", "")).string();
  ExpectOneLineError(Export(kDclipid, "c", {}, no_inertia), kExitBadInput, {"no_j.yaml:", "inertia_kg_m2.z"});
}

TEST(ExportInputs, ValuesOutsideTheDocumentedRangeAreRefusedWithNameValueAndRange) {
  ScratchDir dir;
  const auto run = Export(kCascade, "px4", {"--out", (dir / "x.params").string()});
  ExpectOneLineError(run, kExitBadInput,
                     {kCascade + ": expected values inside the PX4 documented ranges (pass --clamp to clamp them)",
                      "MPC_XY_VEL_D_ACC = 0 (range [0.1, 2])"});
  EXPECT_TRUE(dir.Entries().empty());  // nothing written
  const auto ap = Export(kCascade, "ardupilot");
  ExpectOneLineError(ap, kExitBadInput, {"2 outside", "ATC_RAT_RLL_I = 0.00383466 (range [0.01, 2])", "ATC_RAT_PIT_I"});
}

TEST(ExportInputs, ClampIsOnlyOnRequestAndWarns) {
  ScratchDir dir;
  const std::string out = (dir / "x.param").string();
  const auto run = Export(kCascade, "ardupilot", {"--clamp", "--out", out});
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_NE(run.err.find("warning: ATC_RAT_RLL_I = 0.00383466 (range [0.01, 2]) clamped to 0.01"), std::string::npos);
  const std::string text = ReadFile(out);
  EXPECT_NE(text.find("\nATC_RAT_RLL_I,0.01\n"), std::string::npos);
  EXPECT_NE(text.find("# warning: ATC_RAT_RLL_I"), std::string::npos);  // the file says it was clamped
}

// Gains made in another thrust form (velocity_pid.thrust_form) than the target computes: exported, with
// one warning line on stderr and in the file that names both forms, the figure and what to do.
TEST(ExportInputs, AThrustFormOtherThanTheFirmwaresWarnsWithTheFigure) {
  ScratchDir dir;
  const std::string x500 = Source("configs/airframes/px4_x500.yaml");
  const std::string px4_gains = Source("configs/gains/cascade_px4_x500.yaml");
  const std::string ap_gains = Source("configs/gains/cascade_paper_table1_ardupilot.yaml");
  // The matching forms: no warning, and no --clamp needed.
  const auto px4 = Export(px4_gains, "px4", {"--out", (dir / "x500.params").string()}, x500);
  ASSERT_EQ(px4.code, kExitOk) << px4.err;
  EXPECT_EQ(px4.err.find("warning"), std::string::npos) << px4.err;
  const auto ap = Export(ap_gains, "ardupilot", {"--out", (dir / "paper.param").string()});
  ASSERT_EQ(ap.code, kExitOk) << ap.err;
  EXPECT_EQ(ap.err.find("warning"), std::string::npos) << ap.err;
  // Another form: one line each.
  const auto crossed = Export(px4_gains, "ardupilot", {"--clamp", "--out", (dir / "x500.param").string()}, x500);
  ASSERT_EQ(crossed.code, kExitOk) << crossed.err;
  const std::string warning = "warning: cascade_px4_x500.yaml was made with velocity_pid.thrust_form px4, ArduPilot "
                              "computes thrust and tilt as ardupilot: the flown step response will differ from the "
                              "tuned one (";
  const std::size_t at = crossed.err.find(warning);
  ASSERT_NE(at, std::string::npos) << crossed.err;
  const std::string line = crossed.err.substr(at, crossed.err.find('\n', at) - at);
  EXPECT_NE(line.find(" mm on the 1 m x, y, z step, "), std::string::npos) << line;
  EXPECT_NE(line.find("; set thrust_form: ardupilot in the gains and retune (quadtune tune) before flying"),
            std::string::npos) << line;
  EXPECT_NE(ReadFile(dir / "x500.param").find("# " + line), std::string::npos);  // the file says so too
  const auto paper = Export(kCascade, "px4", {"--clamp"});
  ASSERT_EQ(paper.code, kExitOk) << paper.err;
  EXPECT_NE(paper.err.find("thrust_form paper_eq20, PX4 computes thrust and tilt as px4"), std::string::npos) << paper.err;
  // The C99 DCLIPID build computes the paper's form; Betaflight has no velocity loop.
  const std::string dclipid = WriteFile(dir / "d.yaml", Replace(ReadFile(kDclipid), "  tilt_limit_deg: 35  # deg\n",
                                                                "  tilt_limit_deg: 35  # deg\n  thrust_form: px4\n"))
                                  .string();
  const auto c = Export(dclipid, "c");
  ASSERT_EQ(c.code, kExitOk) << c.err;
  EXPECT_NE(c.err.find("d.yaml was made with velocity_pid.thrust_form px4, the C99 DCLIPID build computes thrust and "
                       "tilt as paper_eq20: the flown step response will differ from the tuned one; set thrust_form: "
                       "paper_eq20"),
            std::string::npos)
      << c.err;
  const auto bf = Export(px4_gains, "betaflight", {"--clamp"}, x500);
  EXPECT_EQ(bf.err.find("thrust_form"), std::string::npos) << bf.err;
}

TEST(ExportInputs, OutputsAreAtomicAndNeverOverwrittenWithoutForce) {
  ScratchDir dir;
  const std::string out = (dir / "b.txt").string();
  WriteFile(out, "precious");
  const auto run = Export(kCascade, "betaflight", {"--out", out});
  ExpectOneLineError(run, kExitBadInput, {"b.txt: expected a path that does not exist yet", "--force"});
  EXPECT_EQ(ReadFile(out), "precious");
  ASSERT_EQ(Export(kCascade, "betaflight", {"--out", out, "--force"}).code, kExitOk);
  EXPECT_NE(ReadFile(out).find("set p_roll = 11"), std::string::npos);
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"b.txt"});  // no temporary left behind
}

TEST(ExportInputs, UsageErrorsNameTheOption) {
  ExpectOneLineError(Cli({"export", "--gains", kCascade, "--airframe", kPaper}), kExitUsage, {"--format: expected"});
  ExpectOneLineError(Export(kCascade, "inav"), kExitUsage, {"--format: expected px4, ardupilot, betaflight or c, found 'inav'"});
  ExpectOneLineError(Cli({"export", "--format", "px4", "--airframe", kPaper}), kExitUsage, {"--gains: expected"});
  ExpectOneLineError(Export(kCascade, "px4", {"--current", kPaper}), kExitUsage, {"--current: expected --out FILE"});
  ExpectOneLineError(Export(kCascade, "ardupilot", {"--px4-style", "config"}), kExitUsage, {"--px4-style: expected only with --format px4"});
  ExpectOneLineError(Export(kCascade, "px4", {"--px4-style", "nsh"}), kExitUsage, {"--px4-style: expected params or config"});
  ExpectOneLineError(Export(kCascade, "betaflight", {"--profile", "4"}), kExitUsage, {"--profile: expected a PID profile 0..3"});
  EXPECT_NE(Export(kCascade, "px4", {"--bogus"}).err.find("(see quadtune export --help)"), std::string::npos);
}

TEST(ExportInputs, HelpTeachesEveryOption) {
  const auto run = Cli({"export", "--help"});
  EXPECT_EQ(run.code, kExitOk);
  for (const char* option : {"--gains", "--airframe", "--format", "--out", "--current", "--clamp", "--force",
                             "--px4-style", "--vehicle-id", "--profile"}) {
    EXPECT_NE(run.out.find(option), std::string::npos) << option;
  }
  EXPECT_NE(run.out.find("MPC_THR_HOVER"), std::string::npos);
  EXPECT_NE(Cli({"--help"}).out.find("  export    write gains"), std::string::npos);
}

// A malformed --current file: one line with the file and line number.
struct BadCurrent {
  const char* format;
  std::string text;
  int line;
  std::string expected;
};

TEST(ExportInputs, MalformedCurrentFilesNameFileAndLine) {
  const std::vector<BadCurrent> cases = {
      {"px4", "# saved\n1\t1\tMC_ROLLRATE_P\t0.15\t9\n1\t1\tMC_ROLLRATE_I\t0.2\n", 3,
       "expected 5 TAB-separated fields (vehicle id, component id, name, value, type), found 4 fields"},
      {"px4", "1\t1\tMC_ROLLRATE_P\tfast\t9\n", 1, "MC_ROLLRATE_P: expected a number, found 'fast'"},
      {"px4", "1\t1\tMC_ROLLRATE_P\t0.15\t9\n2\t1\tMC_ROLLRATE_I\t0.2\t9\n", 2, "vehicle id: expected the vehicle id of the rows above (1), found 2"},
      {"px4", "1\t1\tMPC_ACC_DECOUPLE\t1\t4\n", 1, "MPC_ACC_DECOUPLE: expected type 6 (INT32) or 9 (REAL32)"},
      {"px4", "param set MC_ROLL_P\n", 1, "expected 'param set NAME VALUE'"},
      {"ardupilot", "ATC_RAT_RLL_P,0.135\nATC_RAT_RLL_I 0.135 0.2\n", 2, "expected 'NAME,VALUE' or 'NAME VALUE'"},
      {"ardupilot", "# x\natc_rat_rll_p,0.1\n", 2, "expected an ArduPilot parameter name (A-Z, 0-9, _; at most 16)"},
      {"ardupilot", "ATC_RAT_RLL_P,0.1.2\n", 1, "ATC_RAT_RLL_P: expected a number, found '0.1.2'"},
      {"betaflight", "# diff\nprofile 0\nset p_roll = 45\nhello world\n", 4, "expected a Betaflight CLI command"},
      {"betaflight", "set p_roll 45\n", 1, "expected 'set NAME = VALUE'"},
      {"betaflight", "set p_roll = high\n", 1, "p_roll: expected a number, found 'high'"},
      {"c", "static const dclipid_params_t DCLIPID_PARAMS = {\n    .mass_kg = 2.0f,\n    .spin = {1.0f, -x},\n};\n", 3,
       "spin: expected a number or {numbers}"},
  };
  ScratchDir dir;
  for (const BadCurrent& c : cases) {
    const std::string current = WriteFile(dir / "current.txt", c.text).string();
    const std::string gains = std::string(c.format) == "c" ? kDclipid : kCascade;
    const auto run = Export(gains, c.format, {"--clamp", "--current", current, "--out", (dir / "out.txt").string()});
    ExpectOneLineError(run, kExitBadInput, {current + ":" + std::to_string(c.line) + ": ", c.expected});
    EXPECT_FALSE(std::filesystem::exists(dir / "out.txt")) << c.format;
    EXPECT_FALSE(std::filesystem::exists(dir / "out.rollback.txt")) << c.format;
  }
  // An empty file, or one of another firmware, is named too.
  const std::string empty = WriteFile(dir / "empty.params", "# nothing\n").string();
  ExpectOneLineError(Export(kCascade, "px4", {"--clamp", "--current", empty, "--out", (dir / "o").string()}),
                     kExitBadInput, {"empty.params: expected a PX4 parameter file saved from the vehicle", "no parameters"});
  const std::string px4_file = WriteFile(dir / "px4.params", "1\t1\tMC_ROLLRATE_P\t0.15\t9\n").string();
  ExpectOneLineError(Export(kCascade, "betaflight", {"--current", px4_file, "--out", (dir / "o").string()}),
                     kExitBadInput, {"px4.params:1: expected a Betaflight CLI command"});
}

}  // namespace
}  // namespace quadtune::app
