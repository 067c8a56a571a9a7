// A flight log as a VehicleLog (io/log_vehicle.hpp): the shared INDIflight CSV as logged and identified, the
// columns of blackbox_decode's CSV with their units (eRPM/100 and the poles, accSmooth and acc_1G), FRD logs
// turned to FLU, a small ULog resampled onto the rotor-speed timeline with the ESC slots mapped to their
// motors, and every bad input as one InputError line naming the file and what was expected.
#include "io/log_vehicle.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/input_error.hpp"
#include "io/log_motors.hpp"
#include "io/number_text.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/io/logs/ulog_writer.hpp"
#include "tests/test_data.hpp"

namespace quadtune {
namespace {

using app::test::ScratchDir;
using app::test::WriteFile;
using logs::synthetic::Bytes;
using logs::synthetic::kNoFlags;
using logs::synthetic::UlogWriter;

const char* kLog258 = "data/flight-logs/LOG00258_flight.csv";

/// The InputError of reading `path`, checked to be one line naming the file; "" when there is none.
std::string ErrorOf(const std::filesystem::path& path, const VehicleLogRequest& request = {}) {
  try {
    (void)ReadVehicleLog(path, request);
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_EQ(what.rfind(path.string() + ":", 0), 0u) << what;
    EXPECT_NE(what.find("expected"), std::string::npos) << what;
    return what;
  }
  ADD_FAILURE() << "no InputError for " << path;
  return "";
}

bool HasNote(const VehicleLogRead& read, const std::string& part) {
  for (const std::string& note : read.notes) {
    if (note.find(part) != std::string::npos) return true;
  }
  return false;
}

std::string Notes(const VehicleLogRead& read) {
  std::string text;
  for (const std::string& note : read.notes) text += note + "\n";
  return text;
}

template <typename Vector>
void ExpectValues(const Vector& v, const std::vector<double>& expected) {
  ASSERT_EQ(static_cast<std::size_t>(v.size()), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_DOUBLE_EQ(v[static_cast<Eigen::Index>(i)], expected[i]) << i;
}

// ------------------------------------------------------------------------------------------ the shared CSV

TEST(LogVehicle, TheSharedCsvGivesEverySampleAsLoggedInSiUnits) {
  const std::filesystem::path path = test::SharedPath(kLog258);
  QUADTUNE_REQUIRE_SHARED_FILE(path);
  const VehicleLogRead read = ReadVehicleLog(path, {});
  const VehicleLog& log = read.log;
  ASSERT_EQ(log.time_s.size(), 4280u);
  ASSERT_EQ(log.gyro_B_rad_s.size(), 4280u);
  ASSERT_EQ(log.specific_force_B_m_s2.size(), 4280u);
  ASSERT_EQ(log.rotor_speed_rad_s.size(), 4280u);
  EXPECT_NEAR(1.0 / (log.time_s[1] - log.time_s[0]), 504.0, 0.5);  // PROVENANCE.md: 1.983 ms
  EXPECT_NEAR(static_cast<double>(log.time_s.size() - 1) / (log.time_s.back() - log.time_s.front()), 504.0, 0.5);
  // The file's second line, the first sample.
  EXPECT_EQ(log.time_s[0], 0.0);
  ExpectValues(log.gyro_B_rad_s[0], {0.00523599, -0.00698132, -0.00872665});
  ExpectValues(log.specific_force_B_m_s2[0], {-0.833182, -1.48441, 9.39006});
  ExpectValues(log.rotor_speed_rad_s[0], {707, 531, 834, 607});
  const double dshot[4] = {213, 158, 256, 181};
  for (std::size_t i = 0; i < 4; ++i) {
    ASSERT_EQ(read.throttle[i].size(), 4280u);
    EXPECT_DOUBLE_EQ(read.throttle[i][0], (dshot[i] - 48.0) / 1999.0) << i;
  }
  // The filter is only in PROVENANCE.md: 0 and a note naming the option; the axes are FLU already.
  EXPECT_EQ(log.gyro_lowpass_cutoff_hz, 0.0);
  EXPECT_TRUE(HasNote(read, "--gyro-lowpass-hz")) << Notes(read);
  EXPECT_FALSE(HasNote(read, "FRD")) << Notes(read);
  EXPECT_EQ(read.source.find('\n'), std::string::npos);
  EXPECT_NE(read.source.find("blackbox-csv"), std::string::npos) << read.source;
  EXPECT_NE(read.source.find("gyro_{x,y,z}_rad_s [rad/s]"), std::string::npos) << read.source;
  EXPECT_NE(read.source.find("omega0_rad_s"), std::string::npos) << read.source;
  EXPECT_NE(read.source.find("motor3_dshot"), std::string::npos) << read.source;
  std::printf("[ LOG00258 ] %s\n%s", read.source.c_str(), Notes(read).c_str());
}

TEST(LogVehicle, TheSharedCsvIdentifiesOverTheThrow) {
  const std::filesystem::path path = test::SharedPath(kLog258);
  QUADTUNE_REQUIRE_SHARED_FILE(path);
  VehicleLogRequest request;
  request.gyro_lowpass_cutoff_hz = 100.0;  // PROVENANCE.md: PT1 at 100 Hz
  const VehicleLogRead read = ReadVehicleLog(path, request);
  EXPECT_EQ(read.log.gyro_lowpass_cutoff_hz, 100.0);
  EXPECT_FALSE(HasNote(read, "--gyro-lowpass-hz")) << Notes(read);
  VehicleIdentificationOptions options;
  options.start_s = 1.1;
  options.end_s = 1.95;
  const VehicleIdentificationSummary s = IdentifyVehicle(read.log, options);
  EXPECT_TRUE(s.usable()) << s.FullReport();
  for (const VehicleAxisFit& axis : s.axes) EXPECT_TRUE(axis.fitted) << axis.message;
}

// ------------------------------------------------------------------------------------ synthetic CSV files

/// A blackbox_decode-style CSV: `header`, then `rows` rows of `cells(k)` at `interval_us`.
std::string Csv(const std::string& header, int rows, const std::function<std::string(int)>& cells, int interval_us = 2000) {
  std::string text = header + "\n";
  for (int k = 0; k < rows; ++k) text += std::to_string(k) + ", " + std::to_string(1000000 + k * interval_us) + ", " + cells(k) + "\n";
  return text;
}

const char* kDecodeHeader =
    "loopIteration, time (us), gyroADC[0], gyroADC[1], gyroADC[2], accSmooth[0], accSmooth[1], accSmooth[2], "
    "motor[0], motor[1], motor[2], motor[3], eRPM[0], eRPM[1], eRPM[2], eRPM[3]";

std::string DecodeCells(int k) {
  return std::to_string(10 + k) + ", -20, 30, 0, 0, 2048, 200, 300, 400, 500, 100, 110, 120, 130";
}

TEST(LogVehicle, BlackboxDecodeColumnsAreConvertedWithTheHeadersPolesAndOneG) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "decode.csv", "H Product:Blackbox flight data recorder by Nicholas Sherlock\n"
                                                  "H motor_poles:14\nH acc_1G:2048\nH motorOutput:158,2047\n"
                                                  "H gyro_lpf1_static_hz:150\n" +
                                                      Csv(kDecodeHeader, 50, DecodeCells));
  const VehicleLogRead read = ReadVehicleLog(path, {});
  ASSERT_EQ(read.log.time_s.size(), 50u);
  EXPECT_NEAR(read.log.time_s[1] - read.log.time_s[0], 0.002, 1e-12);
  EXPECT_NEAR(read.log.gyro_B_rad_s[3].x(), 13.0 * std::numbers::pi / 180.0, 1e-12);  // deg/s
  ASSERT_EQ(read.log.specific_force_B_m_s2.size(), 50u);
  EXPECT_NEAR(read.log.specific_force_B_m_s2[0].z(), 9.80665, 1e-12);  // 2048 counts of acc_1G 2048
  // eRPM[i] is eRPM/100: 100 -> 10000 eRPM, 14 poles -> 1428.6 rpm.
  EXPECT_NEAR(read.log.rotor_speed_rad_s[0][0], 100.0 * 100.0 / 7.0 * 2.0 * std::numbers::pi / 60.0, 1e-9);
  EXPECT_NEAR(read.throttle[3][0], (500.0 - 48.0) / 1999.0, 1e-15);
  EXPECT_EQ(read.log.gyro_lowpass_cutoff_hz, 150.0);
  EXPECT_TRUE(HasNote(read, "gyro_lpf1_static_hz")) << Notes(read);
  EXPECT_TRUE(HasNote(read, "motor_poles")) << Notes(read);
  EXPECT_TRUE(HasNote(read, "motorOutput 158,2047")) << Notes(read);
}

TEST(LogVehicle, RawAccelerometerWithoutOneGIsLeftOutWithANote) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "decode.csv", Csv(kDecodeHeader, 20, DecodeCells));
  VehicleLogRequest request;
  request.motor_poles = 14;
  const VehicleLogRead read = ReadVehicleLog(path, request);
  EXPECT_TRUE(read.log.specific_force_B_m_s2.empty());
  EXPECT_TRUE(HasNote(read, "acc_1G")) << Notes(read);
  EXPECT_TRUE(HasNote(read, "no accelerometer to check them by")) << Notes(read);
  EXPECT_TRUE(HasNote(read, "DShot 48..2047 assumed") || HasNote(read, "commands are dshot")) << Notes(read);
}

