// `quadtune identify` through RunCli: outputs in --out (a motor section an airframe file accepts,
// report, fit CSV, plots), --json, --force, exit codes and one-line errors for every bad input.
#include <cstdio>
#include <cstdlib>

#include <gtest/gtest.h>

#include "io/airframe_file.hpp"
#include "app/cli.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/optimize/synthetic_motor_log.hpp"
#include "tests/test_data.hpp"

namespace quadtune::app {
namespace {

using test::Cli;
using test::ReadFile;
using test::ScratchDir;
using test::WriteFile;

// A synthetic thrust-stand log as a mapped CSV: time in ms, PWM command, speed in RPM.
std::filesystem::path SyntheticCsv(const ScratchDir& dir, int steps = 8) {
  quadtune::test::SyntheticLogOptions o;
  o.steps = steps;
  o.seed = 17;
  const MotorChannel c = quadtune::test::MakeSyntheticLog({}, o);
  std::string csv = "# synthetic log made by the project's plant\ntime_ms,pwm_us,speed_rpm,unused\n";
  char line[128];
  for (std::size_t i = 0; i < c.time_s.size(); ++i) {
    std::snprintf(line, sizeof line, "%.6f,%.3f,%.4f,\n", 1e3 * c.time_s[i], 1000.0 + 1000.0 * c.throttle[i],
                  c.speed_rad_s[i] * 60.0 / (2.0 * 3.141592653589793));
    csv += line;
  }
  return WriteFile(dir / "synthetic.csv", csv);
}

std::vector<std::string> Mapping(const std::filesystem::path& log) {
  return {"identify", "--log", log.string(), "--time", "time_ms", "--command", "pwm_us", "--speed", "speed_rpm"};
}

std::string LastLine(const std::string& text) {
  std::string t = text;
  while (!t.empty() && t.back() == '\n') t.pop_back();
  return t.substr(t.rfind('\n') == std::string::npos ? 0 : t.rfind('\n') + 1);
}

// `csv` with the cell in column `column` (1-based) of line `line` (1-based) set to `value`.
std::string WithCell(const std::string& csv, int line, int column, const std::string& value) {
  std::size_t begin = 0;
  for (int n = 1; n < line; ++n) begin = csv.find('\n', begin) + 1;
  for (int c = 1; c < column; ++c) begin = csv.find(',', begin) + 1;
  const std::size_t end = csv.find_first_of(",\n", begin);
  return csv.substr(0, begin) + value + csv.substr(end);
}

bool HaveGnuplot() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

TEST(IdentifyCli, HelpTeachesOptionsUnitsAndTheRealLogExamples) {
  const auto run = Cli({"identify", "--help"});
  EXPECT_EQ(run.code, kExitOk);
  for (const char* option : {"--log", "--format", "--time", "--command", "--speed", "--time-unit", "--command-unit",
                             "--speed-unit", "--poles", "--motor", "--start", "--end", "--out", "--json", "--force",
                             "--symmetric", "--shared-map", "--loss", "--no-plots"}) {
    EXPECT_NE(run.out.find(option), std::string::npos) << option;
  }
  EXPECT_NE(run.out.find("dshot       G = (value - 48)/1999"), std::string::npos);
  EXPECT_NE(run.out.find("pwm_us      G = (us - 1000)/1000"), std::string::npos);
  EXPECT_NE(run.out.find("quadtune identify --log ../shared/data/motor-logs/SO_V5_TimeConstant_Test_2023-12-16_130840.csv"),
            std::string::npos);
  EXPECT_NE(run.out.find("quadtune identify --log ../shared/data/motor-logs/LOG00258_motors_extract.csv"), std::string::npos);
  EXPECT_NE(run.out.find("time_constant_ci95_s"), std::string::npos);
}

TEST(IdentifyCli, WritesAMotorSectionAnAirframeFileAccepts) {
  ScratchDir dir;
  const auto log = SyntheticCsv(dir);
  std::vector<std::string> args = Mapping(log);
  args.insert(args.end(), {"--out", (dir / "id").string()});
  if (!HaveGnuplot()) args.push_back("--no-plots");
  const auto run = Cli(args);
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_NE(run.out.find("motor identification: 8 of 8 steps used"), std::string::npos) << run.out;
  EXPECT_NE(run.err.find("(command as pwm_us, speed in rpm)"), std::string::npos) << run.err;  // units from the header
  const std::string yaml = ReadFile(dir / "id" / "motor.yaml");
  for (const char* key : {"\nmotor:\n", "  time_constant_s: ", "  time_constant_ci95_s: [", "  time_constant_fall_s: ",
                          "  delay_s: ", "  delay_ci95_s: [", "  speed_min_rad_s: ", "  speed_max_rad_s: ",
                          "  throttle_slope_rad_s: ", "  throttle_offset_rad_s: "}) {
    EXPECT_NE(yaml.find(key), std::string::npos) << key << "\n" << yaml;
  }
  EXPECT_NE(ReadFile(dir / "id" / "report.txt").find("T_fall"), std::string::npos);
  EXPECT_EQ(ReadFile(dir / "id" / "fit.csv").rfind("step,t_s,throttle,measured_rad_s,step_fit_rad_s,joint_model_rad_s\n", 0), 0u);
  if (HaveGnuplot()) {
    EXPECT_GT(std::filesystem::file_size(dir / "id" / "step_01.png"), 1000u);
    EXPECT_TRUE(std::filesystem::exists(dir / "id" / "step_08.png"));
  }
  // Paste the motor section into an airframe file: it loads, with the intervals.
  std::string airframe = ReadFile(quadtune::test::SourceDir() / "configs" / "airframes" / "paper_table1.yaml");
  const std::size_t motor = airframe.find("\nmotor:\n");
  ASSERT_NE(motor, std::string::npos);
  std::size_t end = airframe.find("\n", motor + 8);
  while (end != std::string::npos && end + 1 < airframe.size() && airframe[end + 1] == ' ') end = airframe.find("\n", end + 1);
  airframe.replace(motor + 1, end - motor, yaml.substr(yaml.find("motor:\n")));
  const auto pasted = WriteFile(dir / "pasted.yaml", airframe);
  const AirframeFile loaded = ReadAirframeFile(pasted);
  const MotorModel& m = loaded.airframe.motor;
  const quadtune::test::SyntheticMotor truth;
  EXPECT_NEAR(m.time_constant_s, truth.rise_s, 0.003);
  EXPECT_NEAR(m.time_constant_fall_s, truth.fall_s, 0.003);
  EXPECT_NEAR(m.delay_s, truth.delay_s, 0.0015);
  ASSERT_TRUE(m.time_constant_ci95_s.has_value());
  ASSERT_TRUE(m.delay_ci95_s.has_value());
  EXPECT_LT(m.delay_ci95_s->lo, m.delay_s);
  EXPECT_GT(m.delay_ci95_s->hi, m.delay_s);
  EXPECT_NEAR(m.throttle_slope_rad_s, 3000.0, 100.0);  // per unit throttle: PWM 1000..2000 us
}

TEST(IdentifyCli, JsonHasEveryFigure) {
  ScratchDir dir;
  std::vector<std::string> args = Mapping(SyntheticCsv(dir, 4));
  args.push_back("--json");
  const auto run = Cli(args);
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_EQ(run.out.rfind("{\"command\":\"identify\"", 0), 0u);
  EXPECT_EQ(test::CountLines(run.out), 1);
  for (const char* key : {"\"steps\":[", "\"quality\":{", "\"sample_rate_hz\":", "\"gaps\":", "\"signal_to_noise\":",
                          "\"saturated_fraction\":", "\"joint\":{", "\"ci95\":[", "\"rmse_rad_s\":", "\"r_squared\":",
                          "\"motor\":{", "\"time_constant_ci95_s\":[", "\"command_unit\":\"pwm_us\"",
                          "\"slope_rad_s_per_command_unit\":"}) {
    EXPECT_NE(run.out.find(key), std::string::npos) << key;
  }
  EXPECT_NE(run.err.find("motor identification: 4 of 4 steps used"), std::string::npos);  // the table on stderr
}

TEST(IdentifyCli, NeverOverwritesWithoutForce) {
  ScratchDir dir;
  const auto log = SyntheticCsv(dir, 4);
  std::vector<std::string> args = Mapping(log);
  args.insert(args.end(), {"--out", (dir / "id").string(), "--no-plots"});
  std::filesystem::create_directories(dir / "id");
  WriteFile(dir / "id" / "motor.yaml", "mine");
  const auto refused = Cli(args);
  EXPECT_EQ(refused.code, kExitBadInput);
  EXPECT_EQ(refused.err, (dir / "id" / "motor.yaml").string() +
                             ": expected a path that does not exist yet, found an existing file (pass --force to overwrite it)\n");
  EXPECT_EQ(ReadFile(dir / "id" / "motor.yaml"), "mine");
  EXPECT_EQ(std::vector<std::string>{"motor.yaml"}, [&] {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir / "id")) names.push_back(e.path().filename().string());
    return names;
  }());  // nothing half-written beside it
  args.push_back("--force");
  EXPECT_EQ(Cli(args).code, kExitOk);
  EXPECT_NE(ReadFile(dir / "id" / "motor.yaml"), "mine");
}

