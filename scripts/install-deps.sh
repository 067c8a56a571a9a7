#!/usr/bin/env bash
# Installs quadtune's build and test dependencies from Debian 12 packages (nothing else is downloaded).
# Usage: scripts/install-deps.sh        (as root, or with sudo available)
set -euo pipefail

packages=(
  build-essential cmake
  libeigen3-dev            # Eigen 3.4: core/
  libnlopt-cxx-dev         # NLopt C++ API: optimize/ (tuner)
  libceres-dev             # Ceres 2.1: optimize/ (identification)
  libboost-program-options-dev
  libyaml-cpp-dev          # configs
  libgtest-dev             # tests
  libbenchmark-dev         # bench/
  gnuplot-nox              # plots (PNG/SVG)
  libopenmpi-dev           # MPI (OpenMPI 4.1): `mpirun -np K quadtune validate` (app/mpi_job.cpp); optional, CMake's QUADTUNE_MPI
  openmpi-bin              # mpirun, for running over MPI and for the tests that do (tests/app/validate_mpi_test.cpp)
  clang                    # the fuzz stage of .ci/run: clang 14 builds tests/fuzz as libFuzzer binaries
  libclang-rt-14-dev       # libFuzzer itself (libclang_rt.fuzzer*.a) and the ASan/UBSan runtimes for clang 14
  nlohmann-json3-dev       # tests only: a real JSON parser checks every JSON document quadtune writes
  chromium                 # tests only: headless check of report.html (tests/report/browser.hpp)
  libpng-dev               # tests only: reads chromium's screenshot of report.html
  # chromium only recommends a font (fonts-liberation, not installed with --no-install-recommends); one comes
  # anyway as fontconfig-config's first alternative, named here so that the screenshots show text. Without any
  # font chromium still loads the page, but draws no text at all.
  fonts-dejavu-core
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed" >&2
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