TEST(LogVehicle, ErpmWithoutPolesIsRefusedNamingTheOption) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "erpm.csv", Csv(kDecodeHeader, 20, DecodeCells));
  const std::string what = ErrorOf(path);
  EXPECT_NE(what.find("eRPM[0]: expected --poles N"), std::string::npos) << what;
}

const char* kExtractHeader =
    "time_s,gyro_x_rad_s,gyro_y_rad_s,gyro_z_rad_s,acc_x_m_s2,acc_y_m_s2,acc_z_m_s2,motor0_dshot,motor1_dshot,"
    "motor2_dshot,motor3_dshot,omega0_rad_s,omega1_rad_s,omega2_rad_s,omega3_rad_s";

/// An extract like the shared CSV: `rows` rows at 2 ms, time from `time(k)`, acc z `acc_z`.
std::string Extract(const std::string& header, int rows, double acc_z = 9.8,
                    const std::function<double(int)>& time = [](int k) { return 0.002 * k; }) {
  std::string text = header + "\n";
  for (int k = 0; k < rows; ++k) {
    text += ShortestText(time(k)) + ",0.1,0.2,0.3,0.5,-0.4," + ShortestText(acc_z) + ",200,300,400,500,1000,1100,1200,1300\n";
  }
  return text;
}