TEST(IdentifyCli, FewerThanTwoStepsIsOneLine) {
  ScratchDir dir;
  const auto log = WriteFile(dir / "one.csv", "t,u,w\n0,0.2,500\n0.01,0.2,500\n0.02,0.6,900\n0.03,0.6,1000\n");
  const auto run = Cli({"identify", "--log", log.string(), "--time", "t", "--command", "u", "--speed", "w"});
  EXPECT_EQ(run.code, kExitBadInput);
  EXPECT_EQ(LastLine(run.err), log.string() +
                                   ": expected at least two command steps (a change of >= 0.05 of full throttle between "
                                   "two samples) in 'u', found 1 at 0.020 s");
}

TEST(IdentifyCli, NoUsableStepIsOneLineAfterTheTable) {
  ScratchDir dir;
  std::string csv = "t,u,w\n";
  for (int i = 0; i < 400; ++i) {
    const bool on = (i / 100) % 2 == 1;
    csv += std::to_string(0.01 * i) + "," + (on ? "1000" : "0") + "," + (on ? "2000" : "0") + "\n";
  }
  const auto log = WriteFile(dir / "stopped.csv", csv);
  const auto run =
      Cli({"identify", "--log", log.string(), "--time", "t", "--command", "u", "--speed", "w", "--command-unit", "dshot"});
  EXPECT_EQ(run.code, kExitBadInput);
  EXPECT_NE(run.out.find("EXCLUDED: command disarms the motor (DShot 0)"), std::string::npos) << run.out;
  EXPECT_EQ(LastLine(run.err), log.string() + ": expected at least one usable step, found none: no usable step: every "
                                              "step is excluded (see the steps' reasons)");
}

