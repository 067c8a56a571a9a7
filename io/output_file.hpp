// An output file that appears only when complete: it is written to a hidden temporary file in the
// target's folder and renamed onto the target by Commit(). An existing target is never replaced
// unless `overwrite` (--force) is set, and then only a regular file (never a symlink, FIFO or device); a run
// that fails before Commit() leaves nothing behind (not even the folders created for the target). The
// temporary (.NAME.tmp-PID-XXXXXX) is synced to disk before the rename; one left by a killed process is
// removed by the next OutputFile for the same target.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace quadtune {

class OutputFile {
 public:
  /// Checks the target now (before any work is done) and creates its missing folders. Throws
  /// InputError if the target exists and `overwrite` is false, if it is a folder, or if its folder
  /// cannot be created.
  OutputFile(std::filesystem::path target, bool overwrite);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  /// The stream writing the temporary file (opened on first use).
  std::ofstream& stream();
  /// The temporary file, for writers that take a path (e.g. gnuplot).
  [[nodiscard]] const std::filesystem::path& temp_path() const { return temp_; }
  [[nodiscard]] const std::filesystem::path& path() const { return target_; }
  /// Closes the stream and moves the temporary file onto the target. Throws InputError on failure
  /// (write error, or a file that appeared at the target meanwhile without `overwrite`).
  void Commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  std::filesystem::path created_folder_;  // the outermost folder this object created, if any
  bool overwrite_ = false;
  bool committed_ = false;
  std::ofstream stream_;
};

/// The InputError for an existing output without --force (shared with the plot writer).
[[noreturn]] void ThrowExists(const std::filesystem::path& target);

/// An --out folder: throws InputError when `dir` exists and is not a folder.
void RequireOutputFolder(const std::filesystem::path& dir);
/// ... and, for commands that fill a whole folder, when it has entries (the caller skips this with --force).
void RequireEmptyOutputFolder(const std::filesystem::path& dir);

}  // namespace quadtune
