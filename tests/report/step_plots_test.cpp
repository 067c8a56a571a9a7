// The inner-loop step figure's layout (no gnuplot needed): roll, pitch, yaw in three columns over their
// motor commands; one run marked, several overlaid with their figures in the key.
#include <gtest/gtest.h>

#include "report/step_plots.hpp"
#include "tests/core/paper_airframe.hpp"

namespace quadtune {
namespace {

LabelledInnerLoopSteps Steps(const std::string& label, const CascadeParams& p, InnerLoop loop) {
  LabelledInnerLoopSteps run{.label = label};
  for (int axis = 0; axis < 3; ++axis) {
    run.axes[axis] = InnerLoopStep(test::GoldenAirframe(), p, InnerLoopStepOptions::For(loop, axis));
  }
  return run;
}

TEST(InnerLoopStepFigure, OneRunIsMarkedAndHasItsMotorPanels) {
  const PlotFigure f = InnerLoopStepFigure({Steps("cascade", CascadeParams{}, InnerLoop::kRate)}, "rate steps");
  EXPECT_EQ(f.columns, 3);
  ASSERT_EQ(f.panels.size(), 6u);
  for (int axis = 0; axis < 3; ++axis) {
    const PlotPanel& response = f.panels[axis];
    EXPECT_NE(response.y_label.find(BodyAxisName(axis)), std::string::npos);
    EXPECT_TRUE(response.curves.front().dashed);  // the setpoint
    EXPECT_EQ(response.curves.back().label, "cascade");
    // 10 %, 90 %, the peak (the bundled rate loops overshoot ≈ 4.5 %), settled; the figures in the labels.
    ASSERT_EQ(response.markers.size(), 4u);
    const InnerLoopStepResponse step = InnerLoopStep(test::GoldenAirframe(), CascadeParams{},
                                                     InnerLoopStepOptions::For(InnerLoop::kRate, axis));
    EXPECT_EQ(response.markers[0].label, "10 %");
    EXPECT_EQ(response.markers[0].x, step.rise_start_s);
    EXPECT_EQ(response.markers[1].label.rfind("90 %: rise 0.0", 0), 0u) << response.markers[1].label;
    EXPECT_EQ(response.markers[2].x, step.peak_time_s);
    EXPECT_EQ(response.markers[2].label.rfind("peak: overshoot 4.", 0), 0u) << response.markers[2].label;
    EXPECT_EQ(response.markers[3].x, 0.1 + step.metrics.settling_time_s);
    const PlotPanel& motors = f.panels[3 + axis];
    ASSERT_EQ(motors.curves.size(), 2u + 4u);  // the two limits, four motors
    EXPECT_EQ(motors.curves[0].y, (std::vector<double>{1.0, 1.0}));
    ASSERT_TRUE(motors.y_range);
    for (std::size_t c = 2; c < motors.curves.size(); ++c) {
      for (const double v : motors.curves[c].y) {
        EXPECT_GT(v, motors.y_range->first);
        EXPECT_LT(v, motors.y_range->second);
      }
    }
  }
}

TEST(InnerLoopStepFigure, SeveralRunsOverlayWithoutMarkers) {
  CascadeParams slow;
  slow.attitude_p_1_s *= 0.5;
  const PlotFigure f = InnerLoopStepFigure(
      {Steps("initial", slow, InnerLoop::kAttitude), Steps("tuned", CascadeParams{}, InnerLoop::kAttitude)}, "attitude");
  ASSERT_EQ(f.panels.size(), 6u);
  EXPECT_TRUE(f.panels[0].markers.empty());
  EXPECT_EQ(f.panels[0].curves.size(), 1u + 2u + 2u);      // setpoint, band, two runs
  EXPECT_EQ(f.panels[3].curves.size(), 2u + 2u * 4u);      // limits, two runs' motors
  EXPECT_EQ(f.panels[0].curves[3].label.rfind("initial: rise ", 0), 0u) << f.panels[0].curves[3].label;
  EXPECT_THROW((void)InnerLoopStepFigure({}, "none"), std::invalid_argument);
  EXPECT_THROW((void)InnerLoopStepFigure({Steps("a", slow, InnerLoop::kAttitude), Steps("b", slow, InnerLoop::kRate)}, "mixed"),
               std::invalid_argument);
}

}  // namespace
}  // namespace quadtune
