// Motor log reading: the traps of real thrust-stand exports (byte-order mark, non-ASCII headers,
// units in headers, empty cells, a trailing empty column, # comment lines, uneven sampling), column
// mapping with units, and every bad input as one clear InputError/UsageError line.
#include "io/motor_log.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "io/input_error.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/io/fed_fifo.hpp"

namespace quadtune::app {
namespace {

using test::ScratchDir;
using test::WriteFile;

// The first rows of a Tyto export in the shape of SO_V5 (BOM, µ and · in headers, empty cells,
// trailing empty column, CRLF, comment lines at the end).
std::string TytoExport(const std::string& electrical = "0", const std::string& optical = "755.0") {
  std::string csv = "\xEF\xBB\xBFTime (s),ESC signal,Torque (N\xC2\xB7m),Thrust (gf),Motor Electrical Speed (rad/s),"
                    "Motor Optical Speed (rad/s),Voltage (V),App message,\r\n";
  const double times[] = {10.0, 10.009, 10.017, 10.030, 10.038, 10.047};
  for (int i = 0; i < 6; ++i) {
    csv += std::to_string(times[i]) + "," + (i < 3 ? "341" : "702") + "," + (i % 2 ? "" : "0.01") + "," +
           (i % 2 ? "" : "72.8") + "," + electrical + "," + optical + ",25.1,,\r\n";
  }
  csv += "\r\n# a-> Type: exp_rise       Time-Constant: 0.008    Params: [1.2 8.4e-03 3.6e-01]\r\n"
         "# b-> Type: exp_decay      Time-Constant: 0.024\r\n";
  return csv;
}

std::string ErrorOf(const std::filesystem::path& path, const MotorLogRequest& request) {
  try {
    (void)ReadMotorLog(path, request);
  } catch (const InputError& e) {
    return std::string("input: ") + e.what();
  } catch (const UsageError& e) {
    return std::string("usage: ") + e.what();
  }
  return "no error";
}

MotorLogRequest Mapped(const std::string& time, const std::string& command, const std::string& speed) {
  MotorLogRequest r;
  r.format = "csv";
  r.time_column = time;
  r.command_columns = {command};
  r.speed_columns = {speed};
  return r;
}

TEST(MotorLog, AColumnNamedTwiceIsRefusedNamingBoth) {
  // Issue 13: "u" twice in the header took the first silently; which one is meant is the user's to say.
  ScratchDir dir;
  const auto path = WriteFile(dir / "twice.csv", "t,u,u,w\n0,0.1,0.2,100\n0.01,0.1,0.2,100\n");
  const std::string error = ErrorOf(path, Mapped("t", "u", "w"));
  EXPECT_NE(error.find("twice.csv:1:"), std::string::npos) << error;
  EXPECT_NE(error.find("expected the column once in the header"), std::string::npos) << error;
  EXPECT_NE(error.find("columns 2 and 3"), std::string::npos) << error;
  // A name written once beside a loose match of another (case, unit) is still found exactly.
  const auto once = WriteFile(dir / "once.csv", "t,u,U (us),w\n0,0.1,0.2,100\n0.01,0.1,0.2,100\n");
  EXPECT_EQ(ErrorOf(once, Mapped("t", "u", "w")).find("once in the header"), std::string::npos);
}

TEST(MotorLog, ReadsATytoExportWithAllItsTraps) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "tyto.csv", TytoExport());
  const MotorLog log = ReadMotorLog(path, {});
  EXPECT_EQ(log.format, "rcbenchmark");
  EXPECT_EQ(log.time_column, "Time (s)");
  ASSERT_EQ(log.speed_columns.size(), 1u);
  EXPECT_EQ(log.speed_columns[0], "Motor Optical Speed (rad/s)");  // the electrical one is all zero
  EXPECT_EQ(log.command_unit, "dshot");                              // no unit in the header: from the values
  EXPECT_EQ(log.time_unit, "s");
  EXPECT_EQ(log.speed_unit, "rad_s");
  EXPECT_EQ(log.rows, 6);
  ASSERT_EQ(log.channels.size(), 1u);
  const MotorChannel& c = log.channels[0];
  ASSERT_EQ(c.time_s.size(), 6u);
  EXPECT_DOUBLE_EQ(c.time_s[3], 10.030);
  EXPECT_DOUBLE_EQ(c.throttle[0], (341.0 - 48.0) / 1999.0);
  EXPECT_DOUBLE_EQ(c.speed_rad_s[5], 755.0);
  EXPECT_FALSE(log.notes.empty());  // the command unit guess is reported
}