TEST(LogVehicle, AnFrdCsvIsTurnedToFlu) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "frd.csv", Extract(kExtractHeader, 30, -9.7));
  const VehicleLogRead read = ReadVehicleLog(path, {});
  ASSERT_EQ(read.log.time_s.size(), 30u);
  ExpectValues(read.log.gyro_B_rad_s[5], {0.1, -0.2, -0.3});
  ExpectValues(read.log.specific_force_B_m_s2[5], {0.5, 0.4, 9.7});
  ExpectValues(read.log.rotor_speed_rad_s[5], {1000, 1100, 1200, 1300});
  EXPECT_TRUE(HasNote(read, "FRD")) << Notes(read);
  EXPECT_TRUE(HasNote(read, "180 deg about x")) << Notes(read);
}

TEST(LogVehicle, AMissingGyroColumnIsRefusedNamingWhatWasExpected) {
  ScratchDir dir;
  std::string header = kExtractHeader;
  header.replace(header.find("gyro_z_rad_s"), 12, "gyro_w_rad_s");
  const auto path = WriteFile(dir / "nogyro.csv", Extract(header, 10));
  const std::string what = ErrorOf(path);
  EXPECT_NE(what.find("expected gyro columns (gyro_x_rad_s, gyro_y_rad_s, gyro_z_rad_s"), std::string::npos) << what;
  EXPECT_NE(what.find("gyro_w_rad_s"), std::string::npos) << what;  // what the file has
}

