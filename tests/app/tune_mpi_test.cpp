// `mpirun -np K quadtune tune`: every rank runs the same search and flies its share of each evaluation's
// runs and margin loops; gains.yaml, checkpoint.csv and the result fields of summary.json are those of one
// process for K = 1, 2 and 3, on the default problem, a spread of six airframes (in lanes) and a problem
// with margin limits. Errors print once with the one-process exit code; a rank killed mid-run is
// reported by a non-zero exit within a bounded time, with nothing but the checkpoint written, and
// --resume over two ranks then gives the uninterrupted result; SIGTERM to one rank stops every rank after
// the same evaluation, with the outputs written. Runs the built quadtune under mpirun
// (tests/app/mpirun_test_util.hpp); skipped in a build without MPI or without mpirun. Budgets are small.
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/app/app_test_util.hpp"
#include "tests/app/mpirun_test_util.hpp"

namespace quadtune::app {
namespace {

using test::Cli;
using test::ReadFile;
using test::ScratchDir;

// `text` with the output folder `dir` named DIR and every wall time T: what differs from run to run.
std::string Normalised(std::string text, const std::filesystem::path& dir) {
  const std::string from = dir.string();
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at)) text.replace(at, from.size(), "DIR");
  const std::string key = "\"wall_time_s\":";
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
    const std::size_t end = text.find_first_of(",}", at);
    text.replace(at + key.size(), end - at - key.size(), "T");
  }
  return text;
}

