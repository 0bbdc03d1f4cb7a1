#!/bin/sh
# Regenerates the Table 4.4 comparison: Table 4.2 hydrostone on the Table 4.1 specimen at
# 300, 500, 700 and 1000 psi (servo wall), then the lab pipeline's Mohr-Coulomb fit over the
# four simulated curves (`triax analyze --json`).
#
# usage: reports/triaxial_table44/run.sh RESOLUTION RATE
#   RESOLUTION  full   (Table 4.1: radii 500-750 um, 15102 particles)
#               coarse (radii 1000-1500 um, 1888 particles: the same specimen, 8x fewer balls)
#   RATE        axial strain rate, 1/s (the seed used 0.1; 10 and 5 here, see README.md)
#   PRESSURES   (environment) confining stresses in psi, default "300 500 700 1000"
# Outputs go to reports/triaxial_table44/RESOLUTION_rateRATE/; a confinement whose
# summary.json exists is not run again. The fit uses every curve present.
set -e
res=$1
rate=$2
root=$(cd "$(dirname "$0")/../.." && pwd)
triax=${TRIAX:-$root/target/release/triax}
dir=$root/reports/triaxial_table44/${res}_rate$rate
mkdir -p "$dir"
for p in ${PRESSURES:-300 500 700 1000}; do
    if [ -f "$dir/p$p/summary.json" ]; then continue; fi  # resume
    scene=$dir/hydrostone_${p}psi.toml
    sed -e "s/confining = \"300 psi\"/confining = \"$p psi\"/" \
        -e "s/strain_rate = 10.0/strain_rate = $rate.0/" \
        "$root/scenes/hydrostone_300psi.toml" > "$scene"
    if [ "$res" = coarse ]; then
        sed -i -e 's/"500 um"/"1000 um"/' -e 's/"750 um"/"1500 um"/' \
            -e 's/particles = 15102/particles = 1888/' "$scene"
    fi
    "$triax" simulate "$scene" --out "$dir/p$p" --quiet
    rm -rf "$dir/p$p/packing.txt"
done
curves=$(ls "$dir"/p*/curve.csv)
"$triax" analyze $curves --json > "$dir/analysis.json"
"$triax" analyze $curves --units psi > "$dir/analysis.txt" 2>&1
