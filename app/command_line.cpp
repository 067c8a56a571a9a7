#include "app/command_line.hpp"

#include "io/input_error.hpp"

namespace quadtune::app {

namespace po = boost::program_options;

std::optional<po::variables_map> ParseCommandLine(const std::vector<std::string>& args,
                                                  const po::options_description& options, const std::string& help,
                                                  std::ostream& out) {
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(args).options(options).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    throw UsageError(e.what());
  }
  if (vm.count("help")) {
    out << help;
    return std::nullopt;
  }
  return vm;
}

}  // namespace quadtune::app
