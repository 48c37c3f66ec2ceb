#!/bin/bash
# Campaign scaling on this machine: 200 samples of data/campaigns/section54_line.json (120 s each, no search),
# 1 thread, 2 threads, 2 MPI ranks x 1 thread; interleaved, 3 rounds.
# Run from the repository root after the build and `ctest -R gainsets.export`.
set -u
SPEC=data/campaigns/section54_line.json OUT=$(mktemp -d)/run
G=${GAINS:-build/test_gainsets/flight_test_2d.json}; E=${CAMPAIGN:-build/design/hfc-campaign}
for r in 1 2 3; do
  for mode in t1 t2 mpi; do
    rm -rf "$OUT"; s=$(date +%s.%N)
    case $mode in
      t1) $E "$SPEC" --gains $G --out "$OUT" --threads 1 --no-search --quiet >/dev/null;;
      t2) $E "$SPEC" --gains $G --out "$OUT" --threads 2 --no-search --quiet >/dev/null;;
      mpi) mpirun --allow-run-as-root --oversubscribe -np 2 $E "$SPEC" --gains $G --out "$OUT" --threads 1 --no-search --quiet >/dev/null 2>&1;;
    esac
    e=$(date +%s.%N); awk -v r=$r -v m=$mode -v s=$s -v e=$e 'BEGIN { printf "%s %s %.2f s\n", r, m, e - s }'
  done
done