TEST(MotorLog, PwmHeaderUnitAndRpmSpeed) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "pwm.csv",
                              "Time (s),ESC signal (\xC2\xB5s),Motor Optical Speed (RPM)\n0,1000,0\n0.01,1500,6000\n");
  const MotorLog log = ReadMotorLog(path, {});
  EXPECT_EQ(log.command_unit, "pwm_us");
  EXPECT_EQ(log.speed_unit, "rpm");
  EXPECT_DOUBLE_EQ(log.channels[0].throttle[1], 0.5);
  EXPECT_NEAR(log.channels[0].speed_rad_s[1], 6000.0 * 2.0 * std::numbers::pi / 60.0, 1e-9);
}

TEST(MotorLog, MappedColumnsWithUnitsAndSeveralMotors) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "bbox.csv",
                              "time_us,motor[0],motor[1],erpm[0],erpm[1]\n"
                              "1000,0,158,0,7000\n3000,48,2047,14000,7000\n5500,1047.5,158,14000,70000\n");
  MotorLogRequest r;
  r.format = "csv";
  r.time_column = "time_us";
  r.command_columns = {"motor[0]", "motor[1]"};
  r.speed_columns = {"erpm[0]", "erpm[1]"};
  r.command_unit = "dshot";
  r.speed_unit = "erpm";
  r.poles = 14;
  const MotorLog log = ReadMotorLog(path, r);
  EXPECT_EQ(log.time_unit, "us");  // from the header's _us
  ASSERT_EQ(log.channels.size(), 2u);
  const MotorChannel& m0 = log.channels[0];
  EXPECT_DOUBLE_EQ(m0.time_s[2], 5500e-6);
  EXPECT_FALSE(m0.driven[0]);  // DShot 0: disarmed
  EXPECT_TRUE(m0.driven[1]);
  EXPECT_DOUBLE_EQ(m0.throttle[1], 0.0);
  EXPECT_DOUBLE_EQ(m0.throttle[2], 0.5);
  EXPECT_DOUBLE_EQ(log.channels[1].throttle[1], 1.0);
  EXPECT_NEAR(m0.speed_rad_s[1], 14000.0 / 7.0 * 2.0 * std::numbers::pi / 60.0, 1e-9);  // 7 pole pairs
  // --motor keeps one of them; time unit override; a time window.
  r.motor = 1;
  r.time_unit = "ms";
  r.speed_unit = "rpm";
  r.start_s = 2.0;
  const MotorLog one = ReadMotorLog(path, r);
  ASSERT_EQ(one.channels.size(), 1u);
  EXPECT_EQ(one.channels[0].name, "erpm[1]");
  ASSERT_EQ(one.channels[0].time_s.size(), 2u);
  EXPECT_DOUBLE_EQ(one.channels[0].time_s[0], 3.0);
}

TEST(MotorLog, NormalisedCommandsAndEmptyCellsSkipped) {
  ScratchDir dir;
  const auto path =
      WriteFile(dir / "n.csv", "t,u,w\n0,0.1,100\n0.01,,100\n0.02,0.5,\n,0.5,300\n0.04,0.5,400\n# end\n");
  const MotorLog log = ReadMotorLog(path, Mapped("t", "u", "w"));
  EXPECT_EQ(log.command_unit, "normalized");
  ASSERT_EQ(log.channels[0].time_s.size(), 2u);  // rows with an empty needed cell are skipped
  EXPECT_DOUBLE_EQ(log.channels[0].time_s[1], 0.04);
  EXPECT_GE(log.notes.size(), 2u);
}

