// checkpoint.csv of `quadtune tune`: every evaluation of a run, appended and flushed as it happens, so
// that a stopped run can be resumed exactly. The tuner is deterministic for its seed, so a resumed run
// asks for the same points again; the stored ones are answered from here (the tuner's `cached` hook)
// instead of being flown, and the search fast-forwards to where it stopped.
//   line 1: # quadtune tune checkpoint v1 fingerprint=<SHA-256 of the inputs>
//   line 2: <parameter 1>,…,<parameter n>,cost,g…      (g: constraint values, as many as stored)
//   then one row per evaluation; numbers as the shortest text that reads back exactly (inf, -inf, nan)
#pragma once

#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "optimize/tuner.hpp"

namespace quadtune {

class Checkpoint {
 public:
  enum class Mode { kCreate, kResume };
  /// kCreate starts `path` afresh (replacing a file there). kResume reads it first: it must be a
  /// checkpoint with the same `fingerprint` and parameter names (else InputError naming FILE:LINE),
  /// whose rows hold only what an evaluation writes (finite parameters and cost; constraint values
  /// finite or -inf: else InputError naming FILE:LINE:COLUMN); an incomplete last row (a run killed
  /// mid-write) is dropped. Then new evaluations are appended.
  /// `writes` false: the file is read (kResume) but never created, cut or written; Record keeps the
  /// evaluations in memory only (the ranks of an MPI tune but rank 0, which alone writes the file).
  Checkpoint(std::filesystem::path path, Mode mode, const std::string& fingerprint,
             const std::vector<std::string>& parameter_names, bool writes = true);

  /// The stored result for exactly this point, if any.
  [[nodiscard]] std::optional<StoredEvaluation> Find(const Eigen::VectorXd& x) const;
  /// Appends one evaluation and flushes it. Throws InputError on a write error.
  void Record(const Eigen::VectorXd& x, const StoredEvaluation& result);
  /// Evaluations read from the file when resuming.
  [[nodiscard]] int resumed() const { return resumed_; }
  /// SHA-256 of the rows read when resuming (what the ranks of an MPI tune compare to agree).
  [[nodiscard]] const std::string& resumed_sha256() const { return resumed_sha256_; }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::ofstream out_;
  std::map<std::vector<double>, StoredEvaluation> stored_;
  int resumed_ = 0;
  bool writes_ = true;
  std::string resumed_sha256_;
};

/// The first line of a checkpoint for `fingerprint`.
std::string CheckpointFirstLine(const std::string& fingerprint);

}  // namespace quadtune
