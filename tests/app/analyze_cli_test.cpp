// `quadtune analyze`: its frequency response against the closed form of a linear loop, read back from the
// CSV it writes, and its outputs and errors.
#include <cmath>
#include <complex>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include <gtest/gtest.h>

#include "io/airframe_file.hpp"
#include "io/gains_file.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/core/paper_airframe.hpp"

namespace quadtune::app {
namespace {

using test::Cli;
using test::ReadFile;
using test::ScratchDir;

// The rows of a CSV as column → text maps.
std::vector<std::map<std::string, std::string>> ReadCsv(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream h(line);
  for (std::string cell; std::getline(h, cell, ',');) header.push_back(cell);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::stringstream r(line);
    std::map<std::string, std::string> row;
    std::size_t i = 0;
    for (std::string cell; std::getline(r, cell, ',') && i < header.size(); ++i) row[header[i]] = cell;
    rows.push_back(row);
  }
  return rows;
}

TEST(AnalyzeCli, RateLoopWithMotorLagAndDelayIsItsClosedFormInTheCsv) {
  // Rate P alone on the roll axis of the paper airframe with T_m = 20 ms and τ = 4 ms (the roll attitude
  // loop open): L = Kp·sinc(ωh/2)·e^{−jω(τ + h/2)}/(jω(1 + jωT_m)) at h = 1 ms, Kp = 20
  // (tests/analysis/margins_test.cpp derives it and its crossovers; ω_c = 18.73 rad/s, PM 64.64°).
  ScratchDir dir;
  const double kp = 20.0, tm = 0.02, tau = 0.004, h = 1e-3;
  AirframeFile airframe;
  airframe.airframe = quadtune::test::PaperAirframe(tm, tau);
  test::WriteFile(dir / "airframe.yaml", AirframeYaml(airframe));
  GainsFile gains;
  CascadeParams p;
  p.rate_roll = {.kp = kp, .ki = 0.0, .kd = 0.0};
  p.attitude_p_1_s.x() = 0.0;
  gains.params = p;
  test::WriteFile(dir / "gains.yaml", GainsYaml(gains));
  const auto run = Cli({"analyze", "--gains", (dir / "gains.yaml").string(), "--airframe",
                        (dir / "airframe.yaml").string(), "--loops", "rate_roll", "--rate-band", "5,300", "--out", (dir / "out").string()});
  ASSERT_EQ(run.code, 0) << run.err;
  const auto rows = ReadCsv(dir / "out" / "frequency_response.csv");
  ASSERT_GE(rows.size(), 30u) << run.out << run.err;
  double worst = 0.0, worst_phase_deg = 0.0;
  for (const auto& row : rows) {
    EXPECT_EQ(row.at("loop"), "rate_roll");
    const double w = std::stod(row.at("frequency_rad_s"));
    const std::complex<double> s(0.0, w);
    const std::complex<double> model =
        kp * std::sin(0.5 * w * h) / (0.5 * w * h) * std::exp(-s * (tau + 0.5 * h)) / (s * (1.0 + s * tm));
    const std::complex<double> measured(std::stod(row.at("L_real")), std::stod(row.at("L_imag")));
    worst = std::max(worst, std::abs(measured - model) / std::abs(model));
    // The columns agree with each other: dB and degrees of L, S = 1/(1 + L).
    EXPECT_NEAR(std::stod(row.at("L_magnitude_db")), 20.0 * std::log10(std::abs(measured)), 1e-9);
    const double phase_deg = std::arg(measured) * 180.0 / std::numbers::pi;
    const double unwrapped = std::stod(row.at("L_phase_deg"));
    worst_phase_deg = std::max(worst_phase_deg, std::abs(std::remainder(unwrapped - phase_deg, 360.0)));
    EXPECT_NEAR(std::stod(row.at("S_magnitude_db")), -20.0 * std::log10(std::abs(1.0 + measured)), 1e-9);
    EXPECT_LT(std::stod(row.at("residual")), 0.01) << w;
  }
  // Measured: 3.2e-5. Tolerance: the square law from Ω to torque the model linearises (0.2 % of the signal
  // at A = 2 rad/s², nearly all of it in the second harmonic, which the first-harmonic fit leaves out) and
  // the lag's aliasing (< 1e-4 of |L|).
  EXPECT_LT(worst, 1e-4);
  EXPECT_LT(worst_phase_deg, 1e-9);
  const std::string margins = ReadFile(dir / "out" / "margins.csv");
  EXPECT_NE(margins.find("rate_roll,1,2,"), std::string::npos) << margins;
  EXPECT_NE(run.out.find("PM 64.6 deg @ 18.7"), std::string::npos) << run.out;
}

TEST(AnalyzeCli, WritesEveryOutputAndTheFiguresOfEachLoop) {
  ScratchDir dir;
  const auto run = Cli({"analyze", "--gains", "dclipid", "--loops", "rate_roll,position_z", "--quick", "--out",
                        (dir / "out").string()});
  ASSERT_EQ(run.code, 0) << run.err;
  for (const char* name : {"margins.csv", "frequency_response.csv", "summary.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / name)) << name;
  }
  if (run.err.find("no figures") == std::string::npos) {  // gnuplot present
    for (const char* name : {"bode_rate_roll.svg", "bode_position_z.svg"}) {
      const std::string svg = ReadFile(dir / "out" / name);
      EXPECT_NE(svg.find("<svg"), std::string::npos) << name;
      EXPECT_NE(svg.find("PM "), std::string::npos) << name;  // the phase margin is marked
    }
    EXPECT_NE(ReadFile(dir / "out" / "nyquist_rate_roll.svg").find("1/Ms"), std::string::npos);
  }
  EXPECT_NE(run.out.find("describing-function estimate"), std::string::npos) << run.out;
  // A second run into the same folder needs --force.
  const auto again = Cli({"analyze", "--gains", "dclipid", "--loops", "rate_roll", "--quick", "--out",
                          (dir / "out").string()});
  EXPECT_EQ(again.code, 1) << again.err;
}

TEST(AnalyzeCli, BadLoopsAndAmplitudesAreUsageErrors) {
  const auto loops = Cli({"analyze", "--gains", "cascade", "--loops", "rate_rol"});
  EXPECT_EQ(loops.code, 2);
  EXPECT_NE(loops.err.find("--loops: expected all, rate, position"), std::string::npos) << loops.err;
  EXPECT_NE(loops.err.find("'rate_rol'"), std::string::npos) << loops.err;
  const auto amplitude = Cli({"analyze", "--gains", "cascade", "--rate-amplitude", "-1"});
  EXPECT_EQ(amplitude.code, 2);
  EXPECT_NE(amplitude.err.find("--rate-amplitude"), std::string::npos) << amplitude.err;
  const auto band = Cli({"analyze", "--gains", "cascade", "--rate-band", "300,5"});
  EXPECT_EQ(band.code, 2);
  EXPECT_NE(band.err.find("--rate-band: expected LO,HI"), std::string::npos) << band.err;
  const auto missing = Cli({"analyze"});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("--gains"), std::string::npos) << missing.err;
  const auto file = Cli({"analyze", "--gains", "/nonexistent/g.yaml"});
  EXPECT_EQ(file.code, 1);
  EXPECT_NE(file.err.find("/nonexistent/g.yaml"), std::string::npos) << file.err;
}

}  // namespace
}  // namespace quadtune::app
