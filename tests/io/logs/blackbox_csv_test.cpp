// io/logs/blackbox_csv: the INDIflight extracts in shared/data read with the figures their PROVENANCE.md
// gives (rows, 1.983 ms uniform sampling, time_s from 0, the motor 0 step at 1.4397 s); blackbox_decode
// CSV text with Betaflight's real field names (", " separators, "%3d" padding, `(flags)` text) gives
// units, eRPM/100 speeds and the DShot/PWM choice; every malformed input is one line naming FILE:LINE.
#include "io/logs/blackbox_csv.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <streambuf>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "tests/test_data.hpp"

namespace quadtune::logs {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string FirstLine(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::getline(in, line);
  return line;
}

LogSummary SummaryOf(const std::string& text, const std::string& name = "f.csv") {
  std::istringstream in(text);
  return ReadBlackboxCsvSummary(in, name);
}

Topic TopicOf(const std::string& text, const std::string& name = "f.csv") {
  std::istringstream in(text);
  return ReadBlackboxCsvTopic(in, name);
}

/// The what() of the LogFormatError that reading `text` (summary and topic alike) throws.
std::string ErrorOf(const std::string& text) {
  std::string summary_error, topic_error;
  try {
    SummaryOf(text);
  } catch (const LogFormatError& e) {
    summary_error = e.what();
  }
  try {
    TopicOf(text);
  } catch (const LogFormatError& e) {
    topic_error = e.what();
  }
  EXPECT_EQ(summary_error, topic_error);
  EXPECT_EQ(summary_error.find('\n'), std::string::npos) << summary_error;
  return summary_error;
}

std::size_t FieldIndex(const TopicInfo& info, const std::string& field) {
  return static_cast<std::size_t>(std::find(info.fields.begin(), info.fields.end(), field) - info.fields.begin());
}

std::string UnitOf(const TopicInfo& info, const std::string& field) {
  const std::size_t i = FieldIndex(info, field);
  return i < info.units.size() ? info.units[i] : "<no such field>";
}

bool AnyNoteContains(const BlackboxMotorColumns& found, const std::string& text) {
  return std::any_of(found.notes.begin(), found.notes.end(),
                     [&](const std::string& note) { return note.find(text) != std::string::npos; });
}

// A Betaflight 4.x main frame as blackbox_decode prints it (writeMainCSVHeader: ", " between names,
// `time (us)`, `vbatLatest (V)`, `amperageLatest (A)`, raw gyro, energyCumulative, then the slow frame).
const char* const kDecodeHeader =
    "loopIteration, time (us), axisP[0], axisP[1], axisP[2], axisI[0], axisI[1], axisI[2], axisD[0], axisD[1], "
    "axisF[0], axisF[1], axisF[2], rcCommand[0], rcCommand[1], rcCommand[2], rcCommand[3], setpoint[0], "
    "setpoint[1], setpoint[2], setpoint[3], vbatLatest (V), amperageLatest (A), rssi, gyroADC[0], gyroADC[1], "
    "gyroADC[2], accSmooth[0], accSmooth[1], accSmooth[2], debug[0], debug[1], debug[2], debug[3], motor[0], "
    "motor[1], motor[2], motor[3], eRPM[0], eRPM[1], eRPM[2], eRPM[3], energyCumulative (mAh), "
    "flightModeFlags (flags), stateFlags (flags), failsafePhase (flags), rxSignalReceived, rxFlightChannelsValid\n";

/// One blackbox_decode row (fields as "%3d", ", " separators) with the given motor and eRPM values.
std::string DecodeRow(int iteration, long time_us, int motor, int erpm) {
  std::ostringstream row;
  row << "  " << iteration << ", " << time_us << ",  12, -4,   3,  -8,  10,   0,  -21,  15,   0,   0,   0,"
      << "  0,   0,   0, 1300,   0,   0,   0, 350, 16.3, 12.45, 1023,  -2,   5, -1,  23, -110, 2048,"
      << "  0,   0,   0,   0, " << motor << ", " << motor + 3 << ", " << motor - 2 << ", " << motor + 1 << ", "
      << erpm << ", " << erpm + 10 << ", " << erpm - 5 << ", " << erpm + 2 << ",  57, ANGLE_MODE, "
      << "GPS_FIX_HOME|SMALL_ANGLE, IDLE, 1, 1\n";
  return row.str();
}

/// A blackbox_decode CSV whose motor values run from motor_low to motor_high.
std::string DecodeCsv(int motor_low, int motor_high, const std::string& preamble = "") {
  std::string csv = preamble + kDecodeHeader;
  const int rows = 20;
  for (int i = 0; i < rows; ++i) {
    const int motor = motor_low + (motor_high - motor_low) * i / (rows - 1);
    csv += DecodeRow(4 * i, 1000000L + 500L * i, i % 2 == 0 ? motor : motor, 300 + i);
  }
  // motor[2] is motor - 2 and motor[1] motor + 3: keep the extremes the caller asked for.
  return csv;
}

// --------------------------------------------------------------------------------- the shared extracts

TEST(BlackboxCsv, RecognisesTheSharedExtractsAndNotTheThrustStandCsv) {
  const auto motors = test::SharedPath("data/motor-logs/LOG00258_motors_extract.csv");
  const auto flight = test::SharedPath("data/flight-logs/LOG00258_flight.csv");
  const auto stand = test::SharedPath("data/motor-logs/SO_V5_TimeConstant_Test_2023-12-16_130840.csv");
  QUADTUNE_REQUIRE_SHARED_FILE(motors);
  QUADTUNE_REQUIRE_SHARED_FILE(flight);
  QUADTUNE_REQUIRE_SHARED_FILE(stand);
  EXPECT_TRUE(LooksLikeBlackboxCsv(FirstLine(motors)));
  EXPECT_TRUE(LooksLikeBlackboxCsv(FirstLine(flight)));
  EXPECT_FALSE(LooksLikeBlackboxCsv(FirstLine(stand)));  // Time (s), ESC signal: a thrust stand, not blackbox
}

TEST(BlackboxCsv, SummaryOfMotorsExtractHasProvenanceRowsSpanAndUniformSampling) {
  const auto path = test::SharedPath("data/motor-logs/LOG00258_motors_extract.csv");
  QUADTUNE_REQUIRE_SHARED_FILE(path);
  std::ifstream in(path, std::ios::binary);
  const LogSummary summary = ReadBlackboxCsvSummary(in, path.string());
  EXPECT_EQ(summary.format, "blackbox-csv");
  ASSERT_EQ(summary.topics.size(), 1u);
  const TopicInfo& topic = summary.topics[0];
  EXPECT_EQ(topic.name, "blackbox");
  EXPECT_EQ(topic.rows, 4280);
  EXPECT_EQ(topic.fields.size(), 15u);
  EXPECT_EQ(topic.fields.front(), "time_s");
  EXPECT_EQ(topic.fields.back(), "loopIteration");
  EXPECT_EQ(summary.info.at("time_column"), "time_us");  // the flight controller's clock
  EXPECT_DOUBLE_EQ(topic.first_time_s, 236.715787);
  EXPECT_NEAR(topic.last_time_s - topic.first_time_s, 8.485156, 1e-9);
  EXPECT_EQ(summary.info.at("sample_interval_median_s"), "0.001983");
  EXPECT_TRUE(summary.dropouts.empty());  // "no gaps"
  EXPECT_EQ(summary.info.at("motor_command_unit"), "dshot");
  EXPECT_EQ(UnitOf(topic, "motor[0]"), "dshot");
  EXPECT_EQ(UnitOf(topic, "time_us"), "us");
  EXPECT_EQ(UnitOf(topic, "time_s"), "s");
  EXPECT_FALSE(summary.truncated_at_byte);
  EXPECT_TRUE(summary.warnings.empty()) << summary.warnings.front();
}

TEST(BlackboxCsv, TopicOfMotorsExtractStartsAtZeroAndHasTheMotor0StepAt1_4397s) {
  const auto path = test::SharedPath("data/motor-logs/LOG00258_motors_extract.csv");
  QUADTUNE_REQUIRE_SHARED_FILE(path);
  std::ifstream in(path, std::ios::binary);
  const Topic topic = ReadBlackboxCsvTopic(in, path.string());
  ASSERT_EQ(topic.time_s.size(), 4280u);
  const std::vector<double>& time_from_first = *topic.Column("time_s");
  EXPECT_EQ(time_from_first.front(), 0.0);
  for (std::size_t i = 0; i < topic.time_s.size(); ++i) {
    ASSERT_NEAR(topic.time_s[i] - topic.time_s[0], time_from_first[i], 1e-6) << "row " << i;
  }
  // PROVENANCE: motor 0 steps 158 -> 819 at 1.4397 s.
  const std::vector<double>& motor0 = *topic.Column("motor[0]");
  std::size_t step = 1;
  while (step < motor0.size() && !(motor0[step - 1] == 158.0 && motor0[step] == 819.0)) ++step;
  ASSERT_LT(step, motor0.size());
  EXPECT_NEAR(time_from_first[step], 1.4397, 0.001);
  EXPECT_NEAR(topic.time_s[step] - topic.time_s[0], 1.4397, 0.001);
  EXPECT_EQ((*topic.Column("loopIteration"))[1], 4.0);  // blackbox every 4th PID loop
}

TEST(BlackboxCsv, FindsDshotCommandsAndUnfilteredSpeedsInMotorsExtract) {
  const auto path = test::SharedPath("data/motor-logs/LOG00258_motors_extract.csv");
  QUADTUNE_REQUIRE_SHARED_FILE(path);
  std::ifstream in(path, std::ios::binary);
  const Topic topic = ReadBlackboxCsvTopic(in, path.string());
  const BlackboxMotorColumns found = FindBlackboxMotorColumns(topic.info, &topic);
  EXPECT_EQ(found.command, (std::vector<std::string>{"motor[0]", "motor[1]", "motor[2]", "motor[3]"}));
  EXPECT_EQ(found.speed, (std::vector<std::string>{"omegaUnfiltered[0]", "omegaUnfiltered[1]",
                                                   "omegaUnfiltered[2]", "omegaUnfiltered[3]"}));
  EXPECT_EQ(found.speed_unit, "rad_s");
  EXPECT_EQ(found.command_unit, "dshot");
  EXPECT_TRUE(AnyNoteContains(found, "unfiltered"));
  EXPECT_TRUE(AnyNoteContains(found, "also in the log, not used: omega[i]"));
}

TEST(BlackboxCsv, ReadsBothFlightExtractsWithTheirUnitsAndMotorColumns) {
  struct Expected {
    const char* file;
    std::int64_t rows;
    double span_s;
  };
  for (const Expected& expected : {Expected{"data/flight-logs/LOG00258_flight.csv", 4280, 8.485156},
                                   Expected{"data/flight-logs/LOG00262_flight.csv", 4589, 9.097622}}) {
    SCOPED_TRACE(expected.file);
    const auto path = test::SharedPath(expected.file);
    QUADTUNE_REQUIRE_SHARED_FILE(path);
    std::ifstream in(path, std::ios::binary);
    const Topic topic = ReadBlackboxCsvTopic(in, path.string());
    EXPECT_EQ(topic.info.rows, expected.rows);
    EXPECT_EQ(topic.info.fields.size(), 20u);
    EXPECT_NEAR(topic.info.last_time_s - topic.info.first_time_s, expected.span_s, 1e-9);
    EXPECT_EQ((*topic.Column("time_s")).front(), 0.0);
    EXPECT_EQ(UnitOf(topic.info, "gyro_x_rad_s"), "rad/s");
    EXPECT_EQ(UnitOf(topic.info, "acc_z_m_s2"), "m/s^2");
    EXPECT_EQ(UnitOf(topic.info, "motor3_dshot"), "dshot");
    EXPECT_EQ(UnitOf(topic.info, "qw"), "");
    const BlackboxMotorColumns found = FindBlackboxMotorColumns(topic.info, nullptr);
    EXPECT_EQ(found.command,
              (std::vector<std::string>{"motor0_dshot", "motor1_dshot", "motor2_dshot", "motor3_dshot"}));
    EXPECT_EQ(found.speed,
              (std::vector<std::string>{"omega0_rad_s", "omega1_rad_s", "omega2_rad_s", "omega3_rad_s"}));
    EXPECT_EQ(found.speed_unit, "rad_s");
    EXPECT_EQ(found.command_unit, "dshot");  // from the names, no values needed
  }
}

TEST(BlackboxCsv, FlightExtractSummaryHasUniform1_983msSamplingFromZero) {
  const auto path = test::SharedPath("data/flight-logs/LOG00262_flight.csv");
  QUADTUNE_REQUIRE_SHARED_FILE(path);
  std::ifstream in(path, std::ios::binary);
  const LogSummary summary = ReadBlackboxCsvSummary(in, path.string());
  EXPECT_EQ(summary.info.at("sample_interval_median_s"), "0.001983");
  EXPECT_NEAR(std::stod(summary.info.at("sample_rate_hz")), 504.3, 0.1);
  EXPECT_TRUE(summary.dropouts.empty());
  EXPECT_EQ(summary.info.at("motor_command_unit_reason"), "the motor column names end in _dshot");
  EXPECT_DOUBLE_EQ(summary.start_time_s, 297.302027);
}

// ------------------------------------------------------------------------- blackbox_decode-style text

TEST(BlackboxCsv, RecognisesBlackboxDecodeHeaderAndPreambles) {
  EXPECT_TRUE(LooksLikeBlackboxCsv(kDecodeHeader));
  EXPECT_TRUE(LooksLikeBlackboxCsv("\xEF\xBB\xBF\"loopIteration\",\"time\",\"motor[0]\"\r\n"));
  EXPECT_TRUE(LooksLikeBlackboxCsv("H Product:Blackbox flight data recorder by Nicholas Sherlock"));
  EXPECT_TRUE(LooksLikeBlackboxCsv("\"Product\",\"Blackbox flight data recorder by Nicholas Sherlock\""));
  EXPECT_TRUE(LooksLikeBlackboxCsv("time_s,time_us,motor[0],motor[1]"));
  EXPECT_FALSE(LooksLikeBlackboxCsv("time_s,gyro_x_rad_s"));          // no motors, no loopIteration
  EXPECT_FALSE(LooksLikeBlackboxCsv("timestamp,x,y,z"));               // a ULog-style CSV
  EXPECT_FALSE(LooksLikeBlackboxCsv("Time (s),ESC signal,Servo 1"));  // a thrust stand
  EXPECT_FALSE(LooksLikeBlackboxCsv(""));
}

TEST(BlackboxCsv, BlackboxDecodeCsvGivesUnitsFromTheHeaderAndFlagsAsNaN) {
  const std::string csv = DecodeCsv(160, 900);
  const Topic topic = TopicOf(csv);
  ASSERT_EQ(topic.info.rows, 20);
  EXPECT_EQ(topic.info.fields[1], "time");
  EXPECT_EQ(UnitOf(topic.info, "time"), "us");
  EXPECT_EQ(UnitOf(topic.info, "vbatLatest"), "V");
  EXPECT_EQ(UnitOf(topic.info, "amperageLatest"), "A");
  EXPECT_EQ(UnitOf(topic.info, "energyCumulative"), "mAh");
  EXPECT_EQ(UnitOf(topic.info, "gyroADC[0]"), "");  // blackbox_decode's default --unit-rotation raw
  EXPECT_EQ(UnitOf(topic.info, "eRPM[0]"), "eRPM/100");
  EXPECT_EQ(UnitOf(topic.info, "flightModeFlags"), "flags");
  EXPECT_DOUBLE_EQ(topic.time_s[0], 1.0);
  EXPECT_DOUBLE_EQ(topic.time_s[19], 1.0 + 19 * 500e-6);
  EXPECT_EQ((*topic.Column("axisP[1]"))[0], -4.0);
  EXPECT_DOUBLE_EQ((*topic.Column("vbatLatest"))[0], 16.3);
  EXPECT_TRUE(std::isnan((*topic.Column("flightModeFlags"))[0]));  // "ANGLE_MODE" is text
  EXPECT_EQ((*topic.Column("rxFlightChannelsValid"))[0], 1.0);
}

TEST(BlackboxCsv, ErpmFieldIsErpmOver100AndGivesRadPerSecondWithThePoleCount) {
  // A 14-pole motor at 30 000 eRPM (eRPM[n] = 300) turns at 30000 / 7 rpm.
  EXPECT_NEAR(BlackboxErpmFieldToRadPerSecond(300.0, 14), 30000.0 / 7.0 * 2.0 * kPi / 60.0, 1e-9);
  // INDIflight's 12-pole motors: 707 rad/s at idle is 6751 rpm, eRPM 40508, eRPM[n] 405.08.
  EXPECT_NEAR(BlackboxErpmFieldToRadPerSecond(405.08, 12), 707.0, 0.05);

  const Topic topic = TopicOf(DecodeCsv(160, 900));
  const BlackboxMotorColumns found = FindBlackboxMotorColumns(topic.info, &topic);
  EXPECT_EQ(found.speed, (std::vector<std::string>{"eRPM[0]", "eRPM[1]", "eRPM[2]", "eRPM[3]"}));
  EXPECT_EQ(found.speed_unit, "erpm_div100");
  EXPECT_TRUE(AnyNoteContains(found, "eRPM/100"));
  EXPECT_EQ((*topic.Column("eRPM[1]"))[0], 310.0);
}

TEST(BlackboxCsv, DshotChosenFromValuesBelowThePwmFloor) {
  const std::string csv = DecodeCsv(160, 1400);
  const LogSummary summary = SummaryOf(csv);
  EXPECT_EQ(summary.info.at("motor_command_unit"), "dshot");
  EXPECT_NE(summary.info.at("motor_command_unit_reason").find("below PWM"), std::string::npos);
  EXPECT_TRUE(summary.warnings.empty());
  EXPECT_EQ(UnitOf(summary.topics[0], "motor[0]"), "dshot");
  const Topic topic = TopicOf(csv);
  EXPECT_EQ(UnitOf(topic.info, "motor[3]"), "dshot");
  EXPECT_EQ(FindBlackboxMotorColumns(topic.info, &topic).command_unit, "dshot");
}

TEST(BlackboxCsv, DshotChosenFromValuesAbovePwmsCeiling) {
  const LogSummary summary = SummaryOf(DecodeCsv(1200, 2040));  // motor[1] reaches 2043
  EXPECT_EQ(summary.info.at("motor_command_unit"), "dshot");
  EXPECT_NE(summary.info.at("motor_command_unit_reason").find("above PWM"), std::string::npos);
}

TEST(BlackboxCsv, PwmChosenFromValuesInsideThePwmRangeWithAWarning) {
  const std::string csv = DecodeCsv(1100, 1900);
  const LogSummary summary = SummaryOf(csv);
  EXPECT_EQ(summary.info.at("motor_command_unit"), "pwm_us");
  ASSERT_EQ(summary.warnings.size(), 1u);
  EXPECT_NE(summary.warnings[0].find("pwm_us"), std::string::npos);
  EXPECT_EQ(UnitOf(summary.topics[0], "motor[0]"), "us");
  const Topic topic = TopicOf(csv);
  EXPECT_EQ(FindBlackboxMotorColumns(topic.info, &topic).command_unit, "pwm_us");
  // Without the reader's units and without values nothing tells.
  TopicInfo bare = topic.info;
  std::fill(bare.units.begin(), bare.units.end(), "");
  const BlackboxMotorColumns blind = FindBlackboxMotorColumns(bare, nullptr);
  EXPECT_EQ(blind.command_unit, "");
  EXPECT_TRUE(AnyNoteContains(blind, "unknown"));
  EXPECT_EQ(FindBlackboxMotorColumns(bare, &topic).command_unit, "pwm_us");
}

TEST(BlackboxCsv, MotorOutputHeaderLineOverridesTheValues) {
  // Values 1100..1900 alone would say PWM; the raw header's motorOutput says DShot.
  const std::string preamble =
      "H Product:Blackbox flight data recorder by Nicholas Sherlock\nH Data version:2\nH motorOutput:158,2047\n"
      "H motor_poles:12\n";
  const LogSummary summary = SummaryOf(DecodeCsv(1100, 1900, preamble));
  EXPECT_EQ(summary.info.at("motor_command_unit"), "dshot");
  EXPECT_EQ(summary.info.at("motor_command_unit_reason"), "header line motorOutput is 158,2047 (DShot's 48+idle..2047)");
  EXPECT_EQ(summary.info.at("motor_poles"), "12");
  EXPECT_EQ(summary.info.at("Data version"), "2");
  EXPECT_TRUE(summary.warnings.empty());
  const LogSummary pwm = SummaryOf(DecodeCsv(160, 900, "H motorOutput:1070,2000\n"));
  EXPECT_EQ(pwm.info.at("motor_command_unit"), "pwm_us");
  const LogSummary protocol = SummaryOf(DecodeCsv(1100, 1900, "H motor_pwm_protocol:DSHOT600\n"));
  EXPECT_EQ(protocol.info.at("motor_command_unit"), "dshot");
}

TEST(BlackboxCsv, ReadsBlackboxExplorerExportWithQuotedPreambleAndRawMicroseconds) {
  const std::string csv =
      "\"Product\",\"Blackbox flight data recorder by Nicholas Sherlock\"\n"
      "\"motorOutput\",\"48,2047\"\n"
      "\"loopIteration\",\"time\",\"motor[0]\",\"motor[1]\"\n"
      "0,5000000,48,52\n"
      "1,5000125,NaN,60\n";
  const LogSummary summary = SummaryOf(csv);
  EXPECT_EQ(summary.info.at("motorOutput"), "48,2047");
  EXPECT_EQ(summary.info.at("motor_command_unit"), "dshot");
  EXPECT_DOUBLE_EQ(summary.start_time_s, 5.0);
  EXPECT_EQ(summary.info.at("sample_interval_median_s"), "0.000125");
  const Topic topic = TopicOf(csv);
  EXPECT_TRUE(std::isnan((*topic.Column("motor[0]"))[1]));
  EXPECT_DOUBLE_EQ(topic.time_s[1], 5.000125);
}

TEST(BlackboxCsv, HandlesCrlfBomQuotedNamesTrailingEmptyColumnAndCommentLines) {
  const std::string csv =
      "\xEF\xBB\xBF# decoded by hand\r\n"
      "\"time (s)\",\"motor[0]\",\"a \"\"quoted\"\" name\",\r\n"
      "0.0,100,1.5,\r\n"
      "\r\n"
      "# a comment between rows\r\n"
      "0.002,,2.5,\r\n"
      "0.004,120,3.5e0,\r\n"
      "# m-> Type: exp_decay      Time-Constant: 0.030\r\n";
  const LogSummary summary = SummaryOf(csv);
  ASSERT_EQ(summary.topics.size(), 1u);
  EXPECT_EQ(summary.topics[0].fields, (std::vector<std::string>{"time", "motor[0]", "a \"quoted\" name"}));
  EXPECT_EQ(summary.topics[0].rows, 3);
  EXPECT_EQ(summary.info.at("comment_lines_skipped"), "3");
  const Topic topic = TopicOf(csv);
  EXPECT_DOUBLE_EQ(topic.time_s[2], 0.004);
  EXPECT_TRUE(std::isnan((*topic.Column("motor[0]"))[1]));  // an empty cell
  EXPECT_EQ((*topic.Column("a \"quoted\" name"))[2], 3.5);
}

TEST(BlackboxCsv, AnIntervalOverFiveMediansIsADropout) {
  std::string csv = "loopIteration, time (us), motor[0]\n";
  long time_us = 5000000;
  for (int i = 0; i < 40; ++i) {
    csv += std::to_string(i) + ", " + std::to_string(time_us) + ", 200\n";
    time_us += i == 19 ? 60000 : 2000;  // 60 ms hole after row 19
  }
  const LogSummary summary = SummaryOf(csv);
  EXPECT_EQ(summary.info.at("sample_interval_median_s"), "0.002");
  EXPECT_EQ(summary.info.at("sample_rate_hz"), "500");
  ASSERT_EQ(summary.dropouts.size(), 1u);
  EXPECT_DOUBLE_EQ(summary.dropouts[0].time_s, 5.038);
  EXPECT_DOUBLE_EQ(summary.dropouts[0].duration_s, 0.06);
  EXPECT_DOUBLE_EQ(summary.end_time_s, 5.0 + (38 * 2000 + 60000) / 1e6);
}

TEST(BlackboxCsv, FileCutInsideItsLastRowReadsTheRowsBefore) {
  const std::string csv = "time_us,motor[0],motor[1]\n1000,100,101\n2000,102,103\n3000,1";
  const LogSummary summary = SummaryOf(csv);
  EXPECT_EQ(summary.topics[0].rows, 2);
  ASSERT_TRUE(summary.truncated_at_byte);
  EXPECT_EQ(*summary.truncated_at_byte, csv.find("3000"));
  ASSERT_EQ(summary.warnings.size(), 1u);
  EXPECT_NE(summary.warnings[0].find("stops inside its last row"), std::string::npos);
  EXPECT_EQ(TopicOf(csv).time_s.size(), 2u);
  // A complete last row without a line end is a row.
  EXPECT_EQ(SummaryOf("time_us,motor[0]\n1000,100\n2000,102").topics[0].rows, 2);
}

TEST(BlackboxCsv, ReadsRowsAcrossBlockBoundaries) {
  // ~3.4 MB: lines straddle the reader's 1 MiB blocks.
  std::string csv = "loopIteration,time (us),motor[0],gyroADC[0]\n";
  const int rows = 150000;
  for (int i = 0; i < rows; ++i) {
    csv += std::to_string(i) + "," + std::to_string(1000000 + 125 * i) + "," + std::to_string(48 + i % 2000) +
           "," + std::to_string(i % 7) + ".25\n";
  }
  const Topic topic = TopicOf(csv);
  ASSERT_EQ(topic.time_s.size(), static_cast<std::size_t>(rows));
  for (int i = 0; i < rows; i += 997) {
    ASSERT_EQ((*topic.Column("loopIteration"))[i], i);
    ASSERT_EQ((*topic.Column("motor[0]"))[i], 48 + i % 2000);
    ASSERT_EQ((*topic.Column("gyroADC[0]"))[i], i % 7 + 0.25);
  }
  EXPECT_DOUBLE_EQ(topic.time_s.back(), (1000000 + 125.0 * (rows - 1)) / 1e6);
}

/// A stream that cannot seek (like stdin from a pipe) and hands out a few bytes at a time.
class TrickleBuffer : public std::streambuf {
 public:
  explicit TrickleBuffer(std::string text) : text_(std::move(text)) {}

