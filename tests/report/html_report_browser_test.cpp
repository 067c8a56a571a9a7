// report.html in a real browser (tests/report/browser.hpp): it loads without a console message, and each
// figure draws — with the proof that each check can fail: a page that logs an error, fails a load or
// throws is caught, and an empty SVG is found blank.
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "io/output_file.hpp"
#include "report/html_report.hpp"
#include "report/plot.hpp"
#include "tests/report/browser.hpp"

namespace quadtune {
namespace {

// A folder of its own per test, removed at the end.
class Folder {
 public:
  Folder() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("quadtune-html-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~Folder() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  Folder(const Folder&) = delete;
  Folder& operator=(const Folder&) = delete;
  [[nodiscard]] std::filesystem::path Write(const std::string& name, const std::string& text) const {
    std::ofstream(path_ / name, std::ios::binary) << text;
    return path_ / name;
  }
  [[nodiscard]] std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// A plotted polyline with axes, drawn by hand (what gnuplot draws, without gnuplot).
std::string HandwrittenPlot() {
  std::string points;
  for (int i = 0; i <= 100; ++i) {
    points += std::to_string(40 + 7 * i) + "," + std::to_string(static_cast<int>(200 - 150 * std::sin(i / 10.0))) + " ";
  }
  return "<svg width=\"800\" height=\"400\" viewBox=\"0 0 800 400\" xmlns=\"http://www.w3.org/2000/svg\">"
         "<path stroke=\"black\" fill=\"none\" d=\"M40,20 L40,380 L760,380\"/>"
         "<polyline stroke=\"rgb(148,0,211)\" stroke-width=\"2\" fill=\"none\" points=\"" +
         points +
         "\"/>"
         "<text x=\"400\" y=\"398\" font-size=\"12\">time t [s]</text></svg>";
}

// The failures `check` reports, captured instead of failing this test.
template <typename Check>
std::vector<std::string> FailuresOf(Check check) {
  ::testing::TestPartResultArray results;
  {
    const ::testing::ScopedFakeTestPartResultReporter reporter(
        ::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD, &results);
    check();
  }
  std::vector<std::string> messages;
  for (int i = 0; i < results.size(); ++i) messages.emplace_back(results.GetTestPartResult(i).message());
  return messages;
}

bool OnPath(const std::string& program) {
  return std::system(("command -v " + program + " > /dev/null 2>&1").c_str()) == 0;
}

std::filesystem::path WriteReport(const Folder& folder, const HtmlReport& report) {
  return folder.Write("report.html", report.Render());
}

TEST(HtmlReportBrowser, ConsoleMessagesFailedLoadsAndScriptErrorsAreCaught) {
  QUADTUNE_REQUIRE_BROWSER();
  const Folder folder;
  // Chromium logs every console method at the same level, and a failed load not at all: the harness
  // must see all three kinds.
  const auto page = test::LoadInBrowser(folder.Write("bad.html", R"html(<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>bad</title></head><body><p>text</p>
<img src="missing.png" alt="">
<script>console.error("boom from the page"); undefinedFunction();</script>
</body></html>
)html"));
  ASSERT_EQ(page.error, "");
  const auto has = [&](const std::string& needle) {
    for (const auto& m : page.console_messages) {
      if (m.find(needle) != std::string::npos) return true;
    }
    return false;
  };
  EXPECT_TRUE(has("boom from the page"));
  EXPECT_TRUE(has("undefinedFunction is not defined"));
  EXPECT_TRUE(has("failed to load: <img src=\"missing.png\""));
  const auto failures = FailuresOf([&] { test::ExpectReadable(page); });
  ASSERT_EQ(failures.size(), 3u);
  EXPECT_NE(failures[0].find("console: boom from the page"), std::string::npos) << failures[0];
}

TEST(HtmlReportBrowser, AFetchOutsideTheReportIsCaughtAndNothingReachesTheNetwork) {
  QUADTUNE_REQUIRE_BROWSER();
  const Folder folder;
  // A report whose markup was tampered with after Render(): its Content-Security-Policy blocks the
  // image, and the block is a console message.
  HtmlReport report("t");
  report.AddParagraph("MARK");
  std::string html = report.Render();
  html.replace(html.find("<p>MARK</p>"), 11, "<img src=\"http://203.0.113.1/x.png\" alt=\"\">");
  const auto page = test::LoadInBrowser(folder.Write("report.html", html));
  ASSERT_EQ(page.error, "");
  ASSERT_FALSE(page.console_messages.empty());
  EXPECT_NE(page.console_messages.front().find("203.0.113.1"), std::string::npos) << page.console_messages.front();
}

TEST(HtmlReportBrowser, HandwrittenPlotShowsAndAnEmptySvgIsFoundBlank) {
  QUADTUNE_REQUIRE_BROWSER();
  const Folder folder;
  HtmlReport report("Blank check", "quadtune test");
  report.AddSection("Figures");
  report.AddFigure("a plotted polyline", HandwrittenPlot());
  report.AddFigure("an empty SVG", R"(<svg viewBox="0 0 800 400" xmlns="http://www.w3.org/2000/svg"></svg>)");
  report.AddFigure("an SVG that draws nothing visible",
                   R"(<svg width="800" height="400" xmlns="http://www.w3.org/2000/svg"><rect width="800" height="400" )"
                   R"(fill="white"/><path d="M0,0" stroke="none"/></svg>)");
  const auto page = test::LoadInBrowser(WriteReport(folder, report));
  ASSERT_EQ(page.error, "");
  EXPECT_TRUE(page.console_messages.empty()) << page.console_messages.front();
  ASSERT_EQ(page.figures.size(), 3u);
  for (const auto& box : page.figures) {
    // Scaled to the page width (1000 px window, 60rem column less padding), 2:1 as the viewBox.
    EXPECT_GT(box.width_px, 800);
    EXPECT_NEAR(box.height_px, box.width_px / 2, 2);
  }
  EXPECT_EQ(test::BlankFigure(page, 0), "");
  EXPECT_NE(test::BlankFigure(page, 1).find("figure 2 ("), std::string::npos) << test::BlankFigure(page, 1);
  EXPECT_NE(test::BlankFigure(page, 2).find("is blank"), std::string::npos) << test::BlankFigure(page, 2);
  const test::Ink ink = test::InkIn(page.screenshot, page.figures[0]);
  EXPECT_GE(ink.colours, 3u);  // background, black axes, purple curve (and their anti-aliasing)
  const auto failures = FailuresOf([&] { test::ExpectReadable(page, 3); });
  ASSERT_EQ(failures.size(), 2u);  // figures 2 and 3, not 1
  EXPECT_NE(failures[0].find("figure 2 ("), std::string::npos) << failures[0];
  EXPECT_NE(failures[1].find("figure 3 ("), std::string::npos) << failures[1];
  // The page was shot whole: the last figure lies inside the screenshot.
  EXPECT_GE(page.screenshot.height_px, page.figures[2].y_px + page.figures[2].height_px);
}

TEST(HtmlReportBrowser, GnuplotFiguresOfTheProjectShowInAReport) {
  QUADTUNE_REQUIRE_BROWSER();
  if (!OnPath("gnuplot")) GTEST_SKIP() << "gnuplot not on PATH (Debian package gnuplot-nox)";
  const Folder folder;
  // Drawn as the commands draw them (PlotPanels into an .svg), two stacked panels and a dashed setpoint.
  PlotFigure figure{.title = "Step response", .width_px = 1000, .height_px = 600};
  PlotPanel panel{.x_label = "time t [s]", .y_label = "position x [m]"};
  PlotCurve setpoint{.label = "x_sp", .dashed = true}, response{.label = "x"};
  for (int i = 0; i <= 200; ++i) {
    const double t_s = 0.01 * i;
    setpoint.x.push_back(t_s);
    setpoint.y.push_back(t_s < 0.2 ? 0.0 : 1.0);
    response.x.push_back(t_s);
    response.y.push_back(t_s < 0.2 ? 0.0 : 1.0 - std::exp(-(t_s - 0.2) / 0.15));
  }
  panel.curves = {setpoint, response};
  figure.panels = {panel, panel};
  for (const char* name : {"step.svg", "step2.svg"}) {
    OutputFile svg(folder / name, false);
    PlotPanels(figure, svg);
    svg.Commit();
  }
  HtmlReport report("Tune report", "quadtune tune configs/problems/example.yaml --out run");
  report.AddSummary({{"best cost", "0.0123"}, {"evaluations", "400"}});
  report.AddSection("Step responses");
  report.AddFigureFile("roll step, before and after", folder / "step.svg");
  report.AddFigureFile("pitch step", folder / "step2.svg");  // the same ids again, kept apart
  report.AddSection("Gains");
  report.AddTable("gains", {"gain", "initial", "tuned"}, {{"kp", "1.0", "2.5"}}, {false, true, true});
  const auto page = test::LoadInBrowser(WriteReport(folder, report));
  test::ExpectReadable(page, 2);
  EXPECT_GT(page.document_height_px, 1000);  // two runs of Chromium: the second at the page's height
  EXPECT_EQ(page.screenshot.height_px, page.document_height_px);
  std::cout << "[ browser  ] " << page.seconds << " s for a " << report.Render().size() / 1024 << " kB report of "
            << page.document_height_px << " px\n";
}

TEST(HtmlReportBrowser, WithoutAnyFontTheReportStillLoadsAndItsLinesDraw) {
  QUADTUNE_REQUIRE_BROWSER();
  const Folder folder;
  // A fontconfig that finds no font: what a machine without fonts-dejavu-core would have.
  const auto conf =
      folder.Write("fonts.conf", "<?xml version=\"1.0\"?>\n<fontconfig><dir>" + (folder / "none").string() +
                                     "</dir><cachedir>" + (folder / "cache").string() + "</cachedir></fontconfig>\n");
  HtmlReport report("No fonts");
  report.AddFigure("a plotted polyline", HandwrittenPlot());
  const auto html = WriteReport(folder, report);
  const char* previous = std::getenv("FONTCONFIG_FILE");
  const std::string saved = previous == nullptr ? "" : previous;
  ::setenv("FONTCONFIG_FILE", conf.c_str(), 1);
  const auto page = test::LoadInBrowser(html);
  if (previous == nullptr) {
    ::unsetenv("FONTCONFIG_FILE");
  } else {
    ::setenv("FONTCONFIG_FILE", saved.c_str(), 1);
  }
  test::ExpectReadable(page, 1);
}

TEST(HtmlReportBrowser, AHungBrowserIsKilledAtTheTimeout) {
  const Folder folder;
  const auto start = std::chrono::steady_clock::now();
  const std::string failed =
      test::browser_detail::Run({"/bin/sh", "-c", "sleep 30 & sleep 30"}, folder / "out.txt", folder / "err.txt", 0.3);
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_NE(failed.find("sh did not finish within 0.3 s (killed)"), std::string::npos) << failed;
  EXPECT_LT(elapsed_s, 5.0);
}

}  // namespace
}  // namespace quadtune
