// Problem YAML (io/problem_file.hpp): ReadProblemFile on the input as problems/input.yaml in a folder
// whose airframes/ and gains/ are the bundled configs (symbolic links), so that the seeds from
// configs/problems, which name ../airframes/… and ../gains/…, resolve as they do in the source tree.
#include <system_error>

#include "io/problem_file.hpp"
#include "tests/fuzz/fuzz_target.hpp"

#ifndef QUADTUNE_FUZZ_CONFIG_DIR
#error "QUADTUNE_FUZZ_CONFIG_DIR: the source tree's configs/ (tests/fuzz/CMakeLists.txt sets it)"
#endif

extern "C" int QUADTUNE_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  return quadtune::fuzz::Run(data, size, 1 << 20, [](std::string_view bytes) {
    static const bool linked = [] {
      for (const char* folder : {"airframes", "gains"}) {
        std::error_code ec;
        std::filesystem::create_directory_symlink(std::filesystem::path(QUADTUNE_FUZZ_CONFIG_DIR) / folder,
                                                  quadtune::fuzz::ScratchDir() / folder, ec);
      }
      return true;
    }();
    (void)linked;
    (void)quadtune::ReadProblemFile(quadtune::fuzz::InputFile(bytes, "problems/input.yaml"));
  });
}
