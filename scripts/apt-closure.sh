#!/usr/bin/env bash
# The Debian dependency closure (Depends and Pre-Depends, no Recommends) of the packages given:
# how many, their download and installed sizes as the archive states them (an upper bound:
# every alternative of a virtual package is counted). docs/benchmarks.md "Install size".
list=$(mktemp)
trap 'rm -f "$list"' EXIT
apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts --no-breaks --no-replaces --no-enhances "$@" 2>/dev/null |
  grep -v '^ ' | grep -v '<' | sort -u > "$list"
n=$(wc -l < "$list")
xargs apt-cache show --no-all-versions < "$list" 2>/dev/null |
  awk -v n="$n" '/^Installed-Size:/{i+=$2} /^Size:/{d+=$2} END{printf "%d packages, %.0f MiB download, %.0f MiB installed\n", n, d/1048576, i/1024}'
