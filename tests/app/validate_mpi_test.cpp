// `mpirun -np K quadtune validate`: the files and text of one process for K = 1 and 2, errors printed
// once with the one-process exit code, and a rank killed mid-run reported by a non-zero exit within a
// bounded time, with no output file written. Runs the built quadtune under the mpirun found at configure
// time (tests/app/mpirun_test_util.hpp); skipped in a build without MPI or without mpirun.
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/app/app_test_util.hpp"
#include "tests/app/mpirun_test_util.hpp"
#include "tests/test_data.hpp"

namespace quadtune::app {
namespace {

using test::Cli;
using test::ExpectRanksGone;
using test::Finished;
using test::Launch;
using test::Launched;
using test::Mpirun;
using test::RankProcess;
using test::Ranks;
using test::ReadFile;
using test::ScratchDir;
using test::Wait;

std::string Gains() { return (quadtune::test::SourceDir() / "configs/gains/dclipid_paper_table1.yaml").string(); }

// The one figure that differs from run to run: the wall time (summary.json "wall_time_s", and the ", 1.2 s"
// ending the first line of the report).
std::string WithoutWallTime(std::string text) {
  if (const std::size_t at = text.find("\"wall_time_s\":"); at != std::string::npos) {
    const std::size_t end = text.find_first_of(",}", at);
    text.replace(at, end - at, "\"wall_time_s\":T");
  }
  if (const std::size_t line = text.find("validate: "); line != std::string::npos) {
    const std::size_t eol = text.find('\n', line), comma = text.rfind("), ", eol);
    if (comma != std::string::npos && comma > line) text.replace(comma + 3, eol - comma - 3, "T s");
  }
  return text;
}

TEST(ValidateMpi, OneAndTwoProcessesGiveTheFilesAndTextOfOne) {
  QUADTUNE_REQUIRE_MPIRUN();
  ScratchDir dir;
  const std::vector<std::string> args = {"validate", "--gains", Gains(), "--problem", "dclipid_paper", "--samples",
                                         "60", "--threads", "1"};
  auto with_out = [&](const std::string& name) {
    std::vector<std::string> a = args;
    a.push_back("--out");
    a.push_back((dir / name).string());
    return a;
  };
  const auto one = Cli(with_out("plain"));
  ASSERT_EQ(one.code, 0) << one.err;
  const std::string cases = ReadFile(dir / "plain" / "cases.csv");
  const std::string summary = ReadFile(dir / "plain" / "summary.json");
  ASSERT_EQ(test::CountLines(cases), 61);
  // The plain output names its folder: compare with the folder's name put back.
  auto same_folder = [&](std::string text, const std::string& name) {
    const std::string from = (dir / name).string(), to = (dir / "plain").string();
    for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
      text.replace(at, from.size(), to);
    }
    return text;
  };
  for (const int ranks : {1, 2}) {
    SCOPED_TRACE(ranks);
    const std::string name = "np" + std::to_string(ranks);
    const Finished f = Mpirun(ranks, with_out(name), dir / name);
    ASSERT_EQ(f.code, 0) << f.err;
    EXPECT_EQ(ReadFile(dir / name / "cases.csv"), cases);
    EXPECT_EQ(WithoutWallTime(ReadFile(dir / name / "summary.json")), WithoutWallTime(summary));
    EXPECT_NE(WithoutWallTime(summary), summary) << "the wall time was not masked";
    EXPECT_EQ(WithoutWallTime(same_folder(f.out, name)), WithoutWallTime(one.out));  // printed once, by rank 0
    EXPECT_EQ(f.err, "");
  }
  // --json: the one JSON object on stdout, the text on stderr, as in one process.
  std::vector<std::string> json_args = args;
  json_args.push_back("--json");
  const auto one_json = Cli(json_args);
  const Finished two_json = Mpirun(2, json_args, dir / "json");
  ASSERT_EQ(two_json.code, 0) << two_json.err;
  EXPECT_EQ(WithoutWallTime(two_json.out), WithoutWallTime(one_json.out));
  EXPECT_EQ(WithoutWallTime(two_json.err), WithoutWallTime(one_json.err));
}

TEST(ValidateMpi, DispersionsAndMarginsPerCaseCrossTheWireToTheBit) {
  QUADTUNE_REQUIRE_MPIRUN();
  ScratchDir dir;
  const std::vector<std::string> args = {
      "validate", "--gains", (quadtune::test::SourceDir() / "configs/gains/cascade_paper_table1.yaml").string(),
      "--problem", "cascade_paper", "--dispersions",
      (quadtune::test::SourceDir() / "configs/dispersions/paper_quad.yaml").string(), "--samples", "9", "--margins",
      "--threads", "1", "--json", "--out"};
  std::vector<std::string> plain = args, ranks = args;
  plain.push_back((dir / "plain").string());
  ranks.push_back((dir / "ranks").string());
  const auto one = Cli(plain);
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_NE(one.out.find("\"loop\":\"rate_roll\""), std::string::npos);
  const Finished two = Mpirun(2, ranks, dir / "two");
  ASSERT_EQ(two.code, 0) << two.err;
  // Every drawn quantity and every margin of every case, to the last digit of the CSV.
  const std::string cases = ReadFile(dir / "plain" / "cases.csv");
  EXPECT_NE(cases.find("cog_x_m"), std::string::npos);
  EXPECT_NE(cases.find("rate_yaw_phase_margin_deg"), std::string::npos);
  EXPECT_EQ(ReadFile(dir / "ranks" / "cases.csv"), cases);
  EXPECT_EQ(WithoutWallTime(two.out), WithoutWallTime(one.out));
}

TEST(ValidateMpi, MoreRanksThanCasesAndACaseAloneAreTheOneProcessResult) {
  QUADTUNE_REQUIRE_MPIRUN();
  ScratchDir dir;
  // 1 case over 2 ranks: rank 1 flies none.
  const std::vector<std::string> args = {"validate", "--gains", Gains(), "--problem", "dclipid_paper", "--sample", "17"};
  const auto one = Cli(args);
  const Finished two = Mpirun(2, args, dir / "one");
  ASSERT_EQ(two.code, 0) << two.err;
  EXPECT_EQ(two.out, one.out);
}

TEST(ValidateMpi, ErrorsArePrintedOnceWithTheExitCodeOfOneProcess) {
  QUADTUNE_REQUIRE_MPIRUN();
  ScratchDir dir;
  const std::vector<std::vector<std::string>> cases = {
      {"validate", "--gains", Gains(), "--problem", "cascade_paper", "--samples", "4"},  // found while flying
      {"validate", "--gains", (dir / "missing.yaml").string(), "--problem", "dclipid_paper"},  // before
      {"validate", "--gains", Gains(), "--problem", "dclipid_paper", "--samples", "0"},        // usage
      {"simulate"},  // only validate and tune run over several processes
  };
  int i = 0;
  for (const auto& args : cases) {
    SCOPED_TRACE(args.front() + " " + args.back());
    const auto one = Cli(args);
    const Finished two = Mpirun(2, args, dir / ("e" + std::to_string(i++)));
    if (args[0] == "simulate") {
      EXPECT_EQ(two.code, 2) << two.err;
      EXPECT_NE(two.err.find("only validate and tune run over several MPI processes"), std::string::npos) << two.err;
    } else {
      EXPECT_NE(one.code, 0);
      EXPECT_EQ(two.code, one.code) << two.err;
      EXPECT_EQ(two.err, one.err);  // the same one line, once
    }
    EXPECT_EQ(test::CountLines(two.err), 1) << two.err;
    EXPECT_EQ(two.out, "");
  }
}

TEST(ValidateMpi, ARankKilledIsReportedNotWaitedFor) {
  QUADTUNE_REQUIRE_MPIRUN();
  ScratchDir dir;
  // Long enough that both ranks are still flying when one is killed (≈ 10 s per rank here).
  const Launched l = Launch(2, {"validate", "--gains", Gains(), "--problem", "dclipid_paper", "--samples", "4000",
                                "--threads", "1", "--out", (dir / "v").string()},
                            dir / "killed");
  ASSERT_GT(l.pid, 0);
  const pid_t victim = RankProcess(l, 1);
  ASSERT_GT(victim, 0) << "rank 1 of the job was not found; " << ReadFile(l.err);
  const std::vector<std::pair<pid_t, int>> ranks = Ranks(l.pid);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  ASSERT_EQ(::kill(victim, SIGKILL), 0);
  const Finished f = Wait(l, 60.0);
  EXPECT_NE(f.code, 0) << f.err;
  EXPECT_LT(f.seconds, 60.0);
  EXPECT_FALSE(std::filesystem::exists(dir / "v" / "cases.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "v" / "summary.json"));
  ExpectRanksGone(ranks);
}

}  // namespace
}  // namespace quadtune::app
