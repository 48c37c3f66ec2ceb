#!/usr/bin/env bash
# Times scripts/install-deps.sh on a fresh minimal Debian 12 (a debootstrap
# minbase chroot), then a second run (idempotence). Needs root and Debian's
# archive; installs debootstrap on the host if missing. Results: docs/benchmarks.md.
#
# Usage: sudo scripts/fresh-install-time.sh [ROOT_DIR]   (default /tmp/hfc-fresh-root; removed first)
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
root="${1:-/tmp/hfc-fresh-root}"
command -v debootstrap > /dev/null || DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap
rm -rf "$root"
t0=$(date +%s)
debootstrap --variant=minbase bookworm "$root" http://deb.debian.org/debian > "$root.debootstrap.log" 2>&1
t1=$(date +%s)
cp /etc/resolv.conf "$root/etc/resolv.conf"
mount -t proc proc "$root/proc"
trap 'umount "$root/proc" 2> /dev/null || true' EXIT
mkdir -p "$root/src"
(cd "$src" && git ls-files -z scripts | xargs -0 tar cf -) | tar xf - -C "$root/src"
t2=$(date +%s)
chroot "$root" /bin/bash -c 'cd /src && ./scripts/install-deps.sh' > "$root.install.log" 2>&1
t3=$(date +%s)
chroot "$root" /bin/bash -c 'cd /src && ./scripts/install-deps.sh'
t4=$(date +%s)
echo "debootstrap (minbase): $((t1 - t0)) s"
echo "scripts/install-deps.sh on the fresh root: $((t3 - t2)) s (log: $root.install.log)"
echo "second run: $((t4 - t3)) s"
umount "$root/proc"
du -sh -x "$root"
