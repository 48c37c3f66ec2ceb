#!/usr/bin/env bash
# The flight, gain-set and shared-utility tests under AddressSanitizer and
# UndefinedBehaviorSanitizer: a Debug build (assertions on, Eigen's size
# asserts included) of the flight-only configuration (HFC_FLIGHT_ONLY, so no
# design library is found, built or linked; Ipopt's pkg-config, NLopt, LAPACK
# and OpenCV are made unfindable to prove it), flying the gain sets a full build's
# "gainsets" fixture exported. Any sanitizer report fails its test.
#
# Usage: scripts/sanitizer-check.sh [FULL_BUILD_DIR] [SANITIZER_BUILD_DIR]
#   (defaults: build, build-sanitize; run after the README's test command,
#   which exports FULL_BUILD_DIR/test_gainsets). About 5 min on 2 cores.
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
full="$(cd "${1:-$src/build}" && pwd)"
out="${2:-$src/build-sanitize}"
gains="$full/test_gainsets"
for g in single_vehicle flight_test_2d flight_test_2d_accel formation_3d formation_3d_accel simulation_2d synthetic_coupled lynx wedge_4 wedge_4_hold flight_test_2d_hold ring_8 column_4_chain; do
  [ -f "$gains/$g.json" ] || { echo "sanitizer-check: $gains/$g.json is missing: run the README's test command first" >&2; exit 2; }
done
# The design libraries are made unfindable: the flight side must not look for them.
no_design_libs=(-DCMAKE_DISABLE_FIND_PACKAGE_NLopt=ON -DCMAKE_DISABLE_FIND_PACKAGE_OpenCV=ON
  -DCMAKE_DISABLE_FIND_PACKAGE_LAPACK=ON -DCMAKE_DISABLE_FIND_PACKAGE_PkgConfig=ON)
# First the onboard program alone, as a vehicle would build it: no tests, and
# nlohmann, GoogleTest and Google Benchmark unfindable too (only a compiler
# and Eigen); hfc-fly must build and answer its usage (exit 2).
bare="$out-bare"
cmake -S "$src" -B "$bare" -DCMAKE_BUILD_TYPE=Release -DHFC_FLIGHT_ONLY=ON -DHFC_BUILD_TESTS=OFF -DHFC_BUILD_BENCHMARKS=OFF \
  "${no_design_libs[@]}" -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON -DCMAKE_DISABLE_FIND_PACKAGE_GTest=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_benchmark=ON > "$bare.configure.log" 2>&1 ||
  { echo "sanitizer-check: the bare flight-only configure failed (see $bare.configure.log)" >&2; exit 2; }
cmake --build "$bare" -j2 --target hfc-fly > "$bare.build.log" 2>&1 ||
  { echo "sanitizer-check: the bare flight-only build failed (see $bare.build.log)" >&2; exit 2; }
set +e
"$bare/flight/hfc-fly" > /dev/null 2>&1
rc=$?
set -e
[ "$rc" -eq 2 ] || { echo "sanitizer-check: the bare flight-only hfc-fly exited $rc, expected its usage (2)" >&2; exit 2; }
echo "sanitizer-check: flight-only build without nlohmann, GoogleTest, NLopt, OpenCV, LAPACK: hfc-fly built"
cmake -S "$src" -B "$out" -DCMAKE_BUILD_TYPE=Debug -DHFC_FLIGHT_ONLY=ON -DHFC_SANITIZE=ON "${no_design_libs[@]}" \
  -DHFC_TEST_GAINSET_DIR="$gains" > "$out.configure.log" 2>&1 ||
  { echo "sanitizer-check: configure failed (see $out.configure.log)" >&2; exit 2; }
cmake --build "$out" -j2 > "$out.build.log" 2>&1 ||
  { echo "sanitizer-check: build failed (see $out.build.log)" >&2; exit 2; }
# Every test of that build (the flight tests, the shared utilities of common/,
# the include checks) but the multi-process one (label "process"), which is
# timing-based: it runs in the main suite only.
export ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir "$out" -LE process -j2 --output-on-failure