TEST(MotorLog, ColumnsMatchWithoutTheirUnit) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "tyto.csv", TytoExport());
  MotorLogRequest r;
  r.speed_columns = {"motor optical speed"};
  EXPECT_EQ(ReadMotorLog(path, r).speed_columns[0], "Motor Optical Speed (rad/s)");
}

// ---- bad input: each one line naming the file (and line/column where it matters) ----

TEST(MotorLogErrors, MissingColumnListsTheColumnsThatExist) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "a.csv", "time_s,motor[0],omega[0]\n0,100,5\n0.1,900,50\n");
  const std::string e = ErrorOf(path, Mapped("time_s", "motor[0]", "omegaUnfiltered[0]"));
  EXPECT_EQ(e.rfind("input: " + path.string() + ":1: --speed 'omegaUnfiltered[0]': expected a column of the header", 0), 0u) << e;
  EXPECT_NE(e.find("the columns are 'time_s', 'motor[0]', 'omega[0]'"), std::string::npos) << e;
  EXPECT_ONE_LINE(e);
}

TEST(MotorLogErrors, NonNumericCellNamesLineAndColumn) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "b.csv", "t,u,w\n0,0.1,100\n0.01,0.1,fast\n");
  const std::string e = ErrorOf(path, Mapped("t", "u", "w"));
  EXPECT_EQ(e, "input: " + path.string() + ":3:3: column 'w': expected a number, found 'fast'");
}

TEST(MotorLogErrors, TimeGoingBackwards) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "c.csv", "t,u,w\n0,0.1,100\n0.02,0.1,100\n# note\n0.01,0.1,100\n");
  const std::string e = ErrorOf(path, Mapped("t", "u", "w"));
  EXPECT_EQ(e, "input: " + path.string() + ":5:1: column 't': expected time that never goes back, found 0.01 after "
                                            "0.02 (line 3)");
}

TEST(MotorLogErrors, AllZeroSpeedSuggestsTheOtherColumn) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "d.csv", TytoExport());
  MotorLogRequest r;
  r.speed_columns = {"Motor Electrical Speed (rad/s)"};
  const std::string e = ErrorOf(path, r);
  EXPECT_EQ(e, "input: " + path.string() +
                   ":1: column 'Motor Electrical Speed (rad/s)' (--speed) is all zero: the classic wrong-column "
                   "mistake; did you mean 'Motor Optical Speed (rad/s)'?");
  // Both sensors zero: said so, no suggestion.
  const auto both = WriteFile(dir / "e.csv", TytoExport("0", "0"));
  const std::string e2 = ErrorOf(both, {});
  EXPECT_NE(e2.find("is all zero: the classic wrong-column mistake; no other speed-like column"), std::string::npos) << e2;
}

TEST(MotorLogErrors, NotAThrustStandExportWithoutMapping) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "f.csv", "a,b\n1,2\n");
  const std::string e = ErrorOf(path, {});
  EXPECT_NE(e.find("input: " + path.string() + ":1: expected an RCbenchmark/Tyto export, or --time, --command and "
                                               "--speed naming columns of any CSV, found no such export; the columns are 'a', 'b'"),
            std::string::npos)
      << e;
  MotorLogRequest r;
  r.format = "rcbenchmark";
  EXPECT_NE(ErrorOf(path, r).find("expected an RCbenchmark/Tyto export (columns 'Time (s)'"), std::string::npos);
}