TEST(IdentifyCli, BadInputsEndInOneLineAndExitOne) {
  ScratchDir dir;
  const auto ok = SyntheticCsv(dir, 4);
  struct Case {
    std::string file;
    std::vector<std::string> extra;
    std::string expected_start;
  };
  const std::vector<Case> cases = {
      {"missing.csv", {"--time", "t", "--command", "u", "--speed", "w"}, (dir / "missing.csv").string() + ": expected an existing log file"},
      {ok.filename().string(), {"--time", "time_ms", "--command", "pwm_us", "--speed", "omega"},
       ok.string() + ":2: --speed 'omega': expected a column of the header, found no such column; the columns are "
                     "'time_ms', 'pwm_us', 'speed_rpm', 'unused'"},
      {"text.csv", {"--time", "t", "--command", "u", "--speed", "w"}, (dir / "text.csv").string() + ":3:2: column 'u': expected a number"},
      {"back.csv", {"--time", "t", "--command", "u", "--speed", "w"}, (dir / "back.csv").string() + ":4:1: column 't': expected time that never goes back"},
      {"zero.csv", {"--time", "t", "--command", "u", "--speed", "w"},
       (dir / "zero.csv").string() + ":1: column 'w' (--speed) is all zero: the classic wrong-column mistake; did you mean 'rpm'?"},
  };
  WriteFile(dir / "text.csv", "t,u,w\n0,0.1,100\n0.01,high,100\n");
  WriteFile(dir / "back.csv", "t,u,w\n0,0.1,100\n0.02,0.1,100\n0.01,0.1,100\n");
  WriteFile(dir / "zero.csv", "t,u,w,rpm\n0,0.1,0,100\n0.01,0.1,0,100\n");
  for (const Case& c : cases) {
    std::vector<std::string> args = {"identify", "--log", (dir / c.file).string()};
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    const auto run = Cli(args);
    EXPECT_EQ(run.code, kExitBadInput) << c.file;
    EXPECT_EQ(test::CountLines(run.err), 1) << run.err;
    EXPECT_EQ(run.err.rfind(c.expected_start, 0), 0u) << run.err;
  }
}

TEST(IdentifyCli, UsageErrorsExitTwo) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"identify"}, {"identify", "--log", "x.csv", "--loss", "l1"},
        {"identify", "--log", "x.csv", "--bogus"}, {"identify", "--log", "x.csv", "--no-plots"},
        {"identify", "--log", "x.csv", "--format", "excel"}, {"identify", "--log", "x.csv", "--command", "a,,b"}}) {
    const auto run = Cli(args);
    EXPECT_EQ(run.code, kExitUsage) << args.back();
    EXPECT_EQ(test::CountLines(run.err), 1) << run.err;
    EXPECT_NE(run.err.find("identify"), std::string::npos) << run.err;
  }
}

