// quadtune: the command-line front end (see app/cli.hpp).
#include <csignal>
#include <iostream>

#include "app/cli.hpp"

int main(int argc, char** argv) {
  // A file-size limit (ulimit -f, a full quota) would kill the process by SIGXFSZ in the middle of a
  // write; ignored, the write fails with EFBIG and the command reports it as one line, its outputs
  // left unwritten (io/output_file) and a checkpoint resumable.
  std::signal(SIGXFSZ, SIG_IGN);
  return quadtune::app::RunCli(argc, argv, std::cout, std::cerr);
}
