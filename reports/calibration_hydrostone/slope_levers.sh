#!/usr/bin/env bash
# Which micro-property moves the envelope's slope at the main job's preset: the calibrated
# values (reports/calibration_hydrostone/calibrated.toml) with one property changed at a time,
# peak sigma1 at 300 and 1000 psi over packings SEEDS (default 1-8); prints each variant's mean peaks, the
# slope n = d sigma1 / d sigma3 (the lab's: 2.91) and the friction coefficient it implies,
# f = (n - 1) / (2 sqrt n).
# Usage: [ONLY="base platen_friction_0.1"] [BASE=calibrated.toml] bash reports/calibration_hydrostone/slope_levers.sh
# (16 runs per variant of 10-20 s, 2 at a time; ONLY picks variants by name)
set -euo pipefail
cd "$(dirname "$0")/../.."
triax=${TRIAX:-./target/release/triax}
base=${BASE:-reports/calibration_hydrostone/calibrated.toml}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
variants=("base|" "bond_radius_0.6|s/^radius_multiplier = 0.85/radius_multiplier = 0.6/"
  "bond_radius_1.0|s/^radius_multiplier = 0.85/radius_multiplier = 1.0/"
  "ball_kn_over_ks_1.5|0,/^kn_over_ks = 3.5/s//kn_over_ks = 1.5/"
  "ball_kn_over_ks_1.0|0,/^kn_over_ks = 3.5/s//kn_over_ks = 1.0/"
  "both|s/^radius_multiplier = 0.85/radius_multiplier = 1.0/;0,/^kn_over_ks = 3.5/s//kn_over_ks = 1.5/"
  "rate_5|s/^strain_rate = 10.0/strain_rate = 5.0/"
  "constant_rate|s/^fast_factor = 2.0/fast_factor = 1.0/"
  "damping_0.3|s/^damping = 0.7/damping = 0.3/"
  "strength_sd_0.2|s/^strength_sd_fraction = 0.0/strength_sd_fraction = 0.2/"
  "membrane|s/^lateral = \"servo\"/lateral = \"membrane\"/"
  "wall_friction_0.05|/^platen_friction = /d;s/^friction = 0.0/friction = 0.05/"
  "wall_friction_0.5|/^platen_friction = /d;s/^friction = 0.0/friction = 0.5/"
  "frictionless_platens|/^platen_friction = /d"
  "platen_friction_0.05|/^platen_friction = /d;s/^friction = 0.0/friction = 0.0\nplaten_friction = 0.05/"
  "platen_friction_0.1|/^platen_friction = /d;s/^friction = 0.0/friction = 0.0\nplaten_friction = 0.1/"
  "platen_friction_0.2|/^platen_friction = /d;s/^friction = 0.0/friction = 0.0\nplaten_friction = 0.2/")
if [ -n "${ONLY:-}" ]; then
  picked=()
  for v in "${variants[@]}"; do
    case " $ONLY " in *" ${v%%|*} "*) picked+=("$v") ;; esac
  done
  variants=("${picked[@]}")
fi
seeds=${SEEDS:-1 2 3 4 5 6 7 8}
jobs=()
for v in "${variants[@]}"; do
  name=${v%%|*} edit=${v#*|}
  for psi in 300 1000; do
    for seed in $seeds; do
      scene="$out/${name}_${psi}_$seed.toml"
      sed -e "${edit:-s/^//}" -e "s/^confining = \"300 psi\"/confining = \"$psi psi\"/" \
        -e "s/^seed = 1$/seed = $seed/" "$base" > "$scene"
      jobs+=("$scene")
    done
  done
done
printf '%s\n' "${jobs[@]}" | xargs -P 2 -I{} sh -c \
  '"$0" simulate "$1" --out "${1%.toml}" --threads 1 --quiet > /dev/null' "$triax" {}
SEEDS="$seeds" python3 - "$out" "${variants[@]}" <<'PY'
import json, math, os, statistics, sys
out, variants = sys.argv[1], [v.split("|")[0] for v in sys.argv[2:]]
s3 = {300: 2068427.19, 1000: 6894757.29}
print(f"{'variant':22} {'sigma1@300 MPa':>15} {'sigma1@1000 MPa':>16} {'n':>6} {'se n':>6} {'f':>6}")
for name in variants:
    mean, se2 = {}, 0.0
    for psi in s3:
        peaks = [json.load(open(f"{out}/{name}_{psi}_{seed}/summary.json"))["peak"]["sigma1_pa"]
                 for seed in os.environ["SEEDS"].split()]
        mean[psi] = statistics.mean(peaks)
        se2 += statistics.variance(peaks) / len(peaks)
    n = (mean[1000] - mean[300]) / (s3[1000] - s3[300])
    se_n = math.sqrt(se2) / (s3[1000] - s3[300])
    f = (n - 1) / (2 * math.sqrt(n))
    print(f"{name:22} {mean[300]/1e6:15.2f} {mean[1000]/1e6:16.2f} {n:6.3f} {se_n:6.3f} {f:6.3f}")
PY
