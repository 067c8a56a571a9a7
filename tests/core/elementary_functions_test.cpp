// core/elementary_functions.hpp: the controllers' Atan2 against libm.
#include "core/elementary_functions.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "core/random.hpp"

namespace quadtune {
namespace {

// Distance in units in the last place between two finite doubles of any sign.
std::int64_t UlpDistance(double a, double b) {
  auto ordered = [](double d) {
    std::int64_t i;
    std::memcpy(&i, &d, sizeof i);
    return i < 0 ? std::numeric_limits<std::int64_t>::min() - i : i;
  };
  const std::int64_t d = ordered(a) - ordered(b);
  return d < 0 ? -d : d;
}

TEST(Atan2, WithinTwoUlpOfLibmInEveryOctantAndAcrossMagnitudes) {
  Random random(7);
  std::int64_t worst = 0;
  for (int k = 0; k < 2'000'000; ++k) {
    double y = random.Uniform(-1.0, 1.0), x = random.Uniform(-1.0, 1.0);
    if (k % 2 == 1) {  // ratios from 1e-26 to 1e26
      y *= std::exp(random.Uniform(-30.0, 30.0));
      x *= std::exp(random.Uniform(-30.0, 30.0));
    }
    if (k % 7 == 0) x = std::copysign(0.66 * std::abs(y) * (1.0 + 1e-3 * random.Uniform(-1.0, 1.0)), x);  // the reduction switch
    worst = std::max(worst, UlpDistance(Atan2(y, x), std::atan2(y, x)));
  }
  EXPECT_LE(worst, 2);
}

TEST(Atan2, RecoversAnglesFromTheirSineAndCosine) {
  for (double angle = -M_PI + 1e-3; angle < M_PI; angle += 1e-3) {
    EXPECT_NEAR(Atan2(std::sin(angle), std::cos(angle)), angle, 4e-16 * std::max(1.0, std::abs(angle)));
    EXPECT_NEAR(Atan2(3.0 * std::sin(angle), 3.0 * std::cos(angle)), angle, 4e-16 * std::max(1.0, std::abs(angle)));
  }
}

TEST(Atan2, AxesInfinitiesAndNanAreLibms) {
  const double inf = std::numeric_limits<double>::infinity();
  const double values[] = {0.0, -0.0, 1.0, -1.0, 1e-300, -1e300, inf, -inf};
  for (double y : values) {
    for (double x : values) {
      const double ours = Atan2(y, x), libm = std::atan2(y, x);
      EXPECT_EQ(ours, libm) << "y " << y << " x " << x;
      EXPECT_EQ(std::signbit(ours), std::signbit(libm)) << "y " << y << " x " << x;
    }
  }
  EXPECT_TRUE(std::isnan(Atan2(std::nan(""), 1.0)));
  EXPECT_TRUE(std::isnan(Atan2(1.0, std::nan(""))));
}

TEST(Tanh, WithinTwoUlpOfLibmFromTinyToSaturated) {
  Random random(11);
  std::int64_t worst = 0;
  for (int k = 0; k < 2'000'000; ++k) {
    const double x = k % 2 == 1 ? random.Uniform(-25.0, 25.0)
                                : random.Uniform(-1.0, 1.0) * std::exp(random.Uniform(-40.0, 1.0));  // around the 0.625 switch too
    worst = std::max(worst, UlpDistance(Tanh(x), std::tanh(x)));
  }
  EXPECT_LE(worst, 2);
}

TEST(Tanh, IsOddBoundedAndLibmsAtTheEnds) {
  for (double x = 0.0; x < 30.0; x += 1e-3) {
    EXPECT_EQ(Tanh(-x), -Tanh(x));
    EXPECT_LE(std::abs(Tanh(x)), 1.0);
  }
  const double inf = std::numeric_limits<double>::infinity();
  for (double x : {0.0, -0.0, 22.0, -40.0, inf, -inf}) {
    EXPECT_EQ(Tanh(x), std::tanh(x)) << x;
    EXPECT_EQ(std::signbit(Tanh(x)), std::signbit(std::tanh(x))) << x;
  }
  EXPECT_TRUE(std::isnan(Tanh(std::nan(""))));
}

// The lane form gives Tanh's bits for every value, on both of its branches, at the switch, tiny, ±0,
// saturated, infinite and NaN.
TEST(Tanh, LanesGiveTanhsBits) {
  Random random(12);
  constexpr int kN = 8;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> values = {0.0, -0.0, 1e-10, -1e-10, 1e-9, 0.625, -0.625, std::nextafter(0.625, 0.0), 22.0, -30.0,
                                inf, -inf, std::nan("")};
  for (int k = 0; k < 200'000; ++k) {
    values.push_back(k % 2 == 1 ? random.Uniform(-3.0, 3.0) : random.Uniform(-1.0, 1.0) * std::exp(random.Uniform(-30.0, 0.0)));
  }
  while (values.size() % kN != 0) values.push_back(0.3);
  for (std::size_t first = 0; first < values.size(); first += kN) {
    double out[kN];
    TanhLanes<kN>(&values[first], out);
    for (int i = 0; i < kN; ++i) {
      const double x = values[first + static_cast<std::size_t>(i)], expected = Tanh(x);
      ASSERT_TRUE(std::memcmp(&out[i], &expected, sizeof expected) == 0 || (std::isnan(out[i]) && std::isnan(expected)))
          << "x " << x << ": lanes " << out[i] << ", Tanh " << expected;
    }
  }
}

}  // namespace
}  // namespace quadtune
