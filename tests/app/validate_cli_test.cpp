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
