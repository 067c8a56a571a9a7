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
  ASSERT_EQ(a.quantities.size(), b.quantities.size());
  for (std::size_t i = 0; i < a.quantities.size(); ++i) EXPECT_EQ(Bits(a.quantities[i]), Bits(b.quantities[i])) << i;
  ASSERT_EQ(a.margins.size(), b.margins.size());
  for (std::size_t i = 0; i < a.margins.size(); ++i) {
    const CaseMargin &ma = a.margins[i], &mb = b.margins[i];
    EXPECT_EQ(ma.loop, mb.loop);
    EXPECT_EQ(ma.valid, mb.valid);
    EXPECT_EQ(Bits(ma.gain_margin_db), Bits(mb.gain_margin_db));
    EXPECT_EQ(Bits(ma.phase_margin_deg), Bits(mb.phase_margin_deg));
    EXPECT_EQ(Bits(ma.peak_sensitivity_db), Bits(mb.peak_sensitivity_db));
  }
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
    for (int q = 0; q < k % 13; ++q) c.quantities.push_back(q == 0 ? kOdd[k % 7] : kOdd[(k + q) % 7] + q);
    for (int m = 0; m < k % 4; ++m) {  // 0 to 3 loops
      c.margins.push_back({.loop = {.kind = m == 2 ? LoopId::Kind::kPosition : LoopId::Kind::kRate, .axis = m},
                           .valid = (k + m) % 3 != 0,
                           .gain_margin_db = kOdd[(k + m) % 7],
                           .phase_margin_deg = kOdd[(k + m + 1) % 7],
                           .peak_sensitivity_db = kOdd[(k + m + 2) % 7]});
    }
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
  EXPECT_TRUE(back[13].quantities.empty());          // 13 % 13 = 0 quantities
  EXPECT_TRUE(std::isnan(back[14].quantities[0]));  // kOdd[14 % 7]: the NaN with a payload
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