TEST(MotorLogErrors, FilesThatAreNotThere) {
  ScratchDir dir;
  EXPECT_EQ(ErrorOf(dir / "none.csv", {}), "input: " + (dir / "none.csv").string() + ": expected an existing log file, found no such file");
  EXPECT_EQ(ErrorOf(dir.path(), {}), "input: " + dir.path().string() + ": expected a log file (CSV), found a folder");
  const auto empty = WriteFile(dir / "empty.csv", "# only a comment\n\n");
  EXPECT_EQ(ErrorOf(empty, {}), "input: " + empty.string() + ":1: expected a header line naming the columns, found an empty file");
  const auto binary = WriteFile(dir / "log.bfl", std::string("H Product:Blackbox\0\x01\x02", 22));
  EXPECT_NE(ErrorOf(binary, {}).find("binary data"), std::string::npos);
}

TEST(MotorLogErrors, RowsWiderThanTheHeader) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "g.csv", "t,u,w\n0,0.1,100,,\n0.01,0.1,100,7\n");
  EXPECT_EQ(ErrorOf(path, Mapped("t", "u", "w")),
            "input: " + path.string() + ":3: expected at most 3 cells as in the header, found 4 (cell 4 is '7')");
}

TEST(MotorLogErrors, CommandValuesOfNoKnownUnit) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "h.csv", "t,u,w\n0,-5,100\n0.01,5000,100\n");
  const std::string e = ErrorOf(path, Mapped("t", "u", "w"));
  EXPECT_NE(e.find(":1: --command 'u': expected values of PWM 800..2200 us, DShot 0..2047 or normalised 0..1 (or "
                   "pass --command-unit), found values from -5 to 5000"),
            std::string::npos)
      << e;
}

TEST(MotorLogErrors, TooFewSamples) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "i.csv", "t,u,w\n0,0.1,100\n");
  EXPECT_NE(ErrorOf(path, Mapped("t", "u", "w")).find("expected at least two samples with time, command and speed, found 1"),
            std::string::npos);
}

TEST(MotorLogErrors, BadOptionsAreUsageErrors) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "j.csv", "t,u,w\n0,0.1,100\n0.01,0.5,100\n");
  MotorLogRequest r = Mapped("t", "u", "w");
  r.speed_unit = "erpm";
  EXPECT_EQ(ErrorOf(path, r), "usage: --speed-unit erpm: expected --poles N (the motor's magnet count, Betaflight motor_poles, e.g. 14), found none");
  r = Mapped("t", "u", "w");
  r.speed_unit = "furlongs";
  EXPECT_EQ(ErrorOf(path, r), "usage: --speed-unit: expected rpm|rad_s|erpm|erpm100, found 'furlongs'");
  r = Mapped("t", "u", "w");
  r.command_columns = {"u", "u"};
  EXPECT_NE(ErrorOf(path, r).find("usage: --command and --speed: expected one speed column per command column"),
            std::string::npos);
  r = Mapped("t", "u", "w");
  r.motor = 3;
  EXPECT_EQ(ErrorOf(path, r), "usage: --motor: expected an index 0..0 into the command/speed columns, found 3");
  r = {};
  r.format = "csv";
  EXPECT_NE(ErrorOf(path, r).find("usage: --format csv: expected --time, --command and --speed"), std::string::npos);
}

TEST(MotorLogErrors, AStreamOfZerosIsRefusedAtItsFirstBlock) {
  // identify --log /dev/zero read the stream whole (past 1 GB) before std::bad_alloc.
  ScratchDir dir;
  const std::filesystem::path zeros = dir / "zeros";
  {
    const quadtune::test::FedFifo fifo(zeros, '\0', std::size_t{64} << 20);
    EXPECT_EQ(ErrorOf(zeros, {}), "input: " + zeros.string() +
                                      ": expected a text CSV file, found binary data (a raw blackbox .BFL? decode it "
                                      "to CSV first)");
  }
}

