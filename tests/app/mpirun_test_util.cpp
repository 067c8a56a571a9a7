#include "tests/app/mpirun_test_util.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>

#include "tests/app/app_test_util.hpp"

#ifndef QUADTUNE_BINARY  // tests/CMakeLists.txt defines these where the quadtune target exists
#define QUADTUNE_BINARY ""
#define QUADTUNE_MPIEXEC ""
#define QUADTUNE_HAVE_MPI 0
#endif

namespace quadtune::app::test {

std::string MpirunMissing() {
  if (!QUADTUNE_HAVE_MPI) return "quadtune was built without MPI (QUADTUNE_MPI, MPI not found)";
  if (std::string(QUADTUNE_MPIEXEC).empty() || ::access(QUADTUNE_MPIEXEC, X_OK) != 0) {
    return "no mpirun found at configure time";
  }
  return "";
}

Launched Launch(int ranks, const std::vector<std::string>& quadtune_args, const std::filesystem::path& logs,
                const std::vector<std::string>& mpirun_options) {
  std::vector<std::string> argv = {QUADTUNE_MPIEXEC, "-q", "--oversubscribe"};
  argv.insert(argv.end(), mpirun_options.begin(), mpirun_options.end());
  argv.insert(argv.end(), {"-np", std::to_string(ranks), QUADTUNE_BINARY});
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

pid_t RankProcess(const Launched& l, int rank) {
  for (int tries = 0; tries < 500; ++tries) {  // up to 10 s for the ranks to start
    for (const auto& [pid, r] : Ranks(l.pid)) {
      if (r == rank) return pid;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return -1;
}

void ExpectRanksGone(const std::vector<std::pair<pid_t, int>>& ranks) {
  for (const auto& [pid, rank] : ranks) {
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
    const std::size_t close = text.rfind(')');
    EXPECT_TRUE(text.empty() || (close != std::string::npos && text.substr(close + 2, 1) == "Z"))
        << "rank " << rank << " outlived its job: " << text;
  }
}

}  // namespace quadtune::app::test
