#include "io/config_paths.hpp"

#include <cstdlib>
#include <string>
#include <system_error>

#ifndef QUADTUNE_CONFIG_DIR
#error "QUADTUNE_CONFIG_DIR must be defined by the build (io/CMakeLists.txt)"
#endif

namespace quadtune {

std::filesystem::path ResolveConfigDir(std::string_view env_value, const std::filesystem::path& executable,
                                       const std::filesystem::path& compiled_in,
                                       const std::function<bool(const std::filesystem::path&)>& is_directory) {
  if (!env_value.empty()) return std::filesystem::path(env_value);
  if (!executable.empty()) {
    // The install rules put the executable in bin/ and the configs in share/quadtune/configs (root
    // CMakeLists.txt). /proc/self/exe has its symbolic links resolved, so ".." here is the real parent.
    const std::filesystem::path installed =
        (executable.parent_path() / ".." / "share" / "quadtune" / "configs").lexically_normal();
    if (is_directory(installed)) return installed;
  }
  return compiled_in;
}

std::filesystem::path RunningExecutablePath() {
  std::error_code error;
  std::filesystem::path executable = std::filesystem::read_symlink("/proc/self/exe", error);
  // No /proc (another system, a sandbox): the install-relative step is skipped, not an error.
  if (error || !executable.is_absolute()) return {};
  return executable;
}

std::filesystem::path BundledConfigDir() {
  const char* env = std::getenv("QUADTUNE_CONFIG_DIR");
  return ResolveConfigDir(env != nullptr ? env : "", RunningExecutablePath(), QUADTUNE_CONFIG_DIR,
                          [](const std::filesystem::path& folder) {
                            std::error_code error;  // unreadable counts as absent
                            return std::filesystem::is_directory(folder, error);
                          });
}

std::filesystem::path DefaultAirframePath() { return BundledConfigDir() / "airframes" / "paper_table1.yaml"; }

std::filesystem::path BundledGainsPath(std::string_view family, std::string_view airframe_name) {
  return BundledConfigDir() / "gains" / (std::string(family) + "_" + std::string(airframe_name) + ".yaml");
}

}  // namespace quadtune
