#!/usr/bin/env bash
# Writes the seed inputs of each fuzz target into corpus/TARGET/ (run from fuzz/): the heads
# of the shipped lab records, small tables in each supported spelling, the shipped scenes
# and calibration configs. The committed corpus is these seeds grown by `cargo fuzz run` and
# minimised with `cargo fuzz cmin` (docs/fuzzing.md).
set -euo pipefail
cd "$(dirname "$0")"
mkdir -p corpus/import_record corpus/peak_table corpus/scene corpus/calibration_config
for f in ../lab_data/*/*.txt; do
  head -n 40 "$f" > "corpus/import_record/seed_$(basename "${f%.*}").txt"
done
r=corpus/import_record
printf '# diameter = 1 in\n# height = 2 in\nTime (s),Load (lbf),Disp (in)\n0,0,0\n1,100,0.001\n2,200,0.002\n' > $r/seed_comma.csv
printf '# diameter = 1 in\n# height = 2 in\nTime (s);Load (lbf);Disp (in)\n0;0;0\n1;100;0,001\n2;200;0,002\n' > $r/seed_semicolon.csv
printf 'Time(s)   Load(lbf)  Disp(in)\n 0   0    0\n 1  100  0.001\n 2  200  0.002\n' > $r/seed_blanks.txt
printf '\xef\xbb\xbf"Time (s)";"SigD (psi)";"Ex (E)"\r\n"0";"0,0";"0,0"\r\n"1";"1500,5";"0,0015"\r\n' > $r/seed_bom_crlf.csv
printf 'q (kPa),Axial Strain (%%)\n"0,0","0,0"\n"12,5","0,25"\n' > $r/seed_quoted_comma.csv
printf 'Confining pressure: 1 MPa\nsigma1 (MPa),Ex (E)\n1,0\n3,0.001\n' > $r/seed_sigma1.csv
printf 'Diameter: 50 mm\nHeight: 100 mm\nStage\tLoad\tDisp\n\tkN\tmm\n1\t0\t0\n--- Stage 2 ---\n2\t1\t0.01\n2\t2\t0.02\n2\t1.5\t0.03\n' > $r/seed_stages_units_row.tsv
p=corpus/peak_table
printf 'sigma3 (MPa),sigma1 (MPa)\n0,40\n10,80\n' > $p/seed_parens.csv
printf 'Sample ID,sigma3,sigma1\nH-1,300,7000\nH-2,1000,9500\n' > $p/seed_ids.csv
printf 'confining_pressure_MPa,pore_pressure_MPa,peak_deviatoric_stress_MPa,sigma3_eff_MPa,sigma1_eff_MPa\n10,2,50,8,58\n20,2,80,18,98\n' > $p/seed_effective.csv
printf 'sigma3/MPa,peak deviatoric stress [MPa],u/MPa\n10,50,2\n' > $p/seed_slash_brackets.csv
printf 'sigma3 (psi)\tsigma1 (psi)\n300\t7000\n1000\t9500\n' > $p/seed_psi.tsv
for f in ../scenes/*.toml ../calibrations/*_scene.toml ../tests/fixtures/*.toml; do
  cp "$f" "corpus/scene/seed_$(basename "$f")"
done
for f in ../calibrations/hydrostone.toml ../calibrations/sand.toml ../calibrations/layered_1in.toml; do
  cp "$f" "corpus/calibration_config/seed_$(basename "$f")"
done
