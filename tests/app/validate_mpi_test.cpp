// `mpirun -np K quadtune validate`: the files and text of one process for K = 1 and 2, errors printed
// once with the one-process exit code, and a rank killed mid-run reported by a non-zero exit within a
// bounded time, with no output file written. Runs the built quadtune under the mpirun found at configure
// time (tests/CMakeLists.txt); skipped in a build without MPI or without mpirun.
//
// The launcher's environment (Launch below): OpenMPI refuses to start as root unless told twice
// (OMPI_ALLOW_RUN_AS_ROOT and OMPI_ALLOW_RUN_AS_ROOT_CONFIRM; CI runs as root in a container);
// --oversubscribe lets 2 ranks start where the launcher counts fewer slots; -q keeps mpirun's own
// "a process returned a non-zero exit code" banner out of the error output. In a sanitizer build,
// LeakSanitizer would report OpenMPI's own allocations from MPI_Init still held at exit, so the ranks run
// with detect_leaks=0; every other sanitizer check stays on, and the same code runs with leak checks in
// the in-process tests, which never start MPI.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/app/app_test_util.hpp"
#include "tests/test_data.hpp"

#ifndef QUADTUNE_BINARY  // tests/CMakeLists.txt defines these where the quadtune target exists
#define QUADTUNE_BINARY ""
#define QUADTUNE_MPIEXEC ""
#define QUADTUNE_HAVE_MPI 0
#endif