 protected:
  int_type underflow() override {
    if (position_ >= text_.size()) return traits_type::eof();
    const std::size_t n = std::min<std::size_t>(7, text_.size() - position_);
    char* begin = text_.data() + position_;
    setg(begin, begin, begin + n);
    position_ += n;
    return traits_type::to_int_type(*begin);
  }

 private:
  std::string text_;
  std::size_t position_ = 0;
};

TEST(BlackboxCsv, ReadsAStreamThatCannotSeekLikeAFile) {
  std::string csv = std::string(kDecodeHeader);
  for (int i = 0; i < 3000; ++i) csv += DecodeRow(4 * i, 1000000L + 500L * i, 160 + i % 700, 300 + i % 50);
  TrickleBuffer buffer(csv);
  std::istream pipe(&buffer);
  const Topic piped = ReadBlackboxCsvTopic(pipe, "-");
  const Topic seekable = TopicOf(csv);
  ASSERT_EQ(piped.time_s.size(), 3000u);
  EXPECT_EQ(piped.time_s, seekable.time_s);
  EXPECT_EQ(*piped.Column("motor[2]"), *seekable.Column("motor[2]"));
  EXPECT_EQ(*piped.Column("eRPM[3]"), *seekable.Column("eRPM[3]"));
}

TEST(BlackboxCsv, ParsesEveryNumberCellToTheCorrectlyRoundedDouble) {
  // The reader's own digit loop (plain decimals up to 15 digits) and std::from_chars (the rest) against strtod.
  const std::vector<std::string> cells = {
      "0.1",   "0.00523599", "-1.48441", "9.39006",  "-0.000861326", "123456789012345", "1234567890123456789",
      "1e-3",  "+5",         "-0",       ".5",       "5.",           "0.30000000000000004", "2.2250738585072014e-308",
      "1983",  "-2048",      "1.7976931348623157e308", "4.9e-324", "999999999999999.9", "0.000000000000000001"};
  std::string csv = "time_us,value\n";
  for (std::size_t i = 0; i < cells.size(); ++i) csv += std::to_string(i) + ", " + cells[i] + " \n";
  const Topic topic = TopicOf(csv);
  const std::vector<double>& values = *topic.Column("value");
  ASSERT_EQ(values.size(), cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const double expected = std::strtod(cells[i].c_str(), nullptr);
    EXPECT_EQ(std::memcmp(&values[i], &expected, sizeof expected), 0) << cells[i] << " read as " << values[i];
  }
}

/// A stream that cannot seek but holds all its bytes at hand (in_avail() is the rest of them), as the
/// benchmark's buffer over a string does.
class InMemoryBuffer : public std::streambuf {
 public:
  explicit InMemoryBuffer(std::string& text) { setg(text.data(), text.data(), text.data() + text.size()); }
};

/// A random number cell in one of the forms a CSV of flight data holds (and some it rarely does): plain
/// integers and decimals of 1 to 19 digits with signs and leading zeros, %g and %.17g prints, exponents,
/// ".5" and "5.", blanks around them. Its value is what strtod reads from the text without the blanks.
std::string RandomNumberCell(std::mt19937_64& rng) {
  const auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<unsigned>(n)); };
  const auto digits = [&](int n) {
    std::string text;
    for (int i = 0; i < n; ++i) text += static_cast<char>('0' + pick(10));
    return text;
  };
  std::string cell;
  const int sign = pick(6);
  if (sign == 0) cell += '-';
  if (sign == 1) cell += '+';
  char buffer[64];
  const double magnitude = std::ldexp(static_cast<double>(rng() >> 11), -pick(80));
  switch (pick(9)) {
    case 0: cell += digits(1 + pick(19)); break;                                      // integers
    case 1: cell += digits(pick(9)) + "." + digits(1 + pick(19)); break;              // decimals
    case 2: cell += digits(1 + pick(3)) + "." + digits(1 + pick(8)); break;           // short ones
    case 3: cell += pick(2) == 0 ? "." + digits(1 + pick(6)) : digits(1 + pick(6)) + "."; break;
    case 4: std::snprintf(buffer, sizeof buffer, "%g", magnitude); cell += buffer; break;
    case 5: std::snprintf(buffer, sizeof buffer, "%.17g", magnitude); cell += buffer; break;
    case 6: std::snprintf(buffer, sizeof buffer, "%.9g", magnitude); cell += buffer; break;
    case 7:  // exponents
      cell += digits(1 + pick(4)) + "." + digits(pick(4)) + (pick(2) == 0 ? "e-" : "E+") + digits(1 + pick(2));
      break;
    default: cell += std::to_string(pick(2048)); break;                              // blackbox_decode's
  }
  const char* const blanks[] = {"", "", "", " ", "  ", "\t"};
  return blanks[pick(6)] + cell + blanks[pick(6)];
}

