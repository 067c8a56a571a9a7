// Golden-trajectory regression (docs/golden.md): the open-loop rotor-speed manoeuvres
// of docs/model.md §1.1–§1.6 replayed through quadtune's RK4 plant and compared, row by row, with an
// independent Python/DOP853 integration at rtol = atol = 1e-12.
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/plant.hpp"
#include "core/replay.hpp"
#include "core/simulator.hpp"
#include "tests/core/maneuvers.hpp"
#include "tests/core/paper_airframe.hpp"
#include "tests/core/report.hpp"
#include "tests/test_data.hpp"

namespace quadtune {
namespace {

constexpr const char* kGoldenFile = "data/golden/open_loop_maneuvers.csv";
constexpr const char* kHeader =
    "t_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,qw,qx,qy,qz,p_rad_s,q_rad_s,r_rad_s,"
    "w1_rad_s,w2_rad_s,w3_rad_s,w4_rad_s,cmd1_rad_s,cmd2_rad_s,cmd3_rad_s,cmd4_rad_s";
constexpr int kColumns = 22;
constexpr std::size_t kRows = 3001;

using Row = std::array<double, kColumns>;

// Reads the CSV; values are printed with %.17g, so strtod gives back the exact doubles.
std::vector<Row> ReadGolden(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  EXPECT_EQ(line, kHeader) << path;
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    Row row{};
    const char* p = line.c_str();
    for (int c = 0; c < kColumns; ++c) {
      char* end = nullptr;
      row[c] = std::strtod(p, &end);
      EXPECT_NE(end, p) << "row " << rows.size() << " column " << c;
      p = (*end == ',') ? end + 1 : end;
    }
    rows.push_back(row);
  }
  return rows;
}

bool BitEqual(const PlantState& a, const PlantState& b) {
  return std::memcmp(a.position_W_m.data(), b.position_W_m.data(), 3 * sizeof(double)) == 0 &&
         std::memcmp(a.velocity_W_m_s.data(), b.velocity_W_m_s.data(), 3 * sizeof(double)) == 0 &&
         std::memcmp(a.attitude_WB.data(), b.attitude_WB.data(), 4 * sizeof(double)) == 0 &&
         std::memcmp(a.rate_B_rad_s.data(), b.rate_B_rad_s.data(), 3 * sizeof(double)) == 0 &&
         std::memcmp(a.rotor_speed_rad_s.data(), b.rotor_speed_rad_s.data(), 4 * sizeof(double)) == 0;
}

double MaxAbsDiff(const double* a, const double* b, int n) {
  double m = 0.0;
  for (int i = 0; i < n; ++i) m = std::max(m, std::fabs(a[i] - b[i]));
  return m;
}

TEST(GoldenTrajectory, Rk4PlantMatchesReferenceRowByRow) {
  const std::filesystem::path path = test::SharedPath(kGoldenFile);
  QUADTUNE_REQUIRE_SHARED_FILE(path);
  const std::vector<Row> golden = ReadGolden(path);
  ASSERT_EQ(golden.size(), kRows);

  // docs/golden.md §2, built field by field.
  const Airframe airframe = test::GoldenAirframe();
  ASSERT_NO_THROW(airframe.Validate());
  // §2: L = l·sin(π/4) = 0.1414213562373095 and Ω_h = 395.66339326095505, both to the last bit.
  EXPECT_EQ(airframe.rotors[1].position_B_m.x(), 0.1414213562373095);
  EXPECT_EQ(airframe.HoverSpeed(), 395.66339326095505);

  Plant plant(airframe, 1e-3);
  plant.ResetToHover(Eigen::Vector3d::Zero());
  const PlantState initial = plant.state();

  std::vector<Eigen::Vector4d> commands;
  commands.reserve(golden.size());
  for (const Row& row : golden) commands.emplace_back(row[18], row[19], row[20], row[21]);

  // Tolerances: docs/golden.md §5 measures a one-step-per-ms RK4 (§1.6) against this file at 8.0e-9 m,
  // 1.3e-8 m/s, 7.9e-10 (quaternion), 1.5e-8 rad/s and 1.2e-6 rad/s (rotors, in the motor transients);
  // the golden file's own error is ~1e-12. The limits below are those figures with a 2–2.5x margin:
  // a plain §1.6 RK4 of all 17 states lands near them, a plant that solves the linear motor lag
  // exactly (as core/plant.cpp does) lands below them, while a wrong sign, frame, delay or gyroscopic
  // term is off by orders of magnitude more.
  constexpr double kPosTol = 2e-8, kVelTol = 3e-8, kQuatTol = 2e-9, kRateTol = 3e-8, kRotorTol = 3e-6;
  double max_pos = 0, max_vel = 0, max_quat = 0, max_rate = 0, max_rotor = 0, max_time = 0;
  std::size_t rows_seen = 0, hover_rows_changed = 0, first_bad_row = kRows;
  const SimulationOptions options{.max_tilt_rad = M_PI};  // the manoeuvre tilts to 99.75°
  const SimulationResult result = ReplayCommands(plant, commands, options, [&](const Sample& s) {
    const std::size_t k = rows_seen++;
    const Row& g = golden[k];
    const PlantState& x = s.state;
    max_time = std::max(max_time, std::fabs(s.time_s - g[0]));
    const double dp = MaxAbsDiff(x.position_W_m.data(), &g[1], 3);
    const double dv = MaxAbsDiff(x.velocity_W_m_s.data(), &g[4], 3);
    const double dq = MaxAbsDiff(x.attitude_WB.data(), &g[7], 4);
    const double dw = MaxAbsDiff(x.rate_B_rad_s.data(), &g[11], 3);
    const double dr = MaxAbsDiff(x.rotor_speed_rad_s.data(), &g[14], 4);
    max_pos = std::max(max_pos, dp);
    max_vel = std::max(max_vel, dv);
    max_quat = std::max(max_quat, dq);
    max_rate = std::max(max_rate, dw);
    max_rotor = std::max(max_rotor, dr);
    if (first_bad_row == kRows &&
        !(dp <= kPosTol && dv <= kVelTol && dq <= kQuatTol && dw <= kRateTol && dr <= kRotorTol)) {
      first_bad_row = k;
    }
    // docs/golden.md §6.1: the first command change (issued at 0.500 s) reaches the motors at 0.504 s, so
    // every row up to and including t = 0.504 s is exactly the initial hover.
    if (g[0] <= 0.504 && !BitEqual(x, initial)) ++hover_rows_changed;
  });

  EXPECT_EQ(result.status, SimulationStatus::kCompleted) << ToString(result.status);
  EXPECT_EQ(rows_seen, kRows);
  EXPECT_EQ(hover_rows_changed, 0u) << "rows with t <= 0.504 s that differ from the initial hover";
  EXPECT_LT(max_time, 1e-12);
  EXPECT_EQ(first_bad_row, kRows) << "first row outside the tolerances: t = "
                                  << (first_bad_row < kRows ? golden[first_bad_row][0] : -1.0) << " s";
  EXPECT_LE(max_pos, kPosTol);
  EXPECT_LE(max_vel, kVelTol);
  EXPECT_LE(max_quat, kQuatTol);
  EXPECT_LE(max_rate, kRateTol);
  EXPECT_LE(max_rotor, kRotorTol);

  test::Report("max_position_error_m", max_pos, kPosTol);
  test::Report("max_velocity_error_m_s", max_vel, kVelTol);
  test::Report("max_quaternion_error", max_quat, kQuatTol);
  test::Report("max_rate_error_rad_s", max_rate, kRateTol);
  test::Report("max_rotor_speed_error_rad_s", max_rotor, kRotorTol);
}

// The command columns are exactly the table of docs/golden.md §3 (so the replay above exercises what the
// file says it does, and the convergence test's generated commands are the same sequence).
TEST(GoldenTrajectory, CommandColumnsFollowTheDocumentedSequence) {
  const std::filesystem::path path = test::SharedPath(kGoldenFile);
  QUADTUNE_REQUIRE_SHARED_FILE(path);
  const std::vector<Row> golden = ReadGolden(path);
  ASSERT_EQ(golden.size(), kRows);
  const double hover = test::GoldenAirframe().HoverSpeed();
  for (std::size_t k = 0; k < kRows; ++k) {
    const Eigen::Vector4d delta = test::GoldenCommandOffset(static_cast<long>(k));
    for (int i = 0; i < 4; ++i) {
      // Python computed Ω_h + Δ in double, as does this line: equal to the last bit.
      ASSERT_EQ(golden[k][18 + i], hover + delta[i]) << "row " << k << " motor " << i + 1;
    }
  }
}

}  // namespace
}  // namespace quadtune
