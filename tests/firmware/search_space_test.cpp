// Tuning for a firmware (firmware/search_space): every point the search can reach exports without
// --clamp, for every bundled cascade problem and every firmware; the firmware's shared parameters are
// tied, its thrust form and gyro low-pass flown; what cannot be tuned for it is one clear error.
#include <random>

#include <gtest/gtest.h>

#include "cost/objective.hpp"
#include "firmware/search_space.hpp"
#include "io/input_error.hpp"
#include "io/problem_file.hpp"
#include "tests/test_data.hpp"

namespace quadtune {
namespace {

Problem Bundled(const std::string& name) {
  return ReadProblemFile(test::SourceDir() / "configs" / "problems" / (name + ".yaml")).problem;
}

// Every firmware parameter of `x`'s gains that the firmware would not hold as exported.
std::vector<std::string> NotHeld(const Objective& objective, const Eigen::VectorXd& x) {
  const Problem& p = objective.problem();
  ExportPlan plan = FirmwarePlan(p.firmware, std::get<CascadeParams>(objective.ParamsFromVector(x)), p.airframe);
  std::vector<std::string> bad;
  for (const FirmwareParameter& f : plan.parameters) {
    const bool lost = f.unrounded > 0.0 && f.value == 0.0;
    if (!(f.value >= f.min && f.value <= f.max) || lost) bad.push_back(f.name + " = " + std::to_string(f.value));
  }
  EXPECT_NO_THROW(EnforceRanges(plan, false));
  return bad;
}

class EveryProblemAndFirmware : public ::testing::TestWithParam<std::tuple<std::string, Firmware>> {};

TEST_P(EveryProblemAndFirmware, EveryPointOfTheSearchBoxExportsWithoutClamp) {
  const auto [name, firmware] = GetParam();
  Problem problem = Bundled(name);
  problem.firmware = firmware;
  if (name == "cascade_px4_x500" && firmware == Firmware::kArduPilot) {
    // The X500 hovers at 57 % throttle: ArduPilot's PSC_ACCZ_FF = 10 MOT_THST_HOVER / g = 0.58 is over
    // its documented 0.5, whatever the gains. Said before any search, not found at export.
    try {
      (void)SearchForFirmware(problem);
      ADD_FAILURE() << "PSC_ACCZ_FF out of range accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("PSC_ACCZ_FF = 0.584892 (range [0, 0.5]), which no gain changes"),
                std::string::npos)
          << e.what();
    }
    return;
  }
  const FirmwareSearch search = SearchForFirmware(problem);
  const Objective objective(search.problem);
  const std::vector<ParameterInfo>& space = objective.parameters();
  ASSERT_FALSE(space.empty());
  EXPECT_TRUE(NotHeld(objective, objective.InitialVector()).empty()) << "initial point";
  // The corners the search can reach first (all lower, all upper, alternating) and random points.
  std::mt19937_64 random(7);
  for (int k = 0; k < 64; ++k) {
    Eigen::VectorXd x(static_cast<Eigen::Index>(space.size()));
    for (std::size_t i = 0; i < space.size(); ++i) {
      const double u = k == 0 ? 0.0 : k == 1 ? 1.0 : k == 2 ? double(i % 2) : std::uniform_real_distribution<>(0, 1)(random);
      x[static_cast<Eigen::Index>(i)] = space[i].lower + u * (space[i].upper - space[i].lower);
    }
    const std::vector<std::string> bad = NotHeld(objective, x);
    EXPECT_TRUE(bad.empty()) << "point " << k << ": " << (bad.empty() ? "" : bad.front());
  }
}

INSTANTIATE_TEST_SUITE_P(
    Bundled, EveryProblemAndFirmware,
    ::testing::Combine(::testing::Values(std::string("cascade_paper"), std::string("cascade_paper_ardupilot"),
                                         std::string("cascade_px4_x500"), std::string("cascade_lag_margins"),
                                         std::string("cascade_robust_lag")),
                       ::testing::Values(Firmware::kPx4, Firmware::kArduPilot, Firmware::kBetaflight)),
    [](const auto& test) { return std::get<0>(test.param) + "_" + FirmwareKey(std::get<1>(test.param)); });

TEST(FirmwareSearch, PaperProblemForPx4GetsPx4sTiesFormFilterAndRanges) {
  Problem problem = Bundled("cascade_paper");
  problem.firmware = Firmware::kPx4;
  const FirmwareSearch search = SearchForFirmware(problem);
  const Problem& p = search.problem;
  const auto& gains = std::get<CascadeParams>(p.initial);
  EXPECT_EQ(gains.velocity.thrust_form, ThrustForm::kPx4);
  // PX4 has one MPC_XY_VEL_D_ACC: velocity_pid.y.kd follows x, which PX4's minimum 0.1 moved off 0.
  EXPECT_NE(std::find(p.ties.begin(), p.ties.end(), std::make_pair(std::string("velocity_pid.y.kd"),
                                                                   std::string("velocity_pid.x.kd"))),
            p.ties.end());
  EXPECT_DOUBLE_EQ(gains.velocity.x.kd, gains.velocity.y.kd);
  EXPECT_GE(gains.velocity.x.kd, 0.1);
  // MPC_XY_P at most 2 1/s (PX4's documented range; the parameter space goes to 5).
  const Objective objective(p);
  for (const ParameterInfo& info : objective.parameters()) {
    if (info.name == "position_p.x") {
      EXPECT_LE(info.upper, 2.0);
    }
    if (info.name == "position_p.z") {
      EXPECT_LE(info.upper, 1.5);
    }
  }
  for (const ScenarioTerm& term : p.scenarios) EXPECT_EQ(term.scenario.environment.sensors.gyro_cutoff_hz, 40.0);
  // The vehicle's own cut-off when given; 0 leaves the gyro unfiltered.
  EXPECT_EQ(SearchForFirmware(problem, 80.0).problem.scenarios[0].scenario.environment.sensors.gyro_cutoff_hz, 80.0);
  EXPECT_EQ(SearchForFirmware(problem, 0.0).problem.scenarios[0].scenario.environment.sensors.gyro_cutoff_hz, 0.0);
  // A cut-off the simulated filter cannot run at (the physics rate is 1 kHz) is said to be that.
  EXPECT_THROW((void)SearchForFirmware(problem, 900.0), std::invalid_argument);
}

TEST(FirmwareSearch, RateGainBoundsAreTheFirmwareRangeThroughExportsConversion) {
  // MC_ROLLRATE_P in [0.01, 0.5] is rate_pid.roll.kp / A_roll: the lower bound is 0.01 A_roll.
  Problem problem = Bundled("cascade_paper");
  problem.firmware = Firmware::kPx4;
  const Objective objective(SearchForFirmware(problem).problem);
  const auto& initial = std::get<CascadeParams>(objective.problem().initial);
  const double a_roll = initial.rate_roll.kp /
                        FirmwarePlan(Firmware::kPx4, initial, objective.problem().airframe).parameters[0].value;
  for (const ParameterInfo& info : objective.parameters()) {
    if (info.name == "rate_pid.roll.kp") {
      EXPECT_NEAR(info.lower, 0.01 * a_roll, 1e-9 * a_roll);
    }
  }
}

TEST(FirmwareSearch, BetaflightKeepsPositiveGainsFromRoundingToZero) {
  Problem problem = Bundled("cascade_paper");
  problem.firmware = Firmware::kBetaflight;
  const FirmwareSearch search = SearchForFirmware(problem);
  const auto& gains = std::get<CascadeParams>(search.problem.initial);
  for (const FirmwareParameter& f : FirmwareValues(Firmware::kBetaflight, gains, search.problem.airframe)) {
    if (f.unrounded > 0.0) {
      EXPECT_GE(f.value, 1.0) << f.name;
    }
    // A value the search does not move is a whole Betaflight value: the simulator flies what it will.
    if (f.name == "i_roll") {
      EXPECT_NEAR(f.unrounded, f.value, 1e-9);
    }
  }
}

TEST(FirmwareSearch, WithoutAFirmwareTheProblemIsUnchanged) {
  const Problem problem = Bundled("cascade_paper");
  const FirmwareSearch search = SearchForFirmware(problem);
  EXPECT_TRUE(search.notes.empty());
  EXPECT_EQ(search.problem.bounds.size(), problem.bounds.size());
  EXPECT_EQ(search.problem.ties, problem.ties);
}

TEST(FirmwareSearch, WhatCannotBeTunedForTheFirmwareIsOneLine) {
  Problem dclipid = Bundled("dclipid_paper");
  dclipid.firmware = Firmware::kPx4;
  try {
    (void)SearchForFirmware(dclipid);
    ADD_FAILURE() << "dclipid gains accepted for PX4";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected cascade gains"), std::string::npos) << e.what();
  }
  Problem crossed = Bundled("cascade_paper");
  crossed.firmware = Firmware::kPx4;
  std::erase_if(crossed.ties, [](const auto& t) { return t.first == "position_p.y"; });
  crossed.ties.push_back({"position_p.y", "position_p.z"});
  try {
    (void)SearchForFirmware(crossed);
    ADD_FAILURE() << "a tie against PX4's shared parameter accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tie.position_p.y: expected position_p.x (PX4 has one MPC_XY_P"),
              std::string::npos)
        << e.what();
  }
  // A heavy airframe: PX4's MPC_THR_HOVER (at most 0.8) follows from the airframe, which no gain changes.
  Problem heavy = Bundled("cascade_paper");
  heavy.firmware = Firmware::kPx4;
  double hover = 0.0;
  for (const FirmwareParameter& f :
       FirmwareValues(Firmware::kPx4, std::get<CascadeParams>(heavy.initial), heavy.airframe)) {
    if (f.name == "MPC_THR_HOVER") hover = f.value;
  }
  ASSERT_GT(hover, 0.0);
  heavy.airframe.mass_kg *= 0.85 / hover;
  try {
    (void)SearchForFirmware(heavy);
    ADD_FAILURE() << "hover thrust out of range accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("MPC_THR_HOVER"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("which no gain changes"), std::string::npos) << e.what();
  }
}