TEST(BlackboxCsv, EveryPathReadsRandomNumbersToTheCorrectlyRoundedDouble) {
  // Rows of one plain decimal per field take the two-halves path; a row with a quoted cell, one with a
  // cell after the fields' under an empty last header column, CRLF lines and long or odd numbers take
  // the others. Every value must be strtod's, bit for bit, in the topic read from a string stream and
  // from one that cannot seek.
  std::mt19937_64 rng(20240611);
  const int columns = 23;
  std::string csv = "time_us";
  for (int c = 1; c <= columns; ++c) csv += ",c" + std::to_string(c);
  csv += ",\n";
  std::vector<std::vector<std::string>> cells;
  for (int row = 0; row < 3000; ++row) {
    std::vector<std::string> texts = {std::to_string(1000 + row)};
    for (int c = 1; c <= columns; ++c) texts.push_back(RandomNumberCell(rng));
    std::string line;
    for (std::size_t c = 0; c < texts.size(); ++c) {
      if (c > 0) line += ',';
      if (row % 97 == 5 && c == 7) {  // quoted (blanks outside the quotes: inside they are the cell's)
        std::string& text = texts[c];
        text.erase(std::remove_if(text.begin(), text.end(), [](char ch) { return ch == ' ' || ch == '\t'; }),
                   text.end());
        line += " \"" + text + "\" ";
      } else {
        line += texts[c];
      }
    }
    if (row % 13 == 0) line += ',';  // the empty cell under the empty last header column, or none
    line += row % 7 == 3 ? "\r\n" : "\n";
    csv += line;
    cells.push_back(std::move(texts));
  }
  InMemoryBuffer buffer(csv);
  std::istream unseekable(&buffer);
  const Topic from_unseekable = ReadBlackboxCsvTopic(unseekable, "f.csv");
  const Topic topic = TopicOf(csv);
  ASSERT_EQ(topic.time_s.size(), cells.size());
  ASSERT_EQ(from_unseekable.time_s, topic.time_s);
  for (int c = 1; c <= columns; ++c) {
    const std::vector<double>& values = *topic.Column("c" + std::to_string(c));
    const std::vector<double>& unseekable_values = *from_unseekable.Column("c" + std::to_string(c));
    ASSERT_EQ(values.size(), cells.size());
    for (std::size_t row = 0; row < cells.size(); ++row) {
      std::string text = cells[row][static_cast<std::size_t>(c)];
      const double expected = std::strtod(text.c_str(), nullptr);
      ASSERT_EQ(std::memcmp(&values[row], &expected, sizeof expected), 0)
          << "row " << row << " column " << c << ": \"" << text << "\" read as " << values[row];
      ASSERT_EQ(std::memcmp(&unseekable_values[row], &expected, sizeof expected), 0) << text;
    }
  }
  EXPECT_EQ(SummaryOf(csv).topics[0].rows, static_cast<std::int64_t>(cells.size()));
}