namespace quadtune::app {
namespace {

using test::Cli;
using test::ReadFile;
using test::ScratchDir;

std::string Gains() { return (quadtune::test::SourceDir() / "configs/gains/dclipid_paper_table1.yaml").string(); }

#define QUADTUNE_REQUIRE_MPIRUN()                                                                           \
  do {                                                                                                      \
    if (!QUADTUNE_HAVE_MPI) GTEST_SKIP() << "quadtune was built without MPI (QUADTUNE_MPI, MPI not found)"; \
    if (std::string(QUADTUNE_MPIEXEC).empty() || ::access(QUADTUNE_MPIEXEC, X_OK) != 0) {                   \
      GTEST_SKIP() << "no mpirun found at configure time";                                                  \
    }                                                                                                       \
  } while (false)

struct Launched {
  pid_t pid = -1;
  std::filesystem::path out, err;
};

// Starts `mpirun -np ranks quadtune args…` (its own process group), stdout and stderr into files.
Launched Launch(int ranks, const std::vector<std::string>& quadtune_args, const std::filesystem::path& logs) {
  std::vector<std::string> argv = {QUADTUNE_MPIEXEC, "-q", "--oversubscribe", "-np", std::to_string(ranks),
                                   QUADTUNE_BINARY};
  argv.insert(argv.end(), quadtune_args.begin(), quadtune_args.end());
  std::vector<char*> args;  // built before fork(): the child only calls what is safe there
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  Launched l{.pid = -1, .out = logs.string() + ".out", .err = logs.string() + ".err"};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    const int out_fd = ::open(l.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err_fd = ::open(l.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (out_fd < 0 || err_fd < 0 || null_fd < 0) ::_exit(126);
    ::dup2(null_fd, 0);
    ::dup2(out_fd, 1);
    ::dup2(err_fd, 2);
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    ::setenv("ASAN_OPTIONS", "detect_leaks=0:abort_on_error=1", 1);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  if (pid > 0) ::setpgid(pid, pid);
  l.pid = pid;
  return l;
}

struct Finished {
  int code = -1;  ///< exit status, or -1 when it had to be killed or ended by a signal
  double seconds = 0.0;
  std::string out, err;
};

// Waits up to `timeout_s` for `l` (then kills its whole process group).
Finished Wait(const Launched& l, double timeout_s) {
  const auto start = std::chrono::steady_clock::now();
  Finished f;
  int status = 0;
  while (true) {
    const pid_t done = ::waitpid(l.pid, &status, WNOHANG);
    if (done == l.pid) {
      f.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      break;
    }
    if (done < 0 || std::chrono::steady_clock::now() - start > std::chrono::duration<double>(timeout_s)) {
      ::kill(-l.pid, SIGKILL);
      ::waitpid(l.pid, &status, 0);
      ADD_FAILURE() << "mpirun did not finish within " << timeout_s << " s (killed)";
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(-l.pid, SIGKILL);  // anything left behind
  f.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  f.out = ReadFile(l.out);
  f.err = ReadFile(l.err);
  return f;
}

Finished Mpirun(int ranks, const std::vector<std::string>& args, const std::filesystem::path& logs) {
  return Wait(Launch(ranks, args, logs), 120.0);
}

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
      {"simulate"},  // only validate runs over several processes
  };
  int i = 0;
  for (const auto& args : cases) {
    SCOPED_TRACE(args.front() + " " + args.back());
    const auto one = Cli(args);
    const Finished two = Mpirun(2, args, dir / ("e" + std::to_string(i++)));
    if (args[0] == "simulate") {
      EXPECT_EQ(two.code, 2) << two.err;
      EXPECT_NE(two.err.find("only validate runs over several MPI processes"), std::string::npos) << two.err;
    } else {
      EXPECT_NE(one.code, 0);
      EXPECT_EQ(two.code, one.code) << two.err;
      EXPECT_EQ(two.err, one.err);  // the same one line, once
    }
    EXPECT_EQ(test::CountLines(two.err), 1) << two.err;
    EXPECT_EQ(two.out, "");
  }
}

// The processes whose parent is `parent`, with the rank mpirun gave each (OMPI_COMM_WORLD_RANK).
std::vector<std::pair<pid_t, int>> Ranks(pid_t parent) {
  std::vector<std::pair<pid_t, int>> found;
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
    const std::size_t close = text.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(text.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid != parent || text.find("(quadtune)") == std::string::npos) continue;
    std::ifstream env(e.path() / "environ");
    const std::string vars((std::istreambuf_iterator<char>(env)), std::istreambuf_iterator<char>());
    const std::string key = std::string("OMPI_COMM_WORLD_RANK=");
    const std::size_t at = vars.find(key);
    if (at != std::string::npos) found.push_back({static_cast<pid_t>(std::stoi(name)), std::stoi(vars.substr(at + key.size()))});
  }
  return found;
}

TEST(ValidateMpi, ARankKilledIsReportedNotWaitedFor) {
  QUADTUNE_REQUIRE_MPIRUN();
  ScratchDir dir;
  // Long enough that both ranks are still flying when one is killed (≈ 10 s per rank here).
  const Launched l = Launch(2, {"validate", "--gains", Gains(), "--problem", "dclipid_paper", "--samples", "4000",
                                "--threads", "1", "--out", (dir / "v").string()},
                            dir / "killed");
  ASSERT_GT(l.pid, 0);
  pid_t victim = -1;
  std::vector<std::pair<pid_t, int>> ranks;
  for (int tries = 0; tries < 500 && victim < 0; ++tries) {  // up to 10 s for both ranks to start
    ranks = Ranks(l.pid);
    for (const auto& [pid, rank] : ranks) {
      if (rank == 1) victim = pid;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_GT(victim, 0) << "rank 1 of the job was not found; " << ReadFile(l.err);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  ASSERT_EQ(::kill(victim, SIGKILL), 0);
  const Finished f = Wait(l, 60.0);
  EXPECT_NE(f.code, 0) << f.err;
  EXPECT_LT(f.seconds, 60.0);
  EXPECT_FALSE(std::filesystem::exists(dir / "v" / "cases.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "v" / "summary.json"));
  for (const auto& [pid, rank] : ranks) {  // gone, or a zombie waiting for a parent that does not reap
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
    const std::size_t close = text.rfind(')');
    EXPECT_TRUE(text.empty() || (close != std::string::npos && text.substr(close + 2, 1) == "Z"))
        << "rank " << rank << " outlived its job: " << text;
  }
}

}  // namespace
}  // namespace quadtune::app
