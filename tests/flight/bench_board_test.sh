#!/bin/sh
# flight.bench_board (tests/flight/CMakeLists.txt): the recipe of
# flight/README.md "Flying your airframe" builds and flies. The example
# program (flight/examples/bench_board.cpp: its own VehicleHardware, no truth,
# and fly_main) provisions keys and flies the line scenario's leader as a
# vehicle process; its log equals hfc-fly's on the SIL helicopter in every
# column but the truth, which it logs as unknown (nan), and its summary names
# its hardware.
# Usage: bench_board_test.sh "BOARD_COMMAND" "HFC_FLY_COMMAND" SCENARIO GAINSET
# (commands may carry an emulator prefix: they are split on spaces).
set -eu
board=$1 fly=$2 scenario=$3 gains=$4
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
port=$((30000 + $$ % 15000 * 2))
$board keys "$scenario" --out "$work/keys.json" > /dev/null
for who in board fly; do
  eval "cmd=\$$who"
  mkdir "$work/$who"
  # No ground station: nothing is received, so the flight depends on the hardware alone.
  $cmd vehicle "$scenario" --id leader --gains "$gains" --development-keys --keys "$work/keys.json" --out "$work/$who" \
    --time-scale 1000 --port-base "$port" > "$work/$who.out" 2>&1 || { cat "$work/$who.out"; exit 1; }
  $cmd csv "$work/$who/leader.log" --out "$work/$who/leader.csv" 2> /dev/null
done
grep -q '"hardware": "bench-board"' "$work/board/leader.summary.json" || { echo "FAIL: the board's summary does not name it"; exit 1; }
grep -q '"hardware": "sil"' "$work/fly/leader.summary.json" || { echo "FAIL: hfc-fly's summary does not name the SIL"; exit 1; }
# The truth columns: every value nan for the board, none for the SIL.
truth() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i ~ /^true_(x|y|z|psi) /) c[i] = 1; next }
           { for (i in c) print ($i == "nan" ? "nan" : "known") }' "$1" | sort | uniq -c | awk '{ print $2 }' | tr '\n' ' '
}
[ "$(truth "$work/board/leader.csv")" = "nan " ] || { echo "FAIL: the board logged a truth it has not: $(truth "$work/board/leader.csv")"; exit 1; }
[ "$(truth "$work/fly/leader.csv")" = "known " ] || { echo "FAIL: the SIL logged no truth"; exit 1; }
# Every other column equal, record for record.
rest() { awk -F, -v OFS=, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i ~ /^true_(x|y|z|psi) /) c[i] = 1 } { for (i in c) $i = ""; print }' "$1"; }
rest "$work/board/leader.csv" > "$work/board.rest"
rest "$work/fly/leader.csv" > "$work/fly.rest"
[ "$(wc -l < "$work/board.rest")" -gt 1000 ] || { echo "FAIL: the board's log is short"; exit 1; }
cmp "$work/board.rest" "$work/fly.rest" || { echo "FAIL: the board flew otherwise than hfc-fly on the SIL"; exit 1; }
# Both logs in one table (hfc-fly csv LOG... --out): a vehicle column, and the legend beside it.
$fly csv "$work/board/leader.log" "$work/fly/leader.log" --out "$work/both.csv" 2> /dev/null
[ "$(head -1 "$work/both.csv" | cut -d, -f1-2)" = "vehicle [enum],t [s]" ] || { echo "FAIL: the merged CSV has no vehicle column"; exit 1; }
[ "$(wc -l < "$work/both.csv")" -eq $((2 * $(wc -l < "$work/board.rest") - 1)) ] || { echo "FAIL: the merged CSV lost records"; exit 1; }
[ "$(cut -d, -f1 "$work/both.csv" | sort | uniq -c | awk '{ print $2 }' | tr '\n' ' ')" = "0 1 vehicle " ] || { echo "FAIL: vehicle codes"; exit 1; }
grep -q '"codes":\["'"$work"'/board/leader.log","'"$work"'/fly/leader.log"\]' "$work/both.csv.json" ||
  { echo "FAIL: the legend does not name the two logs"; cat "$work/both.csv.json"; exit 1; }
echo "bench board: $(($(wc -l < "$work/board.rest") - 1)) records equal to hfc-fly's but the truth, which it logs as unknown"