TEST(BlackboxCsv, WideRowsOffThePlainPathGiveTheSameErrorsAndValues) {
  std::string header = "time_us";
  for (int c = 1; c <= 15; ++c) header += ",c" + std::to_string(c);
  header += "\n";
  std::string good = "1000";
  for (int c = 1; c <= 15; ++c) good += "," + std::to_string(c) + ".5";
  good += "\n";
  const auto row_with = [&](int column, const std::string& text) {
    std::string row = "2000";
    for (int c = 1; c <= 15; ++c) row += "," + (c == column ? text : std::to_string(c) + ".5");
    return row + "\n";
  };
  // A bad cell in the first half, in the second, the last; a row a cell short, one a cell long.
  EXPECT_EQ(ErrorOf(header + good + row_with(2, "1.2.3")),
            "f.csv:3: expected a number in column \"c2\", found \"1.2.3\"");
  EXPECT_EQ(ErrorOf(header + good + row_with(12, "0x10")),
            "f.csv:3: expected a number in column \"c12\", found \"0x10\"");
  EXPECT_EQ(ErrorOf(header + good + row_with(15, "7 7")),
            "f.csv:3: expected a number in column \"c15\", found \"7 7\"");
  EXPECT_EQ(ErrorOf(header + good + "2000,1,2,3,4,5,6,7,8,9,10,11,12,13,14\n"),
            "f.csv:3: expected 16 cells (as in the header on line 1), found 15 cells");
  EXPECT_EQ(ErrorOf(header + good + "2000,1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16\n"),
            "f.csv:3: expected at most 16 cells (as in the header on line 1), found 17 cells");
  EXPECT_EQ(ErrorOf(header + good + row_with(9, "\"9,5\"")),
            "f.csv:3: expected a number in column \"c9\", found \"9,5\"");
  // Empty cells, blanks and tabs around numbers, a long number and an exponent on the same row.
  const Topic topic = TopicOf(header + good + "2000, 1 ,\t2\t,,-0,+5,.25,5.,1e2,12345678901234567,"
                                               "0.000000000000000001, 11 , 12,13,14,\n");
  ASSERT_EQ(topic.time_s.size(), 2u);
  EXPECT_EQ((*topic.Column("c1"))[1], 1.0);
  EXPECT_EQ((*topic.Column("c2"))[1], 2.0);
  EXPECT_TRUE(std::isnan((*topic.Column("c3"))[1]));
  EXPECT_TRUE(std::signbit((*topic.Column("c4"))[1]));
  EXPECT_EQ((*topic.Column("c5"))[1], 5.0);
  EXPECT_EQ((*topic.Column("c6"))[1], 0.25);
  EXPECT_EQ((*topic.Column("c7"))[1], 5.0);
  EXPECT_EQ((*topic.Column("c8"))[1], 100.0);
  EXPECT_EQ((*topic.Column("c9"))[1], 12345678901234567.0);
  EXPECT_EQ((*topic.Column("c10"))[1], 1e-18);
  EXPECT_EQ((*topic.Column("c11"))[1], 11.0);
  EXPECT_TRUE(std::isnan((*topic.Column("c15"))[1]));
}