TEST(FirmwareSearch, ProblemFilesNameTheFirmwareOrTheGainsThrustFormDoes) {
  EXPECT_EQ(Bundled("cascade_px4_x500").firmware, Firmware::kPx4);            // thrust_form px4
  EXPECT_EQ(Bundled("cascade_paper_ardupilot").firmware, Firmware::kArduPilot);  // thrust_form ardupilot
  EXPECT_EQ(Bundled("cascade_paper").firmware, Firmware::kNone);
  EXPECT_EQ(Bundled("dclipid_paper").firmware, Firmware::kNone);
}

}  // namespace
}  // namespace quadtune

namespace quadtune {
namespace {

// The inverse of export's conversion: gains set from firmware values convert back to those values.
TEST(FirmwareGains, DefaultsSetAsGainsExportAsTheDefaults) {
  const Problem problem = Bundled("cascade_px4_x500");
  for (const Firmware firmware : {Firmware::kPx4, Firmware::kArduPilot, Firmware::kBetaflight}) {
    CascadeParams gains = std::get<CascadeParams>(problem.initial);
    const auto defaults = FirmwareDefaults(firmware);
    const std::vector<std::string> set = SetGainsFromFirmwareValues(firmware, gains, problem.airframe, defaults);
    EXPECT_GE(set.size(), firmware == Firmware::kBetaflight ? 9u : 20u) << FirmwareKey(firmware);
    int checked = 0;
    for (const FirmwareParameter& p : FirmwareValues(firmware, gains, problem.airframe)) {
      const auto it = defaults.find(p.name);
      const bool from_a_gain = std::any_of(set.begin(), set.end(), [&](const std::string& line) {
        return line.find(" from " + p.name + " ") != std::string::npos;
      });
      if (it == defaults.end() || !from_a_gain) continue;
      EXPECT_NEAR(std::isnan(p.unrounded) ? p.value : p.unrounded, it->second, 1e-9 * std::max(1.0, std::fabs(it->second)))
          << FirmwareKey(firmware) << " " << p.name;
      ++checked;
    }
    EXPECT_EQ(checked, static_cast<int>(set.size())) << FirmwareKey(firmware);
  }
}

}  // namespace
}  // namespace quadtune
