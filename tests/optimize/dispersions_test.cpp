// The dispersions of `quadtune validate` (optimize/dispersions): each marginal is the distribution it
// claims (moments and range over many cases), correlations are those of the copula, a quantity's draws do
// not move when others are added, and a drawn case changes the vehicle as the physics says (a CoG offset
// tilts an equal-thrust hover by 4·d·T/J_y).
#include "optimize/dispersions.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

#include "core/plant.hpp"
#include "io/airframe_file.hpp"
#include "tests/test_data.hpp"

namespace quadtune {
namespace {

Airframe PaperAirframe() { return ReadAirframeFile(test::SourceDir() / "configs/airframes/paper_table1.yaml").airframe; }

DispersedQuantity Uniform(DispersedKind kind, double lo, double hi) {
  DispersedQuantity q;
  q.kind = kind, q.lower = lo, q.upper = hi;
  return q;
}
DispersedQuantity Normal(DispersedKind kind, double mean, double sigma, double lo = -INFINITY, double hi = INFINITY) {
  DispersedQuantity q;
  q.kind = kind, q.distribution = DispersedQuantity::Distribution::kNormal;
  q.mean = mean, q.sigma = sigma, q.lower = lo, q.upper = hi;
  return q;
}

struct Moments {
  double mean = 0.0, sd = 0.0, lo = INFINITY, hi = -INFINITY;
};
// Mean, standard deviation and range of quantity i over `n` cases.
Moments MomentsOf(const Dispersions& d, std::size_t i, int n) {
  Moments m;
  double sum = 0.0, sum2 = 0.0;
  for (int k = 0; k < n; ++k) {
    const double v = DrawCase(d, 7, k)[i];
    sum += v, sum2 += v * v;
    m.lo = std::min(m.lo, v), m.hi = std::max(m.hi, v);
  }
  m.mean = sum / n;
  m.sd = std::sqrt(sum2 / n - m.mean * m.mean);
  return m;
}

double Correlation(const Dispersions& d, std::size_t i, std::size_t j, int n) {
  double si = 0, sj = 0, sii = 0, sjj = 0, sij = 0;
  for (int k = 0; k < n; ++k) {
    const std::vector<double> v = DrawCase(d, 7, k);
    si += v[i], sj += v[j], sii += v[i] * v[i], sjj += v[j] * v[j], sij += v[i] * v[j];
  }
  const double ci = sii / n - (si / n) * (si / n), cj = sjj / n - (sj / n) * (sj / n);
  return (sij / n - (si / n) * (sj / n)) / std::sqrt(ci * cj);
}

constexpr int kCases = 20000;

TEST(Dispersions, EachMarginalIsTheDistributionItNames) {
  const Airframe a = PaperAirframe();
  Dispersions d;
  d.quantities = {Uniform(DispersedKind::kBatterySag, 0.0, 0.2), Normal(DispersedKind::kMassFactor, 1.0, 0.05),
                  Normal(DispersedKind::kInertiaFactor, 1.0, 0.1, 0.9, 1.1)};
  d.Validate(a);
  d = d.Resolved(a, 1.0);
  // Uniform on [0, 0.2]: mean 0.1, σ 0.2/√12; the mean's standard error is σ/√n, bounds at 4 of them.
  const Moments u = MomentsOf(d, 0, kCases);
  EXPECT_NEAR(u.mean, 0.1, 4.0 * 0.0577 / std::sqrt(kCases));
  EXPECT_NEAR(u.sd, 0.2 / std::sqrt(12.0), 0.002);
  EXPECT_GE(u.lo, 0.0);
  EXPECT_LE(u.hi, 0.2);
  EXPECT_LT(u.lo, 0.001);
  EXPECT_GT(u.hi, 0.199);
  const Moments n = MomentsOf(d, 1, kCases);
  EXPECT_NEAR(n.mean, 1.0, 4.0 * 0.05 / std::sqrt(kCases));
  EXPECT_NEAR(n.sd, 0.05, 0.001);
  // A normal truncated at ±1σ: σ_t = σ·sqrt(1 − 2φ(1)/(2Φ(1) − 1)) = 0.5379σ, and nothing outside.
  const Moments t = MomentsOf(d, 2, kCases);
  EXPECT_NEAR(t.mean, 1.0, 4.0 * 0.054 / std::sqrt(kCases));
  const double phi1 = std::exp(-0.5) / std::sqrt(2.0 * std::numbers::pi), Phi1 = 0.5 * std::erfc(-1.0 / std::sqrt(2.0));
  EXPECT_NEAR(t.sd, 0.1 * std::sqrt(1.0 - 2.0 * phi1 / (2.0 * Phi1 - 1.0)), 0.001);
  EXPECT_GE(t.lo, 0.9);
  EXPECT_LE(t.hi, 1.1);
}

TEST(Dispersions, CorrelationsAreTheCopulas) {
  const Airframe a = PaperAirframe();
  Dispersions d;
  d.quantities = {Normal(DispersedKind::kMassFactor, 1.0, 0.05), Normal(DispersedKind::kInertiaFactor, 1.0, 0.08),
                  Uniform(DispersedKind::kCogX, -0.01, 0.01), Uniform(DispersedKind::kCogY, -0.01, 0.01)};
  d.correlations = {{.a = DispersedKind::kMassFactor, .b = DispersedKind::kInertiaFactor, .rho = 0.7},
                    {.a = DispersedKind::kCogX, .b = DispersedKind::kCogY, .rho = -0.5}};
  d.Validate(a);
  d = d.Resolved(a, 1.0);
  // Normals keep ρ (standard error (1 − ρ²)/√n ≈ 0.0036); uniforms get Pearson (6/π)·asin(ρ/2).
  EXPECT_NEAR(Correlation(d, 0, 1, kCases), 0.7, 0.015);
  EXPECT_NEAR(Correlation(d, 2, 3, kCases), 6.0 / std::numbers::pi * std::asin(-0.25), 0.02);
  EXPECT_NEAR(Correlation(d, 0, 2, kCases), 0.0, 0.03);  // no correlation asked: none
}

TEST(Dispersions, AQuantityKeepsItsDrawsWhenOthersAreAddedAndACaseIsItsSeedsAndIndexAlone) {
  const Airframe a = PaperAirframe();
  Dispersions one, three;
  one.quantities = {Uniform(DispersedKind::kLatency, 0.0, 0.003)};
  three.quantities = {Uniform(DispersedKind::kMassFactor, 0.9, 1.1), Uniform(DispersedKind::kLatency, 0.0, 0.003),
                      Normal(DispersedKind::kWindFactor, 1.0, 0.2, 0.0, 2.0)};
  for (int k : {0, 1, 17, 999}) {
    EXPECT_EQ(DrawCase(one, 3, k)[0], DrawCase(three, 3, k)[1]);
    EXPECT_EQ(DrawCase(three, 3, k), DrawCase(three, 3, k));
    EXPECT_NE(DrawCase(three, 3, k), DrawCase(three, 4, k));
  }
}

TEST(Dispersions, WidenScalesTheWidthsAboutTheirMiddleWithinThePhysicalRange) {
  const Airframe a = PaperAirframe();
  Dispersions d;
  d.quantities = {Uniform(DispersedKind::kMassFactor, 0.9, 1.1), Normal(DispersedKind::kWindFactor, 1.0, 0.2),
                  Uniform(DispersedKind::kBatterySag, 0.0, 0.6)};
  const Dispersions w = d.Resolved(a, 2.0);
  EXPECT_DOUBLE_EQ(w.quantities[0].lower, 0.8);
  EXPECT_DOUBLE_EQ(w.quantities[0].upper, 1.2);
  EXPECT_DOUBLE_EQ(w.quantities[1].sigma, 0.4);
  EXPECT_EQ(w.quantities[1].lower, 0.0);  // a wind factor cannot be negative
  EXPECT_EQ(w.quantities[2].lower, 0.0);
  EXPECT_DOUBLE_EQ(w.quantities[2].upper, 0.9);  // sag [−0.3, 0.9] clipped to its range [0, 0.9]
}

TEST(Dispersions, IdentifiedIntervalsGiveTheRangeOrTheNormal) {
  Airframe a = PaperAirframe();
  a.motor.time_constant_s = 0.02;
  a.motor.time_constant_ci95_s = Interval{.lo = 0.018, .hi = 0.022};
  DispersedQuantity q;
  q.kind = DispersedKind::kMotorTimeConstant, q.from_identified = true;
  Dispersions d;
  d.quantities = {q};
  d.Validate(a);
  const Dispersions u = d.Resolved(a, 1.0);
  EXPECT_EQ(u.quantities[0].lower, 0.018);
  EXPECT_EQ(u.quantities[0].upper, 0.022);
  d.quantities[0].distribution = DispersedQuantity::Distribution::kNormal;
  const Dispersions n = d.Resolved(a, 1.0);
  EXPECT_DOUBLE_EQ(n.quantities[0].mean, 0.02);
  EXPECT_DOUBLE_EQ(n.quantities[0].sigma, 0.002 / 1.96);
  a.motor.time_constant_ci95_s.reset();
  EXPECT_THROW(d.Validate(a), std::invalid_argument);
}

TEST(Dispersions, BadDispersionsAreRefusedNamingTheQuantity) {
  const Airframe a = PaperAirframe();
  auto message = [&](const Dispersions& d) {
    try {
      d.Validate(a);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  Dispersions twice;
  twice.quantities = {Uniform(DispersedKind::kMassFactor, 0.9, 1.1), Uniform(DispersedKind::kMassFactor, 0.9, 1.0)};
  EXPECT_EQ(message(twice), "validation.mass_factor: expected each quantity once, found it twice");
  Dispersions outside;
  outside.quantities = {Uniform(DispersedKind::kCogX, -0.2, 0.2)};  // hubs at 0.2 m: the CoG may move 0.1 m
  EXPECT_EQ(message(outside), "validation.cog_x_m: expected a range inside [-0.1, 0.1] m, found [-0.2, 0.2]");
  Dispersions no_sigma;
  no_sigma.quantities = {Normal(DispersedKind::kLatency, 0.0, 0.0)};
  EXPECT_EQ(message(no_sigma), "validation.latency_s.sigma: expected a value > 0");
  // σ = 1e308 cut to [0.05, 20] would make every draw the mean (Φ(±1e-308) both round to 0.5).
  Dispersions huge_sigma;
  huge_sigma.quantities = {Normal(DispersedKind::kMassFactor, 1.0, 1e308)};
  EXPECT_EQ(message(huge_sigma), "validation.mass_factor.sigma: expected a value up to the width of its range [0.05, 20] "
                                 "(wider is nearly uniform: use distribution: uniform), found 1e+308");
  Dispersions inconsistent;
  inconsistent.quantities = {Uniform(DispersedKind::kMassFactor, 0.9, 1.1), Uniform(DispersedKind::kInertiaFactor, 0.9, 1.1),
                             Uniform(DispersedKind::kWindFactor, 0.5, 1.5)};
  inconsistent.correlations = {{DispersedKind::kMassFactor, DispersedKind::kInertiaFactor, 0.9},
                               {DispersedKind::kInertiaFactor, DispersedKind::kWindFactor, 0.9},
                               {DispersedKind::kMassFactor, DispersedKind::kWindFactor, -0.9}};
  EXPECT_TRUE(message(inconsistent).starts_with("validation.correlations: expected correlations that can hold together"));
  Dispersions undispersed;
  undispersed.quantities = {Uniform(DispersedKind::kMassFactor, 0.9, 1.1)};
  undispersed.correlations = {{DispersedKind::kMassFactor, DispersedKind::kLatency, 0.5}};
  EXPECT_EQ(message(undispersed),
            "validation.correlations.mass_factor.latency_s: expected dispersed quantities, found latency_s not dispersed");
}

TEST(Dispersions, ACaseChangesTheVehicleAsEachQuantitySays) {
  Airframe a = PaperAirframe();
  a.motor.time_constant_s = 0.02, a.motor.time_constant_fall_s = 0.04;
  Dispersions d;
  d.quantities = {Uniform(DispersedKind::kMassFactor, 1.1, 1.1), Uniform(DispersedKind::kMotorTimeConstant, 0.03, 0.03),
                  Uniform(DispersedKind::kCogX, 0.01, 0.01), Uniform(DispersedKind::kBatterySag, 0.1, 0.1),
                  Uniform(DispersedKind::kGyroNoise, 0.02, 0.02), Uniform(DispersedKind::kLatency, 0.002, 0.002),
                  Uniform(DispersedKind::kWindFactor, 1.5, 1.5)};
  const std::vector<double> v = DrawCase(d, 1, 5);
  const GivenCase c = MakeCase(d, v, a, 1, 5);
  EXPECT_DOUBLE_EQ(c.airframe.mass_kg, 2.2);
  EXPECT_DOUBLE_EQ(c.airframe.motor.time_constant_s, 0.03);
  EXPECT_DOUBLE_EQ(c.airframe.motor.time_constant_fall_s, 0.06);  // the fall/rise ratio kept
  EXPECT_DOUBLE_EQ(c.airframe.motor.speed_max_rad_s, 0.9 * a.motor.speed_max_rad_s);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(c.airframe.rotors[i].position_B_m.x(), a.rotors[i].position_B_m.x() - 0.01);
    EXPECT_EQ(c.airframe.rotors[i].position_B_m.y(), a.rotors[i].position_B_m.y());
  }
  EXPECT_EQ(c.world.extra_gyro_noise_rad_s, 0.02);
  EXPECT_EQ(c.world.extra_latency_s, 0.002);
  EXPECT_EQ(c.world.wind_factor, 1.5);
  ASSERT_TRUE(c.world.environment_seed.has_value());
  EXPECT_NE(*c.world.environment_seed, *MakeCase(d, v, a, 1, 6).world.environment_seed);
}

TEST(Dispersions, ACentreOfGravityForwardPitchesAnEqualThrustHoverNoseDownBy4dTOverJy) {
  // Equal rotor speeds hold the weight, T = m g / 4 each; with the CoG d ahead of the hubs' centre the
  // thrusts act behind it: τ_y = −Σ x_i T = 4 d T (FLU: +y pitches the nose down), q̇ = 4 d T / J_y.
  const Airframe nominal = PaperAirframe();
  Dispersions d;
  const double d_m = 0.01;
  d.quantities = {Uniform(DispersedKind::kCogX, d_m, d_m)};
  const Airframe shifted = MakeCase(d, DrawCase(d, 1, 0), nominal, 1, 0).airframe;
  const double step_s = 1e-4;
  Plant plant(shifted, step_s);
  plant.ResetToHover(Eigen::Vector3d::Zero());
  const Eigen::Vector4d hover = plant.state().rotor_speed_rad_s;
  plant.Step(hover);
  const double thrust_N = nominal.mass_kg * nominal.gravity_m_s2 / 4.0;
  const double expected = 4.0 * d_m * thrust_N / nominal.inertia_kg_m2.y() * step_s;
  EXPECT_NEAR(plant.state().rate_B_rad_s.y(), expected, 1e-3 * expected);
  EXPECT_NEAR(plant.state().rate_B_rad_s.x(), 0.0, 1e-9);
  Plant centred(nominal, step_s);
  centred.ResetToHover(Eigen::Vector3d::Zero());
  centred.Step(hover);
  EXPECT_NEAR(centred.state().rate_B_rad_s.y(), 0.0, 1e-12);
}

}  // namespace
}  // namespace quadtune