TEST(MotorLogErrors, ALogLongerThanTheLimitIsRefusedNamingIt) {
  ScratchDir dir;
  MotorLogRequest request = Mapped("t", "u", "w");
  request.max_log_bytes = std::size_t{1} << 20;
  const std::filesystem::path endless = dir / "one_line";
  {
    const quadtune::test::FedFifo fifo(endless, 'a', std::size_t{8} << 20);  // one line of 8 MiB, no newline
    EXPECT_EQ(ErrorOf(endless, request), "input: " + endless.string() +
                                             ": expected a motor log CSV of at most 1 MiB (cut it to the steps to "
                                             "fit), found more than that");
  }
  const auto one_line = WriteFile(dir / "one_line.csv", std::string(100000, 'a'));
  EXPECT_EQ(ErrorOf(one_line, request), "input: " + one_line.string() +
                                            ":1: expected a header line naming the columns, at most 64 KiB, found a "
                                            "line of 97.66 KiB ('" + std::string(40, 'a') + "…')");
  const auto file = WriteFile(dir / "big.csv", "t,u,w\n" + std::string((std::size_t{1} << 20) + 1, '0'));
  EXPECT_NE(ErrorOf(file, request).find("at most 1 MiB"), std::string::npos);
  request.max_log_bytes = std::size_t{2} << 20;
  EXPECT_EQ(ErrorOf(file, request).find("at most"), std::string::npos);  // a limit is no limit below it
  EXPECT_EQ(kMaxMotorLogBytes, std::size_t{512} << 20);
}

TEST(MotorLog, QuotedCellsAsBefore) {
  // The cells are split when read (memory near the file's size): quotes, "" and commas inside quotes,
  // spaces around cells, a quote inside an unquoted cell, and cells missing at the end of a row.
  ScratchDir dir;
  const auto path = WriteFile(dir / "q.csv", "\"t\",\"a, \"\"u\"\"\", w \n"
                                              "0, \" 0.5 \" ,100\n"
                                              "0.01,\"0.5\",\"200\"\n"
                                              "0.02,0.5\n"
                                              "0.03,0.5,300,\n");
  const MotorLog log = ReadMotorLog(path, Mapped("t", "a, \"u\"", "w"));
  ASSERT_EQ(log.channels.size(), 1u);
  EXPECT_EQ(log.rows, 4);
  // Text after a closing quote, or a quote left open, is broken quoting: refused at its line, not guessed.
  const auto after = WriteFile(dir / "a.csv", "t,u,w\n0,0.5,\"2\"00\n");
  EXPECT_EQ(ErrorOf(after, Mapped("t", "u", "w")),
            "input: " + after.string() + ":2: expected cells with balanced quotes (\"a, b\" is one cell, \"\" a quote), "
            "found '0,0.5,\"2\"00'");
  const auto open = WriteFile(dir / "o.csv", "\"t,u,w\n0,0.5,1\n");
  EXPECT_NE(ErrorOf(open, Mapped("t", "u", "w")).find(":1: expected a header with balanced quotes"), std::string::npos);
  EXPECT_EQ(log.command_columns, std::vector<std::string>{"a, \"u\""});
  const auto bad = WriteFile(dir / "r.csv", "t,u,w\n0,0.5,1\"0\n0.01,0.5,100\n");
  EXPECT_EQ(ErrorOf(bad, Mapped("t", "u", "w")),
            "input: " + bad.string() + ":2:3: column 'w': expected a number, found '1\"0'");
}

TEST(MotorLog, MappingTexts) {
  bool driven = true;
  EXPECT_DOUBLE_EQ(ThrottleFromCommand(1250.0, "pwm_us", &driven), 0.25);
  EXPECT_TRUE(driven);
  EXPECT_DOUBLE_EQ(ThrottleFromCommand(2047.0, "dshot", &driven), 1.0);
  EXPECT_DOUBLE_EQ(ThrottleFromCommand(20.0, "dshot", &driven), 0.0);
  EXPECT_FALSE(driven);  // a DShot special command
  EXPECT_DOUBLE_EQ(CommandUnitsPerThrottle("dshot"), 1999.0);
  EXPECT_EQ(ThrottleMappingText("dshot"), "throttle = (DShot - 48) / 1999; DShot 0 = disarmed");
}

}  // namespace
}  // namespace quadtune::app
