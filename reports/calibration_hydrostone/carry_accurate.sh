#!/usr/bin/env bash
# How far the main job's answer carries: reports/calibration_hydrostone/calibrated.toml (its
# platen friction included) at the accurate preset (the source study's 15102-ball specimen,
# 2.5/s), packings SEEDS (default 1 2) at 300 psi, then at 1000 psi on the same packings
# (`specimen.packing`); prints each peak against the lab's and the slope n with the f it implies
# (the lab's two-point n: 2.906, f 0.559).
# Usage: bash reports/calibration_hydrostone/carry_accurate.sh   (about 15 min on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/../.."
triax=${TRIAX:-./target/release/triax}
base=reports/calibration_hydrostone/calibrated.toml
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
seeds=${SEEDS:-1 2}
run() { "$triax" simulate "$1" --fidelity accurate --out "${1%.toml}" --threads 1 --quiet > /dev/null; }
for seed in $seeds; do
  sed -e "s/^seed = 1$/seed = $seed/" "$base" > "$out/s${seed}_300.toml"
  run "$out/s${seed}_300.toml" &
done
wait
for seed in $seeds; do
  sed -e "s/^seed = 1$/seed = $seed/" -e 's/^confining = "300 psi"/confining = "1000 psi"/' \
    -e "s|^material = \"hydrostone\"|material = \"hydrostone\"\npacking = \"$out/s${seed}_300/packing.txt\"|" \
    -e 's/^radius_min = .*/radius_min = "500 um"/' -e 's/^radius_max = .*/radius_max = "750 um"/' \
    -e 's/^particles = .*/particles = 15102/' "$base" > "$out/s${seed}_1000.toml"
  run "$out/s${seed}_1000.toml" &
done
wait
SEEDS="$seeds" python3 - "$out" <<'PY'
import json, math, os, sys
out = sys.argv[1]
s3 = {300: 2068427.19, 1000: 6894757.29}
lab = {300: 46.3904e6, 1000: 60.4155e6}
f = lambda n: (n - 1) / (2 * math.sqrt(n))
peaks = {}
for seed in os.environ["SEEDS"].split():
    p = {psi: json.load(open(f"{out}/s{seed}_{psi}/summary.json"))["peak"]["sigma1_pa"] for psi in s3}
    n = (p[1000] - p[300]) / (s3[1000] - s3[300])
    print(f"packing {seed}: sigma1 {p[300]/1e6:.2f} / {p[1000]/1e6:.2f} MPa "
          f"({100*(p[300]/lab[300]-1):+.1f} / {100*(p[1000]/lab[1000]-1):+.1f} %), n {n:.3f}, f {f(n):.3f}")
    for psi in s3:
        peaks.setdefault(psi, []).append(p[psi])
m = {psi: sum(v) / len(v) for psi, v in peaks.items()}
n = (m[1000] - m[300]) / (s3[1000] - s3[300])
print(f"mean: n {n:.3f}, f {f(n):.3f} ({100*(f(n)/0.559034-1):+.1f} % from the lab's)")
PY