// One glitch sample beyond the physical limits inside the window is refused with its line and column:
// no fit of it, no motor.yaml (it gave a 2 ms time constant, RMSE inf and a slope of -3.8e305).
TEST(IdentifyCli, AnAbsurdSampleIsRefusedWithItsLineAndColumnAndNothingIsWritten) {
  ScratchDir dir;
  const std::string csv = ReadFile(SyntheticCsv(dir, 4));
  struct Case {
    int column;
    std::string value, expected;
  };
  const int line = 600;  // inside the steps' window
  for (const Case& c : std::vector<Case>{
           {3, "1e308", ":600:3: column 'speed_rpm' (--speed): expected a rotor speed within +-954930 rpm (100000 rad/s), found 1e+308"},
           {3, "-2e6", ":600:3: column 'speed_rpm' (--speed): expected a rotor speed within +-954930 rpm (100000 rad/s), found -2e+06"},
           {2, "1e308", ":600:2: column 'pwm_us' (--command): expected a command whose throttle (throttle = (PWM us - 1000) / "
                        "1000) is within [-1, 2], found 1e+308 (throttle 1e+305)"}}) {
    const auto log = WriteFile(dir / "glitch.csv", WithCell(csv, line, c.column, c.value));
    std::vector<std::string> args = Mapping(log);
    args.insert(args.end(), {"--out", (dir / "id").string(), "--no-plots", "--force", "--start", "0.5", "--end", "4"});
    const auto run = Cli(args);
    EXPECT_EQ(run.code, kExitBadInput) << run.out;
    EXPECT_EQ(run.err, log.string() + c.expected + "\n");
    EXPECT_EQ(run.err.find("ParameterBlock"), std::string::npos) << run.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "id" / "motor.yaml")) << c.value;
  }
  // The limits are in the help.
  EXPECT_NE(Cli({"identify", "--help"}).out.find("beyond +-1e5 rad/s"), std::string::npos);
}

TEST(IdentifyCli, NonFiniteNumbersInOptionsAreUsageErrorsNamingTheOption) {
  ScratchDir dir;
  const std::vector<std::string> mapping = Mapping(SyntheticCsv(dir, 4));
  for (const char* option : {"--start", "--end", "--step-threshold", "--max-delay"}) {
    for (const char* value : {"nan", "inf", "-inf"}) {
      std::vector<std::string> args = mapping;
      args.insert(args.end(), {option, value});
      const auto run = Cli(args);
      EXPECT_EQ(run.code, kExitUsage) << option << " " << value;
      EXPECT_EQ(run.err, std::string("quadtune identify usage: ") + option + ": expected a finite number, found " + value +
                             " (see quadtune identify --help)\n");
    }
  }
}

TEST(IdentifyCli, OneColumnInTwoRolesIsAUsageError) {
  ScratchDir dir;
  const auto log = SyntheticCsv(dir, 4);
  struct Case {
    std::vector<std::string> columns;
    std::string expected;
  };
  for (const Case& c : std::vector<Case>{
           {{"--time", "time_ms", "--command", "pwm_us", "--speed", "time_ms"},
            "column 'time_ms': expected a column in one role only, found it as --time and as --speed"},
           {{"--time", "time_ms", "--command", "speed_rpm", "--speed", "speed_rpm"},
            "column 'speed_rpm': expected a column in one role only, found it as --command and as --speed"},
           {{"--time", "time_ms", "--command", "pwm_us,pwm_us", "--speed", "speed_rpm,unused"},
            "column 'pwm_us': expected a column in one role only, found it as --command (motor 0) and as --command (motor 1)"}}) {
    std::vector<std::string> args = {"identify", "--log", log.string()};
    args.insert(args.end(), c.columns.begin(), c.columns.end());
    const auto run = Cli(args);
    EXPECT_EQ(run.code, kExitUsage) << run.out;
    EXPECT_EQ(run.err, "quadtune identify usage: " + c.expected + " (see quadtune identify --help)\n");
  }
}

TEST(IdentifyCli, APoleCountThatIsNoEvenMagnetCountSaysWhatWasExpected) {
  ScratchDir dir;
  const auto log = SyntheticCsv(dir, 4);
  for (const char* poles : {"-14", "13", "1"}) {
    const auto run = Cli({"identify", "--log", log.string(), "--time", "time_ms", "--command", "pwm_us", "--speed",
                          "speed_rpm", "--speed-unit", "erpm", "--poles", poles});
    EXPECT_EQ(run.code, kExitUsage) << poles;
    EXPECT_EQ(run.err, std::string("quadtune identify usage: --poles: expected an even number of magnets >= 2 (e.g. "
                                   "14), found ") + poles + " (see quadtune identify --help)\n");
  }
}

}  // namespace
}  // namespace quadtune::app
