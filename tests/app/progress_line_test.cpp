#include "app/progress_line.hpp"

#include <sstream>

#include <gtest/gtest.h>

namespace quadtune::app {
namespace {

TunerOptions TwoStages() {
  TunerOptions o;
  o.global.max_evaluations = 10;
  o.local.max_evaluations = 5;
  return o;
}

TEST(SearchProgressLine, DrawsNothingWhenNotEnabled) {
  std::ostringstream err;
  const TunerOptions options = TwoStages();
  SearchProgressLine line(err, false, options);
  line.Update({.stage = "global", .evaluations = 3, .max_evaluations = 10, .best_cost = 2.5, .elapsed_s = 0.1});
  line.Finish();
  EXPECT_EQ(err.str(), "");
}

TEST(SearchProgressLine, NamesTheStageItsAlgorithmTheCountAndTheBestAndEndsWithOneNewline) {
  std::ostringstream err;
  const TunerOptions options = TwoStages();
  SearchProgressLine line(err, true, options, "tuning pid:");
  line.Update({.stage = "global", .evaluations = 10, .max_evaluations = 10, .best_cost = 2.5, .elapsed_s = 0.1});
  line.Update({.stage = "local", .evaluations = 5, .max_evaluations = 5, .best_cost = 1.25, .elapsed_s = 0.1}, true);
  line.Finish();
  line.Finish();  // a second Finish adds nothing
  const std::string text = err.str();
  EXPECT_EQ(text.rfind("\rtuning pid: global GN_DIRECT_L  10/10 evaluations  best 2.5  ", 0), 0u) << text;
  const std::size_t second = text.find("\rtuning pid: local LN_BOBYQA  5/5 evaluations  best 1.25  ");
  ASSERT_NE(second, std::string::npos) << text;
  // The last evaluation of both stages is the whole plan (1 + 10 + 5): nothing is left.
  EXPECT_NE(text.find("~0 s left  (stopping)", second), std::string::npos) << text;
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(text.find('\n'), text.size() - 1);
}

TEST(SearchProgressLine, AShorterLineBlanksWhatTheLongerOneLeft) {
  std::ostringstream err;
  const TunerOptions options = TwoStages();
  SearchProgressLine line(err, true, options);
  line.Update({.stage = "global", .evaluations = 10, .max_evaluations = 10, .best_cost = 123456.5, .elapsed_s = 0});
  const std::size_t first = err.str().size() - 1;  // without the '\r'
  line.Update({.stage = "local", .evaluations = 5, .max_evaluations = 5, .best_cost = 1, .elapsed_s = 0});
  EXPECT_EQ(err.str().size() - first - 2, first) << err.str();  // the second '\r' and line: as wide as the first
}

TEST(DurationText, SecondsBelowAMinuteThenMinutesAndSeconds) {
  EXPECT_EQ(DurationText(12.4), "12 s");
  EXPECT_EQ(DurationText(185.0), "3:05 min");
}

}  // namespace
}  // namespace quadtune::app
