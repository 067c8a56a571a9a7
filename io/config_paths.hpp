// Where the bundled configs live: $QUADTUNE_CONFIG_DIR if set, else the source tree's configs/
// (compile definition QUADTUNE_CONFIG_DIR).
#pragma once

#include <filesystem>
#include <string_view>

namespace quadtune {

std::filesystem::path BundledConfigDir();
/// configs/airframes/paper_table1.yaml: the default --airframe.
std::filesystem::path DefaultAirframePath();
/// configs/gains/<family>_<airframe>.yaml.
std::filesystem::path BundledGainsPath(std::string_view family, std::string_view airframe_name);

}  // namespace quadtune