TEST(LogVehicle, NonUniformTimeIsRefusedWithTheIntervalAndRow) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "gap.csv", Extract(kExtractHeader, 40, 9.8, [](int k) { return 0.002 * k + (k >= 25 ? 0.01 : 0.0); }));
  const std::string what = ErrorOf(path);
  EXPECT_NE(what.find("time_s: expected uniform sampling (every interval within 10 % of the median 2 ms)"),
            std::string::npos) << what;
  EXPECT_NE(what.find("found an interval of 12 ms before data row 26"), std::string::npos) << what;
}

TEST(LogVehicle, AnEmptyCellIsRefusedNamingItsRowAndColumn) {
  ScratchDir dir;
  std::string csv = Extract(kExtractHeader, 10);
  const std::size_t row3 = csv.find("0.004,");
  csv.replace(csv.find(",1100,", row3), 6, ",,");
  const auto path = WriteFile(dir / "empty.csv", csv);
  const std::string what = ErrorOf(path);
  EXPECT_NE(what.find("data row 3 (t = 0.004 s): omega1_rad_s: expected a finite number"), std::string::npos) << what;
}

// A sample beyond what any quadrotor's sensors and motors give (a glitch, a wrong unit) is refused with its
// sample and time, in every signal; before, a 1e308 rotor speed or command gave an airframe or a message about
// something else.
TEST(LogVehicle, AbsurdSamplesAreRefusedWithTheirSample) {
  ScratchDir dir;
  const struct {
    const char* cell;     // in row 3 (t = 0.004 s) of the extract
    const char* replace;
    const char* expected;
  } cases[] = {{",1100,", ",1e308,", "sample 3 (t = 0.004 s): rotor speed 1: expected |speed| <= 1e+05 rad/s, found 1e+308"},
               {",400,", ",1e308,", "sample 3 (t = 0.004 s): motor 2 command: expected a throttle in [-1, 2]"},
               {",0.2,", ",-1e308,", "sample 3 (t = 0.004 s): gyro: expected |rate| <= 1000 rad/s, found 1e+308"},
               {",-0.4,", ",5e4,", "sample 3 (t = 0.004 s): accelerometer: expected |a| <= 10000 m/s^2, found 50000"}};
  for (const auto& c : cases) {
    std::string csv = Extract(kExtractHeader, 10);
    const std::size_t row3 = csv.find("0.004,");
    csv.replace(csv.find(c.cell, row3), std::string(c.cell).size(), c.replace);
    const std::string what = ErrorOf(WriteFile(dir / "absurd.csv", csv));
    EXPECT_NE(what.find(c.expected), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(LogVehicle, FewerThanFourMotorsAreRefused) {
  ScratchDir dir;
  std::string csv = "time_s,gyro_x_rad_s,gyro_y_rad_s,gyro_z_rad_s,motor0_dshot,motor1_dshot,motor2_dshot,"
                    "omega0_rad_s,omega1_rad_s,omega2_rad_s\n";
  for (int k = 0; k < 10; ++k) csv += ShortestText(0.002 * k) + ",0,0,0,200,200,200,900,900,900\n";
  const std::string what = ErrorOf(WriteFile(dir / "tri.csv", csv));
  EXPECT_NE(what.find("expected the rotor speeds of 4 motors (a quadrotor), found 3"), std::string::npos) << what;
}

// ------------------------------------------------------------------------------------------ a small ULog

/// A ULog of sensor_combined at 400 Hz (FRD: accelerometer z −9.81), esc_status at `esc_interval_us` with
/// its four slots driving motors 3, 2, 1, 0, actuator_motors at 100 Hz and IMU_GYRO_CUTOFF 40 Hz, from 1 s
/// to 2 s. Gyro and rotor speeds are linear in time (interpolation is exact), the commands step at 1.5 s.
std::string SyntheticUlog(std::uint64_t esc_interval_us) {
  UlogWriter w(1, 1'000'000);
  w.FlagBits(kNoFlags, kNoFlags)
      .Format("sensor_combined:uint64_t timestamp;float[3] gyro_rad;float[3] accelerometer_m_s2;")
      .Format("esc_report:int32_t esc_rpm;uint8_t actuator_function;uint8_t[3] _padding0;")
      .Format("esc_status:uint64_t timestamp;uint8_t esc_count;uint8_t[7] _padding0;esc_report[4] esc;")
      .Format("actuator_motors:uint64_t timestamp;float[4] control;")
      .ParamFloat("IMU_GYRO_CUTOFF", 40.0f)
      .Subscribe(0, 0, "sensor_combined")
      .Subscribe(0, 1, "esc_status")
      .Subscribe(0, 2, "actuator_motors");
  for (std::uint64_t t = 1'000'000; t <= 2'000'000; t += 2'500) {
    const float s = static_cast<float>(t - 1'000'000) * 1e-6f;  // 0..1 s
    w.Data(0, Bytes().U64(t).F32(0.5f).F32(2.0f * s).F32(-1.0f).F32(0.1f).F32(0.2f).F32(-9.81f));
    if ((t - 1'000'000) % esc_interval_us == 0) {
      Bytes esc;
      esc.U64(t).U8(4);
      for (int i = 0; i < 7; ++i) esc.U8(0);
      for (std::uint8_t slot = 0; slot < 4; ++slot) {
        const auto rpm = static_cast<std::int32_t>(10000 + 1000 * slot + (t - 1'000'000) / 1000);  // +1 rpm per ms
        esc.I32(rpm).U8(static_cast<std::uint8_t>(101 + 3 - slot)).U8(0).U8(0).U8(0);
      }
      w.Data(1, esc);
    }
    if ((t - 1'000'000) % 10'000 == 0) {
      const float step = t >= 1'500'000 ? 0.5f : 0.0f;
      w.Data(2, Bytes().U64(t).F32(0.1f + step).F32(0.2f + step).F32(0.3f + step).F32(0.4f + step));
    }
  }
  return w.str();
}

TEST(LogVehicle, AUlogIsResampledOntoTheRotorSpeedTimelineInFlu) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "quad.ulg", SyntheticUlog(5'000));
  const VehicleLogRead read = ReadVehicleLog(path, {});
  const VehicleLog& log = read.log;
  ASSERT_EQ(log.time_s.size(), 201u);  // 1..2 s at 200 Hz
  EXPECT_DOUBLE_EQ(log.time_s.front(), 1.0);
  EXPECT_NEAR(log.time_s.back(), 2.0, 1e-9);
  EXPECT_NEAR(log.time_s[1] - log.time_s[0], 0.005, 1e-12);
  const std::size_t k = 101;  // t = 1.505 s
  const double t = log.time_s[k] - 1.0;
  // FRD -> FLU: y and z negated.
  EXPECT_NEAR(log.gyro_B_rad_s[k].x(), 0.5, 1e-6);
  EXPECT_NEAR(log.gyro_B_rad_s[k].y(), -2.0 * t, 1e-6);
  EXPECT_NEAR(log.gyro_B_rad_s[k].z(), 1.0, 1e-6);
  EXPECT_NEAR(log.specific_force_B_m_s2[k].z(), 9.81, 1e-5);
  // Motor m is driven by slot 3 - m: its rpm is 10000 + 1000 (3 - m) + 1 per ms.
  for (int m = 0; m < 4; ++m) {
    const double rpm = 10000.0 + 1000.0 * (3 - m) + 1e3 * t;
    EXPECT_NEAR(log.rotor_speed_rad_s[k][m], rpm * 2.0 * std::numbers::pi / 60.0, 1e-6) << m;
    // The command held: 0.1 (m + 1) before 1.5 s, + 0.5 from it.
    EXPECT_NEAR(read.throttle[static_cast<std::size_t>(m)][99], 0.1 * (m + 1), 1e-6) << m;   // 1.495 s
    EXPECT_NEAR(read.throttle[static_cast<std::size_t>(m)][k], 0.1 * (m + 1) + 0.5, 1e-6) << m;
  }
  EXPECT_DOUBLE_EQ(log.gyro_lowpass_cutoff_hz, 40.0);
  EXPECT_TRUE(HasNote(read, "IMU_GYRO_CUTOFF")) << Notes(read);
  EXPECT_TRUE(HasNote(read, "FRD")) << Notes(read);
  EXPECT_TRUE(HasNote(read, "resampled onto a uniform 200 Hz timeline")) << Notes(read);
  EXPECT_NE(read.source.find("sensor_combined.gyro_rad[0..2]"), std::string::npos) << read.source;
  EXPECT_NE(read.source.find("esc_status.esc[3].esc_rpm, esc_status.esc[2].esc_rpm"), std::string::npos) << read.source;
  std::printf("[ quad.ulg ] %s\n%s", read.source.c_str(), Notes(read).c_str());
}

TEST(LogVehicle, AUlogWithSlowRotorSpeedIsRefusedWithTheRate) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "slow.ulg", SyntheticUlog(20'000));
  const std::string what = ErrorOf(path);
  EXPECT_NE(what.find("expected at least 100 Hz"), std::string::npos) << what;
  EXPECT_NE(what.find("found 50 Hz"), std::string::npos) << what;
  EXPECT_NE(what.find("SDLOG_PROFILE"), std::string::npos) << what;
}

// ----------------------------------------------------------------------------- the shared ULog and DataFlash

TEST(LogVehicle, TheSharedSitlUlogLogsRotorSpeedTooSlowly) {
  const std::filesystem::path path = test::SharedPath("data/ulog/sample_px4_events.ulg");
  QUADTUNE_REQUIRE_SHARED_FILE(path);
  const std::string what = ErrorOf(path);
  EXPECT_NE(what.find("esc_status.esc[0].esc_rpm"), std::string::npos) << what;
  EXPECT_NE(what.find("found 4.03 Hz"), std::string::npos) << what;
  EXPECT_NE(what.find("expected at least " + ShortestText(kMinRotorSpeedRateHz) + " Hz"), std::string::npos) << what;
}

TEST(LogVehicle, TheSharedLogsWithoutEscTelemetrySaySo) {
  const std::filesystem::path ulog = test::SharedPath("data/ulog/sample.ulg");
  const std::filesystem::path bin = test::SharedPath("data/dataflash/backend_log_80k.bin");
  QUADTUNE_REQUIRE_SHARED_FILE(ulog);
  QUADTUNE_REQUIRE_SHARED_FILE(bin);
  EXPECT_NE(ErrorOf(ulog).find("topic esc_status"), std::string::npos);
  EXPECT_NE(ErrorOf(bin).find("message ESC"), std::string::npos);
}

TEST(LogVehicle, BadOptionsAreUsageErrors) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "ok.csv", Extract(kExtractHeader, 10));
  VehicleLogRequest request;
  request.motor_poles = 13;
  EXPECT_THROW((void)ReadVehicleLog(path, request), UsageError);
  EXPECT_NE(ErrorOf(dir / "missing.csv").find("missing.csv"), std::string::npos);
}

}  // namespace
}  // namespace quadtune
