// The command-line parsing every subcommand shares (Boost.Program_options).
#pragma once

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <boost/program_options.hpp>

namespace quadtune::app {

/// Parses `args` against `options`; a bad command line throws UsageError (exit code 2): an unknown option,
/// a word that is no option's value ("unexpected argument 'extra'"), a number option that is not finite
/// ("--start: expected a finite number, found nan"). With --help it prints `help` on `out` and returns
/// nothing: the command then exits 0.
std::optional<boost::program_options::variables_map> ParseCommandLine(
    const std::vector<std::string>& args, const boost::program_options::options_description& options,
    const std::string& help, std::ostream& out);

/// The command as typed, for reports and manifests: "quadtune <command> <args…>", each argument quoted for a
/// POSIX shell when it needs it.
std::string TypedCommand(const std::string& command, const std::vector<std::string>& args);

/// A path as reports, manifests and JSON name it: absolute and lexically normal.
std::string AbsolutePathText(const std::filesystem::path& path);

}  // namespace quadtune::app