TEST(BlackboxCsv, ReadsMoreRowsThanTheFirstRowsOfAStreamSuggest) {
  // The columns are reserved after 256 rows for the rows the stream holds at their bytes per row; here
  // the later rows are far shorter, so there are many more of them than reserved for.
  std::string csv = "time_us,value,other\n";
  for (int row = 0; row < 6000; ++row) {
    csv += std::to_string(row) + (row < 300 ? ",12345.678901234,98765.4321012\n" : ",1,2\n");
  }
  InMemoryBuffer buffer(csv);
  std::istream unseekable(&buffer);
  for (const Topic& topic : {TopicOf(csv), ReadBlackboxCsvTopic(unseekable, "f.csv")}) {
    ASSERT_EQ(topic.time_s.size(), 6000u);
    EXPECT_EQ(topic.time_s[5999], 5999e-6);
    EXPECT_EQ((*topic.Column("value"))[299], 12345.678901234);
    EXPECT_EQ((*topic.Column("other"))[5999], 2.0);
  }
}

// ----------------------------------------------------------------------------------------- bad inputs

TEST(BlackboxCsv, NonNumberInANumericColumnIsOneLineWithItsLineNumber) {
  EXPECT_EQ(ErrorOf("time_us,motor[0]\n1000,100\n2000,12a\n"),
            "f.csv:3: expected a number in column \"motor[0]\", found \"12a\"");
  EXPECT_EQ(ErrorOf(std::string(kDecodeHeader) + DecodeRow(0, 1000, 200, 300) + "  4, 1500, X\n"),
            "f.csv:3: expected a number in column \"axisP[0]\", found \"X\"");
}

