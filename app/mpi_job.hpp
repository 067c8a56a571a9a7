// The processes of one `mpirun -np K quadtune …` job, as far as the commands need them: which one this
// is, how many there are, byte strings gathered in rank order (to rank 0, or to every rank), ending the
// whole job when one rank cannot go on with the others. MPI-free: app/mpi_job.cpp is
// the only translation unit that includes mpi.h, and it has a one-process form when quadtune is built
// without MPI (QUADTUNE_MPI=OFF, or no MPI found). MPI is initialised only when the process was started
// by an MPI launcher (OMPI_COMM_WORLD_SIZE, PMIX_RANK or PMI_SIZE in the environment), so a plain
// `quadtune …` never touches MPI; it is finalised when the job object goes (every exit path).
#pragma once

#include <string>
#include <vector>

namespace quadtune::app {

class MpiJob {
 public:
  /// Joins the MPI job when started by a launcher; otherwise one process. A build without MPI started
  /// as several processes by a launcher is not usable(): each would do all the work.
  MpiJob();
  ~MpiJob();
  MpiJob(const MpiJob&) = delete;
  MpiJob& operator=(const MpiJob&) = delete;

  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int ranks() const { return ranks_; }
  /// Empty, or why this process cannot take part (what to print, once, by rank 0).
  [[nodiscard]] const std::string& unusable() const { return unusable_; }

  /// Started by a launcher that bound this process to fewer CPUs than `threads` (OpenMPI's mpirun binds
  /// each rank to one core when there are at least as many cores as ranks): a note saying so and how to
  /// undo it, else "". The threads would take turns on the CPUs they were given.
  [[nodiscard]] std::string BindingNote(int threads) const;
  /// Every rank passes its bytes; rank 0 gets all of them in rank order, the others an empty vector.
  /// Collective: every rank must call it. Throws std::runtime_error if the total exceeds 2 GiB.
  [[nodiscard]] std::vector<std::string> GatherToFirst(const std::string& mine) const;
  /// Every rank passes its bytes and gets every rank's, in rank order. Collective, as GatherToFirst.
  [[nodiscard]] std::vector<std::string> AllGather(const std::string& mine) const;
  /// Ends every process of the job with exit code `code` (MPI_Abort; the launcher reports it): for a
  /// rank that can no longer take part in what the others wait for. Alone, std::exit(code).
  [[noreturn]] void Abort(int code) const;

 private:
  int rank_ = 0;
  int ranks_ = 1;
  bool initialised_ = false;
  std::string unusable_;
};

}  // namespace quadtune::app
