#!/usr/bin/env bash
# Installs the Debian packages hfc builds against, and only those missing.
# Idempotent: a second run installs nothing and exits 0.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev            # linear algebra (Eigen 3.4)
  libsodium-dev            # flight/: the links' authentication (crypto_auth)
  liblapack-dev libblas-dev gfortran  # ordered real Schur (dgees) for the Riccati solvers
  coinor-libipopt-dev      # vertex optimisation (formation abstraction)
  libnlopt-cxx-dev         # weight calibration, vertex optimisation
  # plots/: PNG and video encoding; the four modules used, not libopencv-dev (which pulls every module and VTK)
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-videoio-dev
  libcairo2-dev fonts-dejavu-core  # plots/: every figure drawn by cairo (raster, SVG, PDF) in DejaVu Sans
  poppler-utils libxml2-utils  # tests: pdfinfo/pdftotext/pdftoppm read the PDFs, xmllint the SVGs
  nlohmann-json3-dev       # JSON specs, reports, gain sets
  libcli11-dev             # hfc-fly's command line (header-only; the flight-only and aarch64 builds use it too)
  libgtest-dev libgmock-dev googletest
  libbenchmark-dev         # benchmarks (Google Benchmark)
  libslicot-dev            # independent oracle in tests and benchmarks (SB02MD, AB13DD)
  clang-14 libclang-rt-14-dev  # libFuzzer + sanitizers for the gain-set loader fuzz target
  chromium                 # headless browser test of the HTML stability-margin report
  graphviz                 # automata figures in the report (dot)
  octave octave-control    # independent oracle in tests: the control package's margin()
  libopenmpi-dev openmpi-bin  # hfc-campaign across ranks (mpirun); tested with -np 2
  libmatio-dev             # hfc-design mat: MAT-files for MATLAB/Octave (read back by octave-cli in tests)
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