TEST(BlackboxCsv, TimeGoingBackIsOneLineWithItsLineNumber) {
  EXPECT_EQ(ErrorOf("loopIteration,time (us),motor[0]\n0,2000,100\n4,2500,100\n8,2400,100\n"),
            "f.csv:4: expected \"time (us)\" >= 2500 (as on line 3; time does not go back), found 2400");
  EXPECT_EQ(ErrorOf("time_us,motor[0]\n1000,100\n,100\n"),
            "f.csv:3: expected a time in column \"time_us\", found an empty cell");
}

TEST(BlackboxCsv, RowWithFewerCellsThanTheHeaderIsOneLineWithItsLineNumber) {
  // Empty cells are NaN, but a row that drops its commas is malformed (and would let a 2-byte row claim
  // 8 bytes per column); only a last row cut by the end of the file is forgiven.
  EXPECT_EQ(ErrorOf("time_us,motor[0],motor[1]\n1000,100,101\n2000,102\n3000,1,2\n"),
            "f.csv:3: expected 3 cells (as in the header on line 1), found 2 cells");
  EXPECT_TRUE(std::isnan((*TopicOf("time_us,motor[0],motor[1]\n1000,,\n").Column("motor[1]"))[0]));
}

TEST(BlackboxCsv, RowWithMoreCellsThanTheHeaderIsOneLineWithItsLineNumber) {
  EXPECT_EQ(ErrorOf("time_us,motor[0]\n1000,100\n2000,100,7\n"),
            "f.csv:3: expected at most 2 cells (as in the header on line 1), found 3 cells");
  EXPECT_EQ(ErrorOf("time_us,motor[0],\n1000,100,\n2000,100,7\n"),
            "f.csv:3: expected an empty cell under the header's empty last column, found \"7\"");
}

