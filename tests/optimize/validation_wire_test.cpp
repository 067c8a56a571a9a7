// The wire format of validation cases (optimize/validation_wire): every field back to the bit.
#include "optimize/validation_wire.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

namespace quadtune {
namespace {

std::uint64_t Bits(double v) { return std::bit_cast<std::uint64_t>(v); }

void ExpectSameBits(const ValidationCase& a, const ValidationCase& b) {
  EXPECT_EQ(a.sample, b.sample);
  const auto qa = Named(a.quantities), qb = Named(b.quantities);
  ASSERT_EQ(qa.size(), qb.size());
  for (std::size_t i = 0; i < qa.size(); ++i) EXPECT_EQ(Bits(qa[i].second), Bits(qb[i].second)) << qa[i].first;
  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    const RunCost &ra = a.runs[i], &rb = b.runs[i];
    EXPECT_EQ(ra.scenario, rb.scenario);
    EXPECT_EQ(ra.spread_index, rb.spread_index);
    EXPECT_EQ(Bits(ra.cost), Bits(rb.cost));
    EXPECT_EQ(Bits(ra.overshoot_percent), Bits(rb.overshoot_percent));
    EXPECT_EQ(Bits(ra.saturated_fraction), Bits(rb.saturated_fraction));
    EXPECT_EQ(ra.diverged, rb.diverged);
  }
  EXPECT_EQ(Bits(a.cost), Bits(b.cost));
  EXPECT_EQ(a.failed, b.failed);
  EXPECT_EQ(a.why, b.why);
}

// Awkward values: NaN with a payload, ±inf, −0, the smallest subnormal, the largest double.
const double kOdd[] = {std::bit_cast<double>(std::uint64_t{0x7ff8dead0000beefu}),
                       std::numeric_limits<double>::infinity(),
                       -std::numeric_limits<double>::infinity(),
                       -0.0,
                       std::numeric_limits<double>::denorm_min(),
                       std::numeric_limits<double>::max(),
                       0.1};

TEST(ValidationWire, EveryFieldComesBackToTheBit) {
  std::vector<ValidationCase> cases;
  for (int k = 0; k < 300; ++k) {
    ValidationCase c;
    c.sample = k == 7 ? std::numeric_limits<int>::max() : -k;
    c.quantities = {.mass_factor = kOdd[k % 7],
                    .inertia_x_factor = kOdd[(k + 1) % 7],
                    .thrust_coefficient_factor = kOdd[(k + 2) % 7],
                    .motor_time_constant_s = kOdd[(k + 3) % 7],
                    .motor_delay_s = 1.0 + k};
    for (int r = 0; r < k % 5; ++r) {  // 0 to 4 runs, the first case none
      c.runs.push_back({.scenario = r == 1 ? "" : "scenario " + std::to_string(r) + std::string(1, '\0') + "é",
                        .spread_index = r - 2,
                        .cost = kOdd[(k + r) % 7],
                        .overshoot_percent = kOdd[(k + r + 4) % 7],
                        .saturated_fraction = kOdd[(k + r + 5) % 7],
                        .diverged = (k + r) % 2 == 0});
    }
    c.cost = kOdd[(k + 6) % 7];
    c.failed = k % 3 == 0;
    c.why = k % 4 == 0 ? "" : "step: overshoot " + std::to_string(k) + " %\n\"quoted\"";
    cases.push_back(std::move(c));
  }
  const std::vector<ValidationCase> back = DecodeValidationCases(EncodeValidationCases(cases));
  ASSERT_EQ(back.size(), cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(i);
    ExpectSameBits(cases[i], back[i]);
  }
  EXPECT_TRUE(std::isnan(back[0].quantities.mass_factor));
}

TEST(ValidationWire, NoCasesIsAMessageToo) {
  EXPECT_TRUE(DecodeValidationCases(EncodeValidationCases({})).empty());
}

TEST(ValidationWire, BytesItDidNotWriteAreRejected) {
  ValidationCase c;
  c.runs.push_back({.scenario = "step"});
  c.why = "step: diverged";
  const std::string bytes = EncodeValidationCases({c});
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    EXPECT_THROW((void)DecodeValidationCases(bytes.substr(0, n)), std::runtime_error) << n;  // cut short
  }
  EXPECT_THROW((void)DecodeValidationCases(bytes + "x"), std::runtime_error);  // too long
  std::string other_version = bytes;
  other_version[4] = '\x7f';
  EXPECT_THROW((void)DecodeValidationCases(other_version), std::runtime_error);
}

}  // namespace
}  // namespace quadtune
