// Where the bundled configs (airframes/, gains/, problems/) live, first match wins:
//   1. $QUADTUNE_CONFIG_DIR, when set and not empty (taken as given, even if it does not exist, so a
//      mistyped value shows up as a missing file instead of silently falling through);
//   2. <folder of the running executable>/../share/quadtune/configs, when that folder exists: the
//      layout `cmake --install build --prefix P` writes (P/bin/quadtune, P/share/quadtune/configs),
//      so an installed prefix can be moved anywhere; the executable is found through /proc/self/exe
//      (Linux), and this step is skipped when that cannot be read;
//   3. the source tree's configs/ (compile definition QUADTUNE_CONFIG_DIR), so that a binary in the
//      build folder works without installing.
#pragma once

#include <filesystem>
#include <functional>
#include <string_view>

namespace quadtune {

/// The rule above as a pure function, for tests.
/// @param env_value the value of $QUADTUNE_CONFIG_DIR; empty when unset or empty
/// @param executable the running executable's absolute path; empty when unknown
/// @param compiled_in the source tree's configs/ the build was configured with
/// @param is_directory whether a candidate folder exists
[[nodiscard]] std::filesystem::path ResolveConfigDir(
    std::string_view env_value, const std::filesystem::path& executable, const std::filesystem::path& compiled_in,
    const std::function<bool(const std::filesystem::path&)>& is_directory);

/// The running executable's path (read from /proc/self/exe), or an empty path when it cannot be read.
[[nodiscard]] std::filesystem::path RunningExecutablePath();

/// ResolveConfigDir for this process: the environment, this executable, this build, the file system.
std::filesystem::path BundledConfigDir();
/// configs/airframes/paper_table1.yaml: the default --airframe.
std::filesystem::path DefaultAirframePath();
/// configs/gains/<family>_<airframe>.yaml.
std::filesystem::path BundledGainsPath(std::string_view family, std::string_view airframe_name);

}  // namespace quadtune
