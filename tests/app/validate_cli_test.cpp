// `quadtune validate` on the command line: the summary, the files, a case replayed alone, one-line errors.
#include <gtest/gtest.h>

#include "app/cli.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/test_data.hpp"

namespace quadtune::app {
namespace {

using test::Cli;
using test::ReadFile;
using test::ScratchDir;

std::string Gains() { return (quadtune::test::SourceDir() / "configs/gains/dclipid_paper_table1.yaml").string(); }

TEST(ValidateCli, DispersionsFromAFileWithFiguresAndMarginsAndACaseReplayedAlone) {
  ScratchDir dir;
  const std::string dispersions = (quadtune::test::SourceDir() / "configs/dispersions/paper_quad.yaml").string();
  const auto run = Cli({"validate", "--gains", Gains(), "--problem", "dclipid_paper", "--dispersions", dispersions,
                        "--samples", "24", "--margins", "--out", (dir / "v").string()});
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.out.find("validate: 24 cases"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("cost_distribution.svg, failure_map.svg, margin_distribution.svg, report.html"), std::string::npos)
      << run.out;
  const std::string csv = ReadFile(dir / "v" / "cases.csv");
  EXPECT_EQ(csv.rfind("sample,mass_factor,inertia_factor,thrust_coefficient_factor,motor_time_constant_s,motor_delay_s,"
                      "cog_x_m,cog_y_m,battery_sag,gyro_noise_rad_s,latency_s,step_cost",
                      0),
            0u)
      << csv.substr(0, 200);
  EXPECT_NE(csv.find("rate_roll_phase_margin_deg"), std::string::npos);
  for (const char* figure : {"cost_distribution.svg", "failure_map.svg", "margin_distribution.svg"}) {
    EXPECT_NE(ReadFile(dir / "v" / figure).find("<svg"), std::string::npos) << figure;
  }
  const std::string json = ReadFile(dir / "v" / "summary.json");
  EXPECT_NE(json.find("\"dispersions\":\"validation\""), std::string::npos);
  EXPECT_NE(json.find("\"loop\":\"rate_roll\",\"metric\":\"phase_margin_deg\""), std::string::npos) << json;
  // Case 9 alone, as the report's replay line says: the same row.
  const auto one = Cli({"validate", "--gains", Gains(), "--problem", "dclipid_paper", "--dispersions", dispersions,
                        "--margins", "--sample", "9", "--out", (dir / "one").string()});
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_NE(one.out.find("rate_roll    GM "), std::string::npos) << one.out;
  const std::string alone = ReadFile(dir / "one" / "cases.csv");
  EXPECT_NE(csv.find(alone.substr(alone.find("\n9,"))), std::string::npos);
}

TEST(ValidateCli, ABadDispersionsFileIsOneLineAtItsPlace) {
  ScratchDir dir;
  const auto path = dir / "d.yaml";
  test::WriteFile(path, "validation:\n  mass_factor: {distribution: uniform, min: 0.9, max: 1.1}\n  cog_x_m: {distribution: uniform, min: -0.3, max: 0.3}\n");
  const auto bad = Cli({"validate", "--gains", Gains(), "--problem", "dclipid_paper", "--dispersions", path.string()});
  EXPECT_EQ(bad.code, 1);
  EXPECT_EQ(bad.err, path.string() + ":3: validation.cog_x_m: expected a range inside [-0.1, 0.1] m, found [-0.3, 0.3]\n")
      << bad.err;
  test::WriteFile(path, "validation:\n  mass: {distribution: uniform, min: 0.9, max: 1.1}\n");
  const auto unknown = Cli({"validate", "--gains", Gains(), "--problem", "dclipid_paper", "--dispersions", path.string()});
  EXPECT_EQ(unknown.code, 1);
  EXPECT_NE(unknown.err.find(":2: validation.mass:"), std::string::npos) << unknown.err;
  test::WriteFile(path, "validation:\n  latency_s: {distribution: triangular, min: 0, max: 0.01}\n");
  const auto shape = Cli({"validate", "--gains", Gains(), "--problem", "dclipid_paper", "--dispersions", path.string()});
  EXPECT_NE(shape.err.find("validation.latency_s.distribution: expected uniform or normal, found 'triangular'"), std::string::npos)
      << shape.err;
}

TEST(ValidateCli, SummaryFilesAndACaseReplayedAlone) {
  ScratchDir dir;
  const auto run = Cli({"validate", "--gains", Gains(), "--problem", "dclipid_paper", "--samples", "40", "--out",
                        (dir / "v").string(), "--json"});
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.err.find("validate: 40 cases"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("95 % Clopper-Pearson interval"), std::string::npos);
  EXPECT_EQ(run.out.rfind("{\"command\":\"validate\"", 0), 0u) << run.out;
  EXPECT_NE(run.out.find("\"failure_probability_ci95\":["), std::string::npos);
  const std::string csv = ReadFile(dir / "v" / "cases.csv");
  EXPECT_EQ(csv.rfind("sample,mass_factor,inertia_x_factor", 0), 0u) << csv.substr(0, 80);
  EXPECT_EQ(test::CountLines(csv), 41);
  EXPECT_EQ(ReadFile(dir / "v" / "summary.json"), run.out);
  // Case 17 alone: the same row as in the run of 40.
  const auto one = Cli({"validate", "--gains", Gains(), "--problem", "dclipid_paper", "--sample", "17", "--out",
                        (dir / "one").string()});
  ASSERT_EQ(one.code, 0) << one.err;
  const std::string row = ReadFile(dir / "one" / "cases.csv").substr(ReadFile(dir / "one" / "cases.csv").find("\n17,"));
  EXPECT_NE(csv.find(row), std::string::npos) << row;
  // Not into a folder with files without --force.
  EXPECT_EQ(Cli({"validate", "--gains", Gains(), "--problem", "dclipid_paper", "--samples", "2", "--out",
                 (dir / "v").string()}).code, 1);
}

TEST(ValidateCli, BadCommandLinesAreUsageErrors) {
  EXPECT_EQ(Cli({"validate", "--problem", "dclipid_paper"}).code, 2);
  EXPECT_EQ(Cli({"validate", "--gains", Gains()}).code, 2);
  EXPECT_EQ(Cli({"validate", "--gains", Gains(), "--problem", "dclipid_paper", "--samples", "0"}).code, 2);
  EXPECT_EQ(Cli({"validate", "--gains", Gains(), "--problem", "dclipid_paper", "--widen", "-1"}).code, 2);
  const auto wrong = Cli({"validate", "--gains", Gains(), "--problem", "cascade_paper", "--samples", "2"});
  EXPECT_EQ(wrong.code, 1);  // dclipid gains for a cascade problem
  EXPECT_NE(wrong.err.find("dclipid_paper_table1.yaml"), std::string::npos) << wrong.err;
  EXPECT_NE(Cli({"validate", "--help"}).out.find("Clopper-Pearson"), std::string::npos);
}

}  // namespace
}  // namespace quadtune::app
