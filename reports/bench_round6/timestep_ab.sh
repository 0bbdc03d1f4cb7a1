#!/bin/bash
# The timestep estimate, A/B: the main job's calibrated hydrostone scene (1800 balls, 10/s) at
# 300 and 1000 psi over packings 1-13, with PFC's per-ball step (safety 0.8 and 0.4) and the
# network step (safety 0.8); prints the paired mean differences of the peaks (%, with their
# standard errors), the mean steps and the mean consolidation and shearing wall time per variant.
# Usage: bash reports/bench_round6/timestep_ab.sh [OUT_DIR]   (about 20 min on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
OUT=${1:-target/timestep_ab}
mkdir -p "$OUT"
SCENE=reports/calibration_hydrostone/calibrated.toml
for seed in $(seq 1 13); do
  for conf in 300 1000; do
    # One curve sample per about the same axial strain in every variant (the network step is
    # about 1.6x the per-ball one).
    for variant in "per_ball 0.8 50" "per_ball 0.4 100" "network 0.8 30"; do
      set -- $variant
      tag="$1_$2_s${seed}_${conf}psi"
      sed -e "s/^timestep = .*//" \
          -e "s/^timestep_safety = .*/timestep_safety = $2\ntimestep = \"$1\"/" \
          -e "s/^seed = .*/seed = $seed/" \
          -e "s/^confining = .*/confining = \"$conf psi\"/" \
          -e "s/^curve_every = .*/curve_every = $3/" "$SCENE" > "$OUT/$tag.toml"
      echo "$tag"
    done
  done
done > "$OUT/tags"
xargs -P 2 -I{} sh -c "target/release/triax simulate $OUT/{}.toml --out $OUT/{} --threads 1 > $OUT/{}.log 2>&1" < "$OUT/tags"
python3 - "$OUT" <<'PY'
import json, math, sys
out = sys.argv[1]
def load(tag):
    s = json.load(open(f"{out}/{tag}/summary.json"))
    return s["peak"]["sigma1_pa"], s["steps"], s["wall_time_s"] - s["genesis"]["wall_time_s"]
for conf in (300, 1000):
    runs = {v: [load(f"{v}_s{seed}_{conf}psi") for seed in range(1, 14)]
            for v in ("per_ball_0.8", "per_ball_0.4", "network_0.8")}
    for v, r in runs.items():
        print(f"{conf} psi {v}: mean steps {sum(x[1] for x in r) / 13:.0f}, "
              f"mean consolidation and shearing wall time {sum(x[2] for x in r) / 13:.2f} s")
    for a, b in (("network_0.8", "per_ball_0.8"), ("per_ball_0.4", "per_ball_0.8"),
                 ("network_0.8", "per_ball_0.4")):
        d = [100 * (x[0] / y[0] - 1) for x, y in zip(runs[a], runs[b])]
        m = sum(d) / len(d)
        se = math.sqrt(sum((e - m) ** 2 for e in d) / (len(d) - 1) / len(d))
        print(f"{conf} psi peak {a} vs {b}: {m:+.2f} +- {se:.2f} %")
PY
