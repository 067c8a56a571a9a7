// Helpers for the tests that run the built quadtune under mpirun (validate_mpi_test.cpp,
// tune_mpi_test.cpp): launching a job with its output in files, waiting for it with a time limit, finding
// its ranks' processes. The binary and the mpirun found at configure time are compiled into
// mpirun_test_util.cpp alone (tests/CMakeLists.txt), so that a change of MPI rebuilds it alone.
//
// The launcher's environment (Launch): OpenMPI refuses to start as root unless told twice
// (OMPI_ALLOW_RUN_AS_ROOT and OMPI_ALLOW_RUN_AS_ROOT_CONFIRM; CI runs as root in a container);
// --oversubscribe lets 2 ranks start where the launcher counts fewer slots; -q keeps mpirun's own
// "a process returned a non-zero exit code" banner out of the error output. In a sanitizer build,
// LeakSanitizer would report OpenMPI's own allocations from MPI_Init still held at exit, so the ranks run
// with detect_leaks=0; every other sanitizer check stays on, and the same code runs with leak checks in
// the in-process tests, which never start MPI.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace quadtune::app::test {

/// Why the MPI tests cannot run here ("" when they can): a build without MPI, or no mpirun.
std::string MpirunMissing();

#define QUADTUNE_REQUIRE_MPIRUN()                                                             \
  do {                                                                                        \
    if (const std::string why = ::quadtune::app::test::MpirunMissing(); !why.empty()) {       \
      GTEST_SKIP() << why;                                                                    \
    }                                                                                         \
  } while (false)

struct Launched {
  pid_t pid = -1;
  std::filesystem::path out, err;
};

/// Starts `mpirun -np ranks quadtune args…` (its own process group), stdout and stderr into files beside
/// `logs`. `mpirun_options` (default: no binding of a rank to a core, so that a rank's threads run side by
/// side and quadtune has no note to print about it) go before -np.
Launched Launch(int ranks, const std::vector<std::string>& quadtune_args, const std::filesystem::path& logs,
                const std::vector<std::string>& mpirun_options = {"--bind-to", "none"});

struct Finished {
  int code = -1;  ///< exit status, or -1 when it had to be killed or ended by a signal
  double seconds = 0.0;
  std::string out, err;
};

/// Waits up to `timeout_s` for `l` (then kills its whole process group, and the test fails).
Finished Wait(const Launched& l, double timeout_s);

/// Launch and Wait up to 120 s.
Finished Mpirun(int ranks, const std::vector<std::string>& args, const std::filesystem::path& logs);

/// The processes whose parent is `parent`, with the rank mpirun gave each (OMPI_COMM_WORLD_RANK).
std::vector<std::pair<pid_t, int>> Ranks(pid_t parent);

/// The pid of rank `rank` of the job `l`, waiting up to 10 s for it to start (-1 if it did not).
pid_t RankProcess(const Launched& l, int rank);

/// Whether every one of `ranks` is gone (or a zombie waiting for a parent that does not reap); a
/// failure names the one that outlived its job.
void ExpectRanksGone(const std::vector<std::pair<pid_t, int>>& ranks);

}  // namespace quadtune::app::test