TEST(BlackboxCsv, MalformedHeadersAndQuotesAreOneLineErrors) {
  EXPECT_EQ(ErrorOf(""), "f.csv:1: expected a header line of field names, found the end of the file");
  EXPECT_EQ(ErrorOf("# only a comment\n"), "f.csv:2: expected a header line of field names, found the end of the file");
  EXPECT_EQ(ErrorOf("motor[0],motor[1],gyro\n1,2,3\n"),
            "f.csv:1: expected a header line of field names with time (us), time, time_us or time_s, found "
            "\"motor[0],motor[1],gyro\"");
  EXPECT_EQ(ErrorOf("motor[0],motor[1]\n1,2\n"),
            "f.csv:1: expected a header line of field names with time (us), time, time_us or time_s, found "
            "\"motor[0],motor[1]\"");
  EXPECT_EQ(ErrorOf("H motorOutput 48 2047\ntime_us,motor[0]\n"),
            "f.csv:1: expected a header line of field names with time (us), time, time_us or time_s, found "
            "\"H motorOutput 48 2047\"");
  EXPECT_EQ(ErrorOf("time_us,\"motor[0]\n"),
            "f.csv:1: expected a header of comma-separated names, found \"time_us,\"motor[0]\"");
  EXPECT_EQ(ErrorOf("time_us,motor[0]\n1000,\"100\n"),
            "f.csv:2: expected cells with balanced quotes, found \"1000,\"100\"");
}

TEST(BlackboxCsv, HostileSizesAreRefusedWithinTheLimits) {
  std::string wide = "time_us";
  for (int i = 0; i < 5000; ++i) wide += ",c" + std::to_string(i);
  EXPECT_EQ(ErrorOf(wide + "\n"), "f.csv:1: expected at most 4096 columns, found 5001");
  const std::string long_line = "time_us,motor[0]\n1000," + std::string(3u << 20, '1') + "\n";
  EXPECT_EQ(ErrorOf(long_line), "f.csv:2: expected a line of at most 1048576 bytes, found a longer one");
  std::string endless_preamble;
  for (int i = 0; i < 5000; ++i) endless_preamble += "H key" + std::to_string(i) + ":1\n";
  EXPECT_EQ(ErrorOf(endless_preamble + "time_us,motor[0]\n").rfind("f.csv:4097: expected a header line", 0), 0u);
}

}  // namespace
}  // namespace quadtune::logs
