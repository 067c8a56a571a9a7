// Whole numbers from parsed text (io/number_text.hpp WholeInt): what an int holds, and nothing that
// static_cast<int> would turn into undefined behaviour (fuzz_px4_file found a type field of 1.1e95).
#include "io/number_text.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace quadtune {
namespace {

TEST(WholeInt, IntsOnly) {
  EXPECT_EQ(WholeInt(9.0), 9);
  EXPECT_EQ(WholeInt(-0.0), 0);
  EXPECT_EQ(WholeInt(2147483647.0), std::numeric_limits<int>::max());
  EXPECT_EQ(WholeInt(-2147483648.0), std::numeric_limits<int>::min());
  EXPECT_EQ(WholeInt(2147483648.0), std::nullopt);
  EXPECT_EQ(WholeInt(-2147483649.0), std::nullopt);
  EXPECT_EQ(WholeInt(1.11111e95), std::nullopt);
  EXPECT_EQ(WholeInt(2.5), std::nullopt);
  EXPECT_EQ(WholeInt(NAN), std::nullopt);
  EXPECT_EQ(WholeInt(INFINITY), std::nullopt);
  EXPECT_EQ(WholeInt(-INFINITY), std::nullopt);
}

}  // namespace
}  // namespace quadtune
