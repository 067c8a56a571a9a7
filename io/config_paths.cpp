#include "io/config_paths.hpp"

#include <cstdlib>
#include <string>

#ifndef QUADTUNE_CONFIG_DIR
#error "QUADTUNE_CONFIG_DIR must be defined by the build (app/CMakeLists.txt)"
#endif

namespace quadtune {

std::filesystem::path BundledConfigDir() {
  const char* env = std::getenv("QUADTUNE_CONFIG_DIR");
  if (env != nullptr && env[0] != '\0') return std::filesystem::path(env);
  return std::filesystem::path(QUADTUNE_CONFIG_DIR);
}

std::filesystem::path DefaultAirframePath() { return BundledConfigDir() / "airframes" / "paper_table1.yaml"; }

std::filesystem::path BundledGainsPath(std::string_view family, std::string_view airframe_name) {
  return BundledConfigDir() / "gains" / (std::string(family) + "_" + std::string(airframe_name) + ".yaml");
}

}  // namespace quadtune
