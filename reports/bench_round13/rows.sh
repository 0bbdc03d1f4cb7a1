#!/bin/bash
# Runs `benches/peers.sh N THREADS SCENE` for each row, ROUNDS times over (row after row, then
# the next round), and closes the log with each row's medians: triax and every peer in
# M particle-steps/s, and the median over the rounds of the ratio triax / peer.
#   bash reports/bench_round13/rows.sh LOG ROUNDS "N THREADS SCENE" ["N THREADS SCENE" ...]
set -uo pipefail
log=$1; rounds=$2; shift 2
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
echo "# $(date -u) commit $(git -C "$ROOT" rev-parse --short HEAD)" >> "$log"
for r in $(seq 1 "$rounds"); do
  for row in "$@"; do
    echo "== round $r: benches/peers.sh $row ($(date -u +%H:%M:%S))" >> "$log"
    # shellcheck disable=SC2086
    bash "$ROOT/benches/peers.sh" $row >> "$log" 2>&1
  done
done
python3 - "$log" <<'PY'
import re, statistics, sys
row, runs = None, {}
for line in open(sys.argv[1]):
    m = re.match(r'== round \d+: benches/peers.sh (.*) \(', line)
    if m:
        row = m.group(1)
        runs.setdefault(row, []).append({})
        continue
    m = re.match(r'(\w+)\s+([0-9.e+]+) particle-steps/s', line)
    if m and row:
        runs[row][-1][m.group(1)] = float(m.group(2)) / 1e6
with open(sys.argv[1], 'a') as out:
    for row, rounds in runs.items():
        codes = sorted({c for r in rounds for c in r if c != 'triax'})
        cells = [f"triax {statistics.median(r['triax'] for r in rounds if 'triax' in r):.2f}"]
        for c in codes:
            both = [r for r in rounds if 'triax' in r and c in r]
            if both:
                med = statistics.median(r[c] for r in both)
                ratio = statistics.median(r['triax'] / r[c] for r in both)
                cells.append(f"{c} {med:.2f} (triax/{c} {ratio:.2f})")
        print(f"# {row}: medians over {len(rounds)} rounds (M/s): " + ", ".join(cells), file=out)
PY
