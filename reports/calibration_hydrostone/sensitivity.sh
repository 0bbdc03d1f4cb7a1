#!/usr/bin/env bash
# The sensitivity runs behind the choice of free parameters in calibrations/hydrostone.toml:
# peak sigma1 at 300 and 1000 psi on the hydrostone template (seed 1) at 1888 balls (radii
# 1000-1500 um), normal bond strength 77 MPa, for several shear/normal strength ratios and ball
# frictions; prints the slope (sigma1(1000) - sigma1(300)) / (sigma3 difference).
# Usage: bash reports/calibration_hydrostone/sensitivity.sh   (about 12 runs of 10-30 s)
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
out=$(mktemp -d)
template=calibrations/hydrostone_scene.toml
run() { # name friction shear_MPa psi
  sed -e 's/radius_min = "1016 um"/radius_min = "1000 um"/' \
      -e 's/radius_max = "1524 um"/radius_max = "1500 um"/' \
      -e 's/particles = 1800/particles = 1888/' \
      -e "0,/^friction = 0.56/s//friction = $2/" \
      -e 's/normal_strength = "40 MPa"/normal_strength = "77 MPa"/' \
      -e "s/shear_strength = \"40 MPa\"/shear_strength = \"$3 MPa\"/" \
      -e "s/confining = \"300 psi\"/confining = \"$4 psi\"/" "$template" > "$out/$1_$4.toml"
  ./target/release/triax simulate "$out/$1_$4.toml" --out "$out/$1_$4" --threads 1 --quiet > /dev/null
  python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['peak']['sigma1_pa'])" "$out/$1_$4/summary.json"
}
printf '%-22s %12s %12s %8s\n' case 'sigma1@300' 'sigma1@1000' slope
for c in "ratio0.7 0.56 53.9" "ratio1.0 0.56 77" "ratio1.5 0.56 115.5" "ratio2.5 0.56 192.5" \
         "friction1.0 1.0 115.5" "friction2.0 2.0 115.5"; do
  set -- $c
  a=$(run "$1" "$2" "$3" 300); b=$(run "$1" "$2" "$3" 1000)
  python3 -c "a,b=$a,$b; print(f'%-22s %12.2f %12.2f %8.2f' % ('$1', a/1e6, b/1e6, (b-a)/(6894757.29-2068427.19)))"
done