// Waits up to 30 s for `checkpoint` to hold `rows` evaluations (so that a signal lands mid-search).
void WaitForEvaluations(const std::filesystem::path& checkpoint, int rows) {
  for (int tries = 0; tries < 1500 && test::CountLines(ReadFile(checkpoint)) < 2 + rows; ++tries) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

// One process in-process, then mpirun -np K for each K: the same gains.yaml, checkpoint.csv,
// before_after.csv, and summary.json but for the wall times (printed on stdout by --json, once).
void ExpectOneProcessResult(const ScratchDir& dir, const std::vector<std::string>& tune_args, const std::vector<int>& ks) {
  std::vector<std::string> args = {"tune", "--json", "--quiet"};
  args.insert(args.end(), tune_args.begin(), tune_args.end());
  auto with_out = [&](const std::filesystem::path& out) {
    std::vector<std::string> a = args;
    a.push_back("--out");
    a.push_back(out.string());
    return a;
  };
  const auto one = Cli(with_out(dir / "plain"));
  ASSERT_TRUE(one.code == 0 || one.code == 3) << one.err;  // 3: tuned gains that diverge, outputs written
  const std::string summary = Normalised(ReadFile(dir / "plain" / "summary.json"), dir / "plain");
  ASSERT_NE(summary.find("\"wall_time_s\":T"), std::string::npos) << "the wall time was not masked";
  ASSERT_NE(summary.find("\"best_cost\":"), std::string::npos);
  for (const int ranks : ks) {
    SCOPED_TRACE("np " + std::to_string(ranks));
    const std::filesystem::path out = dir / ("np" + std::to_string(ranks));
    const test::Finished f = test::Mpirun(ranks, with_out(out), out.string() + "-log");
    ASSERT_EQ(f.code, one.code) << f.err;
    for (const char* name : {"gains.yaml", "checkpoint.csv", "before_after.csv"}) {
      EXPECT_EQ(ReadFile(out / name), ReadFile(dir / "plain" / name)) << name;
    }
    EXPECT_EQ(Normalised(ReadFile(out / "summary.json"), out), summary);
    EXPECT_EQ(Normalised(f.out, out), Normalised(one.out, dir / "plain"));  // the JSON, once, by rank 0
    EXPECT_EQ(Normalised(f.err, out), Normalised(one.err, dir / "plain"));
  }
}

TEST(TuneMpi, TheDefaultProblemOverOneTwoAndThreeProcessesIsTheOneProcessResult) {
  QUADTUNE_REQUIRE_MPIRUN();
  ScratchDir dir;
  ExpectOneProcessResult(dir, {"--budget", "12", "--threads", "1"}, {1, 2, 3});
}

TEST(TuneMpi, ASpreadOfAirframesInLanesIsSplitToTheBit) {
  QUADTUNE_REQUIRE_MPIRUN();
  ScratchDir dir;
  // cascade_robust_lag: 2 scenarios x 6 airframes, 12 runs an evaluation; 2 threads per rank. So small a
  // budget leaves gains that diverge on three airframes: exit 3 with the outputs, over MPI too.
  ExpectOneProcessResult(dir, {"--problem", "cascade_robust_lag", "--budget", "9", "--threads", "2"}, {2});
}

TEST(TuneMpi, MarginLoopsAreSplitToTheBit) {
  QUADTUNE_REQUIRE_MPIRUN();
  ScratchDir dir;
  // cascade_lag_margins: the three rate loops' coarse margins and 2 runs, 5 work items an evaluation.
  ExpectOneProcessResult(dir, {"--problem", "cascade_lag_margins", "--budget", "8", "--threads", "1"}, {2});
}

TEST(TuneMpi, ErrorsArePrintedOnceWithTheExitCodeOfOneProcess) {
  QUADTUNE_REQUIRE_MPIRUN();
  ScratchDir dir;
  std::filesystem::create_directories(dir / "full");
  test::WriteFile(dir / "full" / "x", "");
  const std::vector<std::vector<std::string>> cases = {
      {"tune", "--problem", (dir / "missing.yaml").string(), "--out", (dir / "a").string()},  // a file
      {"tune", "--budget", "0", "--out", (dir / "b").string()},                              // usage
      {"tune", "--budget", "4", "--out", (dir / "c").string(), "--resume"},                   // no checkpoint
      {"tune", "--budget", "4", "--out", (dir / "full").string()},  // rank 0 alone checks the folder
  };
  int i = 0;
  for (const auto& args : cases) {
    SCOPED_TRACE(args[1] + " " + args[2] + " " + args.back());
    const auto one = Cli(args);
    const test::Finished two = test::Mpirun(2, args, dir / ("e" + std::to_string(i++)));
    EXPECT_NE(one.code, 0);
    EXPECT_EQ(two.code, one.code) << two.err;
    EXPECT_EQ(two.err, one.err);  // the same one line, once
    EXPECT_EQ(test::CountLines(two.err), 1) << two.err;
    EXPECT_EQ(two.out, "");
  }
}

// cascade_robust_lag with a budget of 60, one thread a rank (≈ 4 s over two ranks), into dir/name.
std::vector<std::string> LongTune(const ScratchDir& dir, const std::string& name, bool resume) {
  std::vector<std::string> a = {"tune", "--problem", "cascade_robust_lag", "--budget", "60", "--threads", "1",
                                "--quiet", "--out", (dir / name).string()};
  if (resume) a.push_back("--resume");
  return a;
}

// LongTune into dir/t over two ranks, with rank 1's pid once the run has checkpointed 10 evaluations.
std::pair<test::Launched, pid_t> StartLongTune(const ScratchDir& dir) {
  const test::Launched l = test::Launch(2, LongTune(dir, "t", false), dir / "job");
  const pid_t rank1 = l.pid > 0 ? test::RankProcess(l, 1) : -1;
  WaitForEvaluations(dir / "t" / "checkpoint.csv", 10);
  return {l, rank1};
}

// dir/t resumed over two ranks: the gains and checkpoint of one uninterrupted process.
void ExpectResumedOverTwoRanksIsOneUninterruptedRun(const ScratchDir& dir) {
  const test::Finished resumed = test::Mpirun(2, LongTune(dir, "t", true), dir / "resumed");
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  const auto plain = Cli(LongTune(dir, "plain", false));
  ASSERT_EQ(plain.code, 0) << plain.err;
  EXPECT_EQ(ReadFile(dir / "t" / "gains.yaml"), ReadFile(dir / "plain" / "gains.yaml"));
  EXPECT_EQ(ReadFile(dir / "t" / "checkpoint.csv"), ReadFile(dir / "plain" / "checkpoint.csv"));
}

TEST(TuneMpi, ARankKilledIsReportedNotWaitedForAndTheRunResumesOverTwoRanks) {
  QUADTUNE_REQUIRE_MPIRUN();
  ScratchDir dir;
  const auto [l, victim] = StartLongTune(dir);
  ASSERT_GT(victim, 0) << "rank 1 of the job was not found; " << ReadFile(l.err);
  const std::vector<std::pair<pid_t, int>> ranks = test::Ranks(l.pid);
  ASSERT_EQ(::kill(victim, SIGKILL), 0);
  const test::Finished f = test::Wait(l, 60.0);
  EXPECT_NE(f.code, 0) << f.err;
  EXPECT_LT(f.seconds, 60.0);
  for (const char* name : {"gains.yaml", "summary.json", "manifest.yaml"}) {
    EXPECT_FALSE(std::filesystem::exists(dir / "t" / name)) << name;
  }
  test::ExpectRanksGone(ranks);
  // The checkpoint rank 0 kept up to the kill.
  EXPECT_GE(test::CountLines(ReadFile(dir / "t" / "checkpoint.csv")), 2 + 10);
  ExpectResumedOverTwoRanksIsOneUninterruptedRun(dir);
}

TEST(TuneMpi, ASignalToOneRankStopsEveryRankAfterTheSameEvaluationAndResumes) {
  QUADTUNE_REQUIRE_MPIRUN();
  ScratchDir dir;
  const auto [l, rank1] = StartLongTune(dir);
  ASSERT_GT(rank1, 0) << ReadFile(l.err);
  ASSERT_EQ(::kill(rank1, SIGTERM), 0);  // rank 1 alone: its request reaches rank 0 in the next exchange
  const test::Finished f = test::Wait(l, 60.0);
  EXPECT_EQ(f.code, 143) << f.err;  // SIGTERM's code, from rank 0, which was not signalled
  EXPECT_NE(f.err.find("interrupted after"), std::string::npos) << f.err;
  const std::string summary = ReadFile(dir / "t" / "summary.json");
  EXPECT_NE(summary.find("\"interrupted\":true"), std::string::npos) << summary;
  ExpectResumedOverTwoRanksIsOneUninterruptedRun(dir);
}

TEST(TuneMpi, ARankBoundToFewerCpusThanItsThreadsIsToldSo) {
  QUADTUNE_REQUIRE_MPIRUN();
  ScratchDir dir;
  // One rank bound to one core with two threads: the note, once; unbound (the default here), none.
  const std::vector<std::string> args = {"tune", "--budget", "2", "--global", "none", "--threads", "2", "--quiet",
                                         "--out", (dir / "t").string()};
  const test::Finished bound =
      test::Wait(test::Launch(1, args, dir / "bound", {"--bind-to", "core", "--cpu-set", "0"}), 120.0);
  ASSERT_EQ(bound.code, 0) << bound.err;
  EXPECT_NE(bound.err.find("note: the launcher bound this process to 1 CPU, fewer than its 2 threads"),
            std::string::npos) << bound.err;
  EXPECT_EQ(test::CountLines(bound.err), 1) << bound.err;
  std::vector<std::string> again = args;
  again.push_back("--force");
  const test::Finished unbound = test::Mpirun(1, again, dir / "unbound");
  ASSERT_EQ(unbound.code, 0) << unbound.err;
  EXPECT_EQ(unbound.err, "");
}

}  // namespace
}  // namespace quadtune::app
