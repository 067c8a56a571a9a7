// Trajectory CSV writer and command CSV reader.
#include "io/trajectory_csv.hpp"

#include <sstream>

#include <gtest/gtest.h>

#include "io/input_error.hpp"
#include "tests/app/app_test_util.hpp"

namespace quadtune::app {
namespace {

using test::ScratchDir;
using test::WriteFile;

std::string ReadError(const std::filesystem::path& path) {
  try {
    (void)ReadCommandCsv(path);
  } catch (const InputError& e) {
    EXPECT_ONE_LINE(std::string(e.what()));
    return e.what();
  }
  ADD_FAILURE() << "read without error";
  return "";
}

TEST(TrajectoryCsv, HeaderIsTheDocumentedOne) {
  EXPECT_EQ(TrajectoryHeader(),
            "t_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,qw,qx,qy,qz,roll_rad,pitch_rad,yaw_rad,p_rad_s,q_rad_s,r_rad_s,"
            "x_sp_m,y_sp_m,z_sp_m,vx_sp_m_s,vy_sp_m_s,vz_sp_m_s,roll_sp_rad,pitch_sp_rad,yaw_sp_rad,p_sp_rad_s,"
            "q_sp_rad_s,r_sp_rad_s,cmd1_rad_s,cmd2_rad_s,cmd3_rad_s,cmd4_rad_s,w1_rad_s,w2_rad_s,w3_rad_s,w4_rad_s");
}

TEST(TrajectoryCsv, ReplayRowsLeaveSetpointsEmpty) {
  std::ostringstream out;
  TrajectoryCsvWriter writer(out, SetpointColumns::None());
  PlantState state;
  state.rotor_speed_rad_s.setConstant(400.0);
  const Setpoint setpoint;
  const Eigen::Vector4d command(401.0, 402.0, 403.0, 0.1);
  writer.Write(Sample{0.001, state, setpoint, command});
  EXPECT_EQ(writer.rows(), 1);
  const std::string row = out.str().substr(TrajectoryHeader().size() + 1);
  EXPECT_EQ(row, "0.001,0,0,0,0,0,0,1,0,0,0,0,0,0,0,0,0,,,,,,,,,,,,,401,402,403,0.10000000000000001,400,400,400,400\n");
}

TEST(TrajectoryCsv, ClosedLoopRowsCarryTheTelemetry) {
  std::ostringstream out;
  TrajectoryCsvWriter writer(out, SetpointColumns{.position = true, .velocity = false, .attitude = true, .rate = false});
  const PlantState state;
  Setpoint setpoint;
  setpoint.position_W_m = {1.0, 2.0, 3.0};
  ControllerTelemetry telemetry;
  telemetry.attitude_sp_rad = {0.5, -0.5, 0.25};
  telemetry.velocity_sp_W_m_s = {9.0, 9.0, 9.0};
  const Eigen::Vector4d command = Eigen::Vector4d::Constant(300.0);
  writer.Write(Sample{0.0, state, setpoint, command, &telemetry});
  const std::string row = out.str().substr(TrajectoryHeader().size() + 1);
  EXPECT_NE(row.find(",1,2,3,,,,0.5,-0.5,0.25,,,,300,"), std::string::npos) << row;
}

TEST(TrajectoryCsv, ReadsCommandsByHeaderName) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "cmd.csv",
                              "extra,cmd2_rad_s,t_s,cmd1_rad_s,cmd3_rad_s,cmd4_rad_s\r\n"
                              "x,2,0.000,1,3,4\r\n"
                              "y,20,0.002,10,30,40\r\n"
                              "\n"
                              "z,200,0.004,100,300,400\r\n");
  const CommandLog log = ReadCommandCsv(path);
  ASSERT_EQ(log.commands_rad_s.size(), 3u);
  EXPECT_EQ(log.commands_rad_s[1], Eigen::Vector4d(10, 20, 30, 40));
  EXPECT_EQ(log.step_s, 0.002);
  EXPECT_EQ(log.start_time_s, 0.0);
}

TEST(TrajectoryCsv, NonNumericCellNamesLineAndColumn) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "cmd.csv",
                              "t_s,cmd1_rad_s,cmd2_rad_s,cmd3_rad_s,cmd4_rad_s\n"
                              "0,1,2,3,4\n"
                              "0.001,1,abc,3,4\n");
  EXPECT_EQ(ReadError(path), path.string() + ":3:9: cmd2_rad_s: expected a number, found 'abc'");
  const auto empty = WriteFile(dir / "empty_cell.csv",
                               "t_s,cmd1_rad_s,cmd2_rad_s,cmd3_rad_s,cmd4_rad_s\n0,1,2,3,4\n0.001,1,2,,4\n");
  EXPECT_EQ(ReadError(empty), empty.string() + ":3:11: cmd3_rad_s: expected a number, found an empty cell");
}

TEST(TrajectoryCsv, TimeStepMustBeUniform) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "cmd.csv",
                              "t_s,cmd1_rad_s,cmd2_rad_s,cmd3_rad_s,cmd4_rad_s\n"
                              "0,1,2,3,4\n0.001,1,2,3,4\n0.002,1,2,3,4\n0.004,1,2,3,4\n");
  EXPECT_EQ(ReadError(path), path.string() +
                                 ":5: t_s: expected a uniform time step of 0.001 s (t = 0.003 s; the physics step "
                                 "must be uniform), found t = 0.004 s, a step of 0.002 s");
  const auto backwards = WriteFile(dir / "back.csv",
                                   "t_s,cmd1_rad_s,cmd2_rad_s,cmd3_rad_s,cmd4_rad_s\n0.1,1,2,3,4\n0.0,1,2,3,4\n");
  EXPECT_NE(ReadError(backwards).find(":3: t_s: expected a time step in [1e-06, 0.1] s"), std::string::npos);
}

TEST(TrajectoryCsv, MissingColumnAndBadRows) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "cmd.csv", "t_s,cmd1_rad_s,cmd2_rad_s,cmd4_rad_s\n0,1,2,4\n");
  EXPECT_EQ(ReadError(path).rfind(path.string() + ":1: cmd3_rad_s: expected a column named cmd3_rad_s in the header", 0),
            0u);
  const auto short_row = WriteFile(dir / "short.csv",
                                   "t_s,cmd1_rad_s,cmd2_rad_s,cmd3_rad_s,cmd4_rad_s\n0,1,2,3,4\n0.001,1,2\n");
  EXPECT_EQ(ReadError(short_row), short_row.string() + ":3: expected 5 cells as in the header, found 3");
  const auto one_row = WriteFile(dir / "one.csv", "t_s,cmd1_rad_s,cmd2_rad_s,cmd3_rad_s,cmd4_rad_s\n0,1,2,3,4\n");
  EXPECT_EQ(ReadError(one_row), one_row.string() + ":2: expected at least two rows of commands, found 1");
  EXPECT_EQ(ReadError(dir / "none.csv"), (dir / "none.csv").string() + ": expected an existing command CSV file, found no such file");
}

}  // namespace
}  // namespace quadtune::app
