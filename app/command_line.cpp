#include "app/command_line.hpp"

#include <cmath>

#include <boost/any.hpp>

#include "io/input_error.hpp"
#include "io/manifest.hpp"
#include "io/number_text.hpp"

namespace quadtune::app {

namespace po = boost::program_options;

std::optional<po::variables_map> ParseCommandLine(const std::vector<std::string>& args,
                                                  const po::options_description& options, const std::string& help,
                                                  std::ostream& out) {
  po::variables_map vm;
  try {
    const po::parsed_options parsed = po::command_line_parser(args).options(options).run();
    // With no positional options declared, Boost keeps a word that is no option's value as a nameless
    // option and store() drops it: a stray word (or a second value after --command A) would be ignored.
    for (const po::option& o : parsed.options) {
      if (o.string_key.empty()) {
        throw UsageError("unexpected argument " + Quoted(o.original_tokens.empty() ? "" : o.original_tokens.front()) +
                         ": expected options only (--name value)");
      }
    }
    po::store(parsed, vm);
    po::notify(vm);
  } catch (const po::error& e) {
    throw UsageError(e.what());
  }
  if (vm.count("help")) {
    out << help;
    return std::nullopt;
  }
  // Boost reads "nan", "inf" and "-inf" as numbers; no number of any command means them. An empty text
  // means nothing either: `--out ''` wrote into the current folder (identify) or failed naming no file.
  for (const auto& [name, value] : vm) {
    const double* number = boost::any_cast<double>(&value.value());
    if (number && !std::isfinite(*number)) {
      throw UsageError("--" + name + ": expected a finite number, found " + ShortestText(*number));
    }
    const std::string* text = boost::any_cast<std::string>(&value.value());
    if (text && text->empty()) throw UsageError("--" + name + ": expected a value, found an empty one ('')");
  }
  return vm;
}

std::string TypedCommand(const std::string& command, const std::vector<std::string>& args) {
  std::string line = "quadtune " + command;
  for (const std::string& a : args) line += " " + ShellQuoted(a);
  return line;
}

std::string AbsolutePathText(const std::filesystem::path& path) {
  return std::filesystem::absolute(path).lexically_normal().string();
}

}  // namespace quadtune::app
