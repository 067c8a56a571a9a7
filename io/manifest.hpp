// manifest.yaml of `quadtune tune`: what is needed to repeat a run exactly and to check that it was
// repeated — the inputs with the SHA-256 of their bytes, the program (version, git describe at
// configure time, compiler, build type), the options actually used, the command line, and the hashes
// of the outputs.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "optimize/tuner.hpp"

namespace quadtune {

struct ManifestFile {
  std::string role;  ///< "problem", "airframe", "gains" (inputs) or the output's file name
  std::string path;
  std::string sha256;
};

struct Manifest {
  std::string command_line;  ///< as typed (quadtune tune …)
  std::string repeat;        ///< a command that repeats the run from scratch
  std::vector<ManifestFile> inputs;
  TunerOptions options;
  std::string budget_rule;  ///< how the budgets came about ("problem file", "--budget 60 split 2:1", …)
  bool resumed = false;
  int resumed_evaluations = 0;
  std::string termination;
  bool interrupted = false;
  double initial_cost = 0.0, best_cost = 0.0;
  int evaluations = 0, cached_evaluations = 0;
  std::vector<ManifestFile> outputs;
};

/// The project version (CMake's PROJECT_VERSION).
std::string QuadtuneVersion();
/// `git describe --always --dirty` of the source tree when the build was configured, or "unknown".
std::string GitDescribe();
/// The compiler that built this program, e.g. "GCC 12.2.0".
std::string CompilerDescription();
std::string BuildType();

std::string ManifestYaml(const Manifest& manifest);

/// `argument` quoted for a POSIX shell when it needs it.
std::string ShellQuoted(const std::string& argument);

}  // namespace quadtune
