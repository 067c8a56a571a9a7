#include "io/manifest.hpp"

#include <yaml-cpp/yaml.h>

#include "io/number_text.hpp"

#ifndef QUADTUNE_VERSION
#error "QUADTUNE_VERSION must be defined by the build (app/CMakeLists.txt)"
#endif
#ifndef QUADTUNE_GIT_DESCRIBE
#define QUADTUNE_GIT_DESCRIBE "unknown"
#endif
#ifndef QUADTUNE_BUILD_TYPE
#define QUADTUNE_BUILD_TYPE "unknown"
#endif

namespace quadtune {
namespace {

void EmitStage(YAML::Emitter& y, const char* key, const StageOptions& s, bool enabled) {
  y << YAML::Key << key << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "enabled" << YAML::Value << enabled;
  y << YAML::Key << "algorithm" << YAML::Value << s.algorithm;
  y << YAML::Key << "local_algorithm" << YAML::Value << s.local_algorithm;
  y << YAML::Key << "max_evaluations" << YAML::Value << s.max_evaluations;
  y << YAML::Key << "max_time_s" << YAML::Value << ShortestText(s.max_time_s);
  y << YAML::Key << "relative_x_tolerance" << YAML::Value << ShortestText(s.relative_x_tolerance);
  y << YAML::Key << "relative_f_tolerance" << YAML::Value << ShortestText(s.relative_f_tolerance);
  y << YAML::Key << "seed" << YAML::Value << s.seed;
  y << YAML::Key << "population" << YAML::Value << s.population;
  y << YAML::EndMap;
}

void EmitFiles(YAML::Emitter& y, const char* key, const std::vector<ManifestFile>& files) {
  y << YAML::Key << key << YAML::Value << YAML::BeginMap;
  for (const ManifestFile& f : files) {
    y << YAML::Key << f.role << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "path" << YAML::Value << f.path;
    y << YAML::Key << "sha256" << YAML::Value << f.sha256;
    y << YAML::EndMap;
  }
  y << YAML::EndMap;
}

}  // namespace

std::string QuadtuneVersion() { return QUADTUNE_VERSION; }
std::string GitDescribe() { return QUADTUNE_GIT_DESCRIBE[0] != '\0' ? QUADTUNE_GIT_DESCRIBE : "unknown"; }

std::string CompilerDescription() {
#if defined(__clang__)
  return std::string("Clang ") + __clang_version__;
#elif defined(__GNUC__)
  return std::string("GCC ") + __VERSION__;
#else
  return "unknown compiler";
#endif
}

std::string BuildType() { return QUADTUNE_BUILD_TYPE[0] != '\0' ? QUADTUNE_BUILD_TYPE : "unknown"; }

std::string ShellQuoted(const std::string& a) {
  if (!a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_./=:,+@%") ==
                        std::string::npos) {
    return a;
  }
  std::string quoted = "'";
  for (const char c : a) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::string ManifestYaml(const Manifest& m) {
  YAML::Emitter y;
  y << YAML::Comment("quadtune tune run manifest: the inputs (with the SHA-256 of their bytes), the program and the "
                     "options used, so that the run can be repeated exactly (same inputs and options -> the same "
                     "gains.yaml bytes, for any thread count).")
    << YAML::Newline;
  y << YAML::BeginMap;
  y << YAML::Key << "quadtune" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "version" << YAML::Value << QuadtuneVersion();
  y << YAML::Key << "git_describe_at_configure" << YAML::Value << GitDescribe();
  y << YAML::Key << "compiler" << YAML::Value << CompilerDescription();
  y << YAML::Key << "build_type" << YAML::Value << BuildType();
  y << YAML::EndMap;
  y << YAML::Key << "command_line" << YAML::Value << YAML::DoubleQuoted << m.command_line;
  y << YAML::Key << "repeat" << YAML::Value << YAML::DoubleQuoted << m.repeat;
  EmitFiles(y, "inputs", m.inputs);
  y << YAML::Key << "options" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "threads" << YAML::Value << m.options.threads;
  y << YAML::Key << "budget" << YAML::Value << m.budget_rule;
  EmitStage(y, "global", m.options.global, m.options.run_global);
  EmitStage(y, "local", m.options.local, m.options.run_local);
  y << YAML::EndMap;
  y << YAML::Key << "run" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "resumed" << YAML::Value << m.resumed;
  y << YAML::Key << "resumed_evaluations" << YAML::Value << m.resumed_evaluations;
  y << YAML::Key << "termination" << YAML::Value << m.termination;
  y << YAML::Key << "interrupted" << YAML::Value << m.interrupted;
  y << YAML::Key << "initial_cost" << YAML::Value << ShortestText(m.initial_cost);
  y << YAML::Key << "best_cost" << YAML::Value << ShortestText(m.best_cost);
  y << YAML::Key << "evaluations" << YAML::Value << m.evaluations;
  y << YAML::Key << "cached_evaluations" << YAML::Value << m.cached_evaluations;
  y << YAML::EndMap;
  EmitFiles(y, "outputs", m.outputs);
  y << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

}  // namespace quadtune
