#!/usr/bin/env bash
# The onboard program cross-built for a 64-bit ARM onboard computer
# (cmake/aarch64-linux-gnu.cmake, flight-only: no design library), its tests
# run under qemu-user, and its flights compared with the native build's:
# the same scenario and seed must give the same flight (log_compare: every
# discrete field equal at every record, continuous fields within 1e-6
# relative). Not bit for bit, and why (docs/flight.md "Other machines"):
# aarch64 GCC contracts a * b + c into fused multiply-adds by default, and
# Eigen's NEON kernels and glibc's aarch64 libm round differently from SSE2's
# in the last bit; the closed loop carries them (measured: up to 3.3e-9).
# Timings under emulation mean nothing and are not reported.
#
# Usage: scripts/aarch64-check.sh [NATIVE_BUILD_DIR] [CROSS_BUILD_DIR]
#   (defaults build, build-aarch64; run after the README's test command, which
#   exports NATIVE_BUILD_DIR/test_gainsets). Installs what it needs with
#   apt-get (idempotent): the cross toolchain, qemu-user, and the target's
#   libsodium and GoogleTest as arm64 multiarch packages.
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
native="$(cd "${1:-$src/build}" && pwd)"
out="${2:-$src/build-aarch64}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
missing=()
for p in crossbuild-essential-arm64 qemu-user libsodium-dev:arm64 libgtest-dev:arm64; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "aarch64-check: installing ${missing[*]}"
  dpkg --print-foreign-architectures | grep -qx arm64 || $SUDO dpkg --add-architecture arm64
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" > /dev/null
fi
gains="$native/test_gainsets"
[ -f "$gains/flight_test_2d.json" ] || { echo "aarch64-check: $gains is missing: run the README's test command first" >&2; exit 2; }
cmake -S "$src" -B "$out" -DCMAKE_TOOLCHAIN_FILE="$src/cmake/aarch64-linux-gnu.cmake" -DCMAKE_BUILD_TYPE=Release -DHFC_FLIGHT_ONLY=ON \
  -DHFC_TEST_GAINSET_DIR="$gains" -DCMAKE_DISABLE_FIND_PACKAGE_NLopt=ON -DCMAKE_DISABLE_FIND_PACKAGE_OpenCV=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_LAPACK=ON -DCMAKE_DISABLE_FIND_PACKAGE_PkgConfig=ON > "$out.configure.log" 2>&1 ||
  { echo "aarch64-check: configure failed (see $out.configure.log)" >&2; exit 2; }
cmake --build "$out" -j2 > "$out.build.log" 2>&1 || { echo "aarch64-check: build failed (see $out.build.log)" >&2; exit 2; }
file "$out/flight/hfc-fly" | grep -q "ARM aarch64" || { echo "aarch64-check: $out/flight/hfc-fly is not an aarch64 binary" >&2; exit 2; }
# The flight tests under qemu (CMAKE_CROSSCOMPILING_EMULATOR), but the timing-based multi-process one.
ctest --test-dir "$out" -LE process -j2 --output-on-failure
# The same flights on both machines.
cmake --build "$native" --target log_compare hfc-fly > /dev/null
runs="$(mktemp -d)"
for run in "section54_line flight_test_2d" "section54_3d formation_3d" "chapter3_mission single_vehicle" "synthetic_line synthetic_coupled" "lynx_line lynx" "wedge_4_line wedge_4" "wedge_4_line_abreast wedge_4_hold" "wedge_4_line_abreast_on_ring1 wedge_4_hold" "column_4_chain_line column_4_chain"; do
  read -r scenario gain_set <<< "$run"
  for m in native cross; do
    fly="$native/flight/hfc-fly"
    [ "$m" = cross ] && fly="qemu-aarch64 -L /usr/aarch64-linux-gnu $out/flight/hfc-fly"
    $fly run "$src/data/scenarios/$scenario.json" --gains "$gains/$gain_set.json" --development-keys --out "$runs/$m/$scenario" > /dev/null 2>&1 ||
      { echo "aarch64-check: $m hfc-fly failed on $scenario" >&2; exit 1; }
  done
  for log in "$runs/native/$scenario"/*.log; do
    echo -n "aarch64-check: $scenario $(basename "$log"): "
    "$native/tests/log_compare" "$log" "$runs/cross/$scenario/$(basename "$log")" ||
      { echo "aarch64-check: $scenario flies differently on aarch64" >&2; exit 1; }
  done
done
echo "aarch64-check: passed (aarch64 build, its tests under qemu, the same flights as native)"
