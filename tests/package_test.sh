#!/bin/sh
# package.flight (tests/CMakeLists.txt): the Debian packages of this build are
# made; hfc-flight depends on no design library and holds no design program;
# unpacked into a scratch root (nothing is installed on this machine), its
# hfc-fly flies its own Section 5.4 line scenario, bit for bit as the build's
# hfc-fly flies the source tree's.
# Usage: package_test.sh BUILD_DIR INSTALL_PREFIX GAINSET_DIR SOURCE_DIR
set -eu
build=$1 prefix=$2 gains=$3 src=$4
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
(cd "$build" && cpack -G DEB -B "$work/pkg" > "$work/cpack.log" 2>&1) || { cat "$work/cpack.log"; exit 1; }
deb=$(ls "$work"/pkg/hfc-flight_*.deb)
ls "$work"/pkg/hfc-workbench_*.deb > /dev/null || { echo "no hfc-workbench package"; exit 1; }
deps=$(dpkg-deb -f "$deb" Depends)
echo "hfc-flight: $(du -k "$deb" | cut -f1) kB, Depends: $deps"
for lib in ipopt nlopt opencv lapack slicot gfortran; do
  case "$deps" in *"$lib"*) echo "FAIL: hfc-flight depends on $lib"; exit 1 ;; esac
done
if dpkg-deb -c "$deb" | grep -Eq 'bin/hfc-(design|campaign)$'; then echo "FAIL: hfc-flight holds a design program"; exit 1; fi
dpkg-deb -x "$deb" "$work/root"
root="$work/root$prefix"
"$root/bin/hfc-fly" run "$root/share/hfc/scenarios/section54_line.json" --gains "$gains/flight_test_2d.json" --development-keys \
  --out "$work/installed" > "$work/installed.log" 2>&1 || { cat "$work/installed.log"; exit 1; }
"$build/flight/hfc-fly" run "$src/data/scenarios/section54_line.json" --gains "$gains/flight_test_2d.json" --development-keys \
  --out "$work/tree" > /dev/null 2>&1
for v in leader follower; do
  cmp "$work/installed/$v.log" "$work/tree/$v.log" || { echo "FAIL: the installed program flew $v differently"; exit 1; }
done
grep -q '"time_to_ring1_s": [0-9]' "$work/installed/summary.json" || { echo "FAIL: the installed follower never reached ring 1"; exit 1; }
[ -f "$root/lib/systemd/system/hfc-vehicle@.service" ] || { echo "FAIL: no systemd unit"; exit 1; }
echo "package.flight: passed"
