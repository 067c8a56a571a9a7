// Every command's report.html in a real browser (tests/report/browser.hpp): it loads in headless Chromium
// with no console message and no failed load, and each of its figures draws something. The figure count is
// what the command's own outputs say it drew. Skips without chromium, libpng or gnuplot.
#include <cstdio>
#include <cstdlib>

#include <gtest/gtest.h>

#include "io/sha256.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/optimize/synthetic_motor_log.hpp"
#include "tests/report/browser.hpp"
#include "tests/test_data.hpp"

namespace quadtune::app {
namespace {

using test::Cli;
using test::ReadFile;
using test::ScratchDir;

bool HaveGnuplot() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

#define REQUIRE_BROWSER_AND_GNUPLOT()                                                     \
  QUADTUNE_REQUIRE_BROWSER();                                                             \
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot not on PATH (Debian package gnuplot-nox)"

// Figures in the page as written (<figure> elements), to compare with what the browser found.
int FiguresIn(const std::filesystem::path& report) {
  const std::string html = ReadFile(report);
  int n = 0;
  for (std::size_t at = html.find("<figure"); at != std::string::npos; at = html.find("<figure", at + 1)) ++n;
  return n;
}

// No script, nothing fetched: the page is one self-contained file (every href and src within it).
void ExpectSelfContained(const std::filesystem::path& report) {
  const std::string html = ReadFile(report);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  for (const char* attribute : {"href=", "src="}) {
    for (std::size_t at = html.find(attribute); at != std::string::npos; at = html.find(attribute, at + 1)) {
      std::size_t value = at + std::string(attribute).size();
      if (value < html.size() && (html[value] == '"' || html[value] == '\'')) ++value;
      EXPECT_EQ(html.compare(value, 1, "#"), 0) << html.substr(at, 80);
    }
  }
}

TEST(ReportHtmlBrowser, AnalyzeShowsTheMarginsTableAndEveryLoopsFigures) {
  REQUIRE_BROWSER_AND_GNUPLOT();
  ScratchDir dir;
  const auto run = Cli({"analyze", "--gains", "cascade", "--loops", "rate_roll,position_z", "--quick", "--out",
                        (dir / "out").string()});
  ASSERT_EQ(run.code, 0) << run.err;
  const auto report = dir / "out" / "report.html";
  EXPECT_EQ(FiguresIn(report), 4);  // Bode and Nyquist of two loops
  EXPECT_NE(ReadFile(report).find("loop margins (margins.csv)"), std::string::npos);
  // The inputs with their hashes and the program, as a manifest would record them.
  EXPECT_NE(ReadFile(report).find("Provenance"), std::string::npos);
  EXPECT_NE(ReadFile(report).find(FileSha256Hex(quadtune::test::SourceDir() / "configs/gains/cascade_paper_table1.yaml")),
            std::string::npos);
  ExpectSelfContained(report);
  quadtune::test::ExpectReadable(quadtune::test::LoadInBrowser(report), 4);
}

TEST(ReportHtmlBrowser, ValidateShowsTheTablesAndItsThreeFigures) {
  REQUIRE_BROWSER_AND_GNUPLOT();
  ScratchDir dir;
  const auto run = Cli({"validate", "--gains", (quadtune::test::SourceDir() / "configs/gains/cascade_paper_table1.yaml").string(),
                        "--problem", "cascade_paper", "--dispersions",
                        (quadtune::test::SourceDir() / "configs/dispersions/paper_quad.yaml").string(), "--samples", "30",
                        "--margins", "--out", (dir / "out").string()});
  ASSERT_EQ(run.code, 0) << run.err;
  const auto report = dir / "out" / "report.html";
  EXPECT_EQ(FiguresIn(report), 3);  // cost distribution, failure map, margins
  EXPECT_NE(ReadFile(report).find("failure rate per tenth of each dispersed quantity"), std::string::npos);
  EXPECT_NE(ReadFile(report).find(FileSha256Hex(quadtune::test::SourceDir() / "configs/dispersions/paper_quad.yaml")),
            std::string::npos);
  ExpectSelfContained(report);
  quadtune::test::ExpectReadable(quadtune::test::LoadInBrowser(report), 3);
}

TEST(ReportHtmlBrowser, TuneShowsTheTablesTheStepsAndTheFrequencyResponses) {
  REQUIRE_BROWSER_AND_GNUPLOT();
  ScratchDir dir;
  const auto run = Cli({"tune", "--budget", "4", "--out", (dir / "out").string(), "--quiet"});
  ASSERT_EQ(run.code, 0) << run.err;
  const auto report = dir / "out" / "report.html";
  // step and sine, rate and attitude steps, Bode and Nyquist of six loops.
  EXPECT_EQ(FiguresIn(report), 2 + 2 + 12);
  const std::string html = ReadFile(report);
  for (const char* part : {"the searched parameters", "before_after.csv", "manifest.yaml", "rate_step", "Loop margins"}) {
    EXPECT_NE(html.find(part), std::string::npos) << part;
  }
  ExpectSelfContained(report);
  const auto page = quadtune::test::LoadInBrowser(report);
  quadtune::test::ExpectReadable(page, 16);
  RecordProperty("report_bytes", std::to_string(html.size()));
  RecordProperty("page_px", std::to_string(page.document_height_px));
}

TEST(ReportHtmlBrowser, CompareShowsEveryTableAndFigureOfATallPage) {
  REQUIRE_BROWSER_AND_GNUPLOT();
  ScratchDir dir;
  const auto run = Cli({"compare", "--quick", "--out", (dir / "out").string()});
  ASSERT_EQ(run.code, 0) << run.err;
  const auto report = dir / "out" / "report.html";
  // four experiments, rate and attitude steps, Bode and Nyquist of six loops.
  EXPECT_EQ(FiguresIn(report), 4 + 2 + 12);
  EXPECT_NE(ReadFile(report).find("The paper&#39;s claims"), std::string::npos);
  ExpectSelfContained(report);
  const auto page = quadtune::test::LoadInBrowser(report);
  // Taller than one screenshot: the tiles are stacked and every figure is still checked.
  EXPECT_GT(page.document_height_px, quadtune::test::kMaxScreenshotHeight_px);
  quadtune::test::ExpectReadable(page, 18);
}

TEST(ReportHtmlBrowser, IdentifyShowsTheFitAndEveryStep) {
  REQUIRE_BROWSER_AND_GNUPLOT();
  ScratchDir dir;
  quadtune::test::SyntheticLogOptions o;
  o.steps = 4;
  o.seed = 17;
  const MotorChannel c = quadtune::test::MakeSyntheticLog({}, o);
  std::string csv = "time_ms,pwm_us,speed_rpm\n";
  char line[128];
  for (std::size_t i = 0; i < c.time_s.size(); ++i) {
    std::snprintf(line, sizeof line, "%.6f,%.3f,%.4f\n", 1e3 * c.time_s[i], 1000.0 + 1000.0 * c.throttle[i],
                  c.speed_rad_s[i] * 60.0 / (2.0 * 3.141592653589793));
    csv += line;
  }
  test::WriteFile(dir / "log.csv", csv);
  const auto run = Cli({"identify", "--log", (dir / "log.csv").string(), "--time", "time_ms", "--command", "pwm_us",
                        "--speed", "speed_rpm", "--out", (dir / "out").string()});
  ASSERT_EQ(run.code, 0) << run.err;
  const auto report = dir / "out" / "report.html";
  const int steps = FiguresIn(report);
  EXPECT_GE(steps, 4);
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "step_01.png"));
  EXPECT_NE(ReadFile(report).find("motor.yaml"), std::string::npos);
  ExpectSelfContained(report);
  quadtune::test::ExpectReadable(quadtune::test::LoadInBrowser(report), steps);
}

TEST(ReportHtmlBrowser, IdentifyVehicleShowsTheReplayAndThePulses) {
  REQUIRE_BROWSER_AND_GNUPLOT();
  const auto log = quadtune::test::SharedPath("data/flight-logs/LOG00258_flight.csv");
  QUADTUNE_REQUIRE_SHARED_FILE(log);
  ScratchDir dir;
  const auto run = Cli({"identify", "--vehicle", "--log", log.string(), "--gyro-lowpass-hz", "100", "--start", "1.1",
                        "--end", "1.95", "--motor-end", "2.1", "--out", (dir / "out").string()});
  ASSERT_EQ(run.code, 0) << run.err;
  const auto report = dir / "out" / "report.html";
  int pngs = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "out")) pngs += e.path().extension() == ".png";
  EXPECT_EQ(FiguresIn(report), pngs);  // every plot of the folder is on the page
  EXPECT_NE(ReadFile(report).find("airframe.yaml"), std::string::npos);
  ExpectSelfContained(report);
  quadtune::test::ExpectReadable(quadtune::test::LoadInBrowser(report), pngs);
}

}  // namespace
}  // namespace quadtune::app
