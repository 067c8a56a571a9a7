#include "app/mpi_job.hpp"

#include <sched.h>

#include <algorithm>
#include <climits>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>

#if QUADTUNE_HAVE_MPI
// The C API only: OpenMPI's and MPICH's mpi.h otherwise pull in the long-deprecated C++ bindings, whose
// library (libmpi_cxx) MPI::MPI_C does not link.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace quadtune::app {
namespace {

// The size of the job as the launcher put it in the environment (0: not started by a launcher).
// OpenMPI's mpirun sets OMPI_COMM_WORLD_SIZE; PMIx launchers (srun --mpi=pmix, prterun) PMIX_RANK;
// PMI-1/2 launchers (srun --mpi=pmi2, MPICH's hydra) PMI_SIZE.
int LauncherSize() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}) {
    if (const char* v = std::getenv(name); v != nullptr && *v != '\0') return std::atoi(v);
  }
  return std::getenv("PMIX_RANK") != nullptr ? 1 : 0;  // the size comes from MPI itself
}

[[maybe_unused]] int LauncherRank() {  // without MPI only: who prints
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"}) {
    if (const char* v = std::getenv(name); v != nullptr && *v != '\0') return std::atoi(v);
  }
  return 0;
}

// srun started this as one of several tasks of a step, but no MPI plugin joined them (Slurm's
// MpiDefault=none and no --mpi=…): each would be a job of one doing all the work into the same files.
// Then the task's index and the step's task count; otherwise false.
bool UnjoinedSlurmTasks(int& rank, int& ranks) {
  const char* tasks = std::getenv("SLURM_STEP_NUM_TASKS");
  if (LauncherSize() != 0 || tasks == nullptr || std::atoi(tasks) <= 1) return false;
  const char* id = std::getenv("SLURM_PROCID");
  rank = id != nullptr ? std::max(std::atoi(id), 0) : 0;
  ranks = std::atoi(tasks);
  return true;
}

std::string UnjoinedSlurmMessage(int ranks) {
  return "started by srun as one of " + std::to_string(ranks) +
         " tasks that no MPI plugin joined (each would do all the work and write the same files): run "
         "srun --mpi=pmix (scripts/slurm_campaign.sh does), or srun --ntasks=1";
}

}  // namespace

std::string MpiJob::BindingNote(int threads) const {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (LauncherSize() == 0 || threads <= 1 || ::sched_getaffinity(0, sizeof allowed, &allowed) != 0) return "";
  const int cpus = CPU_COUNT(&allowed);
  if (cpus >= threads) return "";
  return "note: the launcher bound this process to " + std::to_string(cpus) + (cpus == 1 ? " CPU" : " CPUs") +
         ", fewer than its " + std::to_string(threads) + " threads, which take turns on it (OpenMPI's mpirun binds " +
         "each rank to a core: add --bind-to none, or --map-by slot:PE=" + std::to_string(threads) + ")";
}

#if QUADTUNE_HAVE_MPI

MpiJob::MpiJob() {
  if (UnjoinedSlurmTasks(rank_, ranks_)) {
    unusable_ = UnjoinedSlurmMessage(ranks_);
    return;
  }
  if (LauncherSize() == 0) return;
  int already = 0;
  MPI_Initialized(&already);
  if (already) return;  // a second job object in one process (never in quadtune itself) stays one process
  // Threads fly the runs inside a rank; only the thread that made the job calls MPI.
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  initialised_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks_);
}

MpiJob::~MpiJob() {
  if (initialised_) MPI_Finalize();
}

namespace {

// Sizes of every rank's bytes, on every rank, and the displacements in one buffer (checked to fit MPI's int).
std::vector<int> Sizes(const std::string& mine, int ranks, std::vector<int>& displacements) {
  const std::uint64_t size = mine.size();
  std::vector<std::uint64_t> all(static_cast<std::size_t>(ranks));
  MPI_Allgather(&size, 1, MPI_UINT64_T, all.data(), 1, MPI_UINT64_T, MPI_COMM_WORLD);
  std::uint64_t total = 0;
  std::vector<int> sizes;
  displacements.clear();
  for (const std::uint64_t s : all) {
    displacements.push_back(static_cast<int>(total));
    total += s;
    // Every rank sees the same sizes, so every rank throws here or none does.
    if (total > static_cast<std::uint64_t>(INT_MAX)) {
      throw std::runtime_error("the ranks' results exceed 2 GiB in one gather: run fewer cases per job");
    }
    sizes.push_back(static_cast<int>(s));
  }
  return sizes;
}

std::vector<std::string> Split(const std::string& buffer, const std::vector<int>& sizes,
                               const std::vector<int>& displacements) {
  std::vector<std::string> parts;
  for (std::size_t r = 0; r < sizes.size(); ++r) {
    parts.push_back(buffer.substr(static_cast<std::size_t>(displacements[r]), static_cast<std::size_t>(sizes[r])));
  }
  return parts;
}

}  // namespace

std::vector<std::string> MpiJob::GatherToFirst(const std::string& mine) const {
  if (!initialised_) return {mine};
  std::vector<int> displacements;
  const std::vector<int> sizes = Sizes(mine, ranks_, displacements);
  std::string buffer;
  if (rank_ == 0) buffer.resize(static_cast<std::size_t>(displacements.back()) + static_cast<std::size_t>(sizes.back()));
  MPI_Gatherv(mine.data(), static_cast<int>(mine.size()), MPI_BYTE, buffer.data(), sizes.data(), displacements.data(),
              MPI_BYTE, 0, MPI_COMM_WORLD);
  if (rank_ != 0) return {};
  return Split(buffer, sizes, displacements);
}

std::vector<std::string> MpiJob::AllGather(const std::string& mine) const {
  if (!initialised_) return {mine};
  std::vector<int> displacements;
  const std::vector<int> sizes = Sizes(mine, ranks_, displacements);
  std::string buffer(static_cast<std::size_t>(displacements.back()) + static_cast<std::size_t>(sizes.back()), '\0');
  MPI_Allgatherv(mine.data(), static_cast<int>(mine.size()), MPI_BYTE, buffer.data(), sizes.data(),
                 displacements.data(), MPI_BYTE, MPI_COMM_WORLD);
  return Split(buffer, sizes, displacements);
}

void MpiJob::Abort(int code) const {
  if (initialised_) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

#else  // built without MPI: always one process

MpiJob::MpiJob() {
  if (UnjoinedSlurmTasks(rank_, ranks_)) {
    unusable_ = UnjoinedSlurmMessage(ranks_);
    return;
  }
  if (LauncherSize() > 1 || LauncherRank() > 0) {
    rank_ = LauncherRank();
    ranks_ = std::max(LauncherSize(), rank_ + 1);
    unusable_ = "this quadtune was built without MPI, but started as one of " + std::to_string(ranks_) +
                " processes by an MPI launcher (each would do all the work and write the same files): rebuild it "
                "with MPI (libopenmpi-dev) or run it without mpirun";
  }
}

MpiJob::~MpiJob() = default;

std::vector<std::string> MpiJob::GatherToFirst(const std::string& mine) const { return {mine}; }
std::vector<std::string> MpiJob::AllGather(const std::string& mine) const { return {mine}; }
void MpiJob::Abort(int code) const { std::exit(code); }

#endif

}  // namespace quadtune::app
