// The C99 header `quadtune export --format c` writes: a `static const dclipid_params_t DCLIPID_PARAMS`
// initialiser (designated, in field order, so that C++20 reads it too) for firmware/dclipid/dclipid.h.
#pragma once

#include <filesystem>
#include <string>

#include "firmware/parameters.hpp"

namespace quadtune {

std::string CHeaderText(const ExportPlan& plan, const ExportSource& source);

/// Reads a header written by CHeaderText (the `.field = value,` lines, arrays flattened to
/// field[i] / field[i][j]). Throws InputError "FILE:LINE: …" for a field line that does not parse.
CurrentFile ReadCCurrent(const std::filesystem::path& path);

}  // namespace quadtune
