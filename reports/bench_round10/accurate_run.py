#!/usr/bin/env python3
"""One accurate-preset run of the source study's Table 4.1 specimen (15102 balls, 2.5/s), the
main job's calibrated hydrostone at 300 psi, each variant on the same packings, two runs at a
time on one thread each; prints per run the shearing steps, CPU (user) and wall seconds of
consolidation and shearing (genesis excluded: every run reads its packing) and the peak
deviator, then the cost ratios and the adaptive rate's paired peak differences.

Variants:
  A  OLD binary, the preset and template as they stood before the network timestep and the
     adaptive rate: per-ball timestep, constant 2.5/s, stop 10 % below the peak after the
     default post-peak guard (0.5 % strain); seed 1.
  C  NEW binary, network timestep, constant 2.5/s, stop 10 % below the peak and 0.1 % past
     it: the constant-rate reference of the adaptive rate's peaks; every seed.
  B  NEW binary, `--fidelity accurate` (the preset: network timestep, adaptive 2x); every seed.

Usage (from the repository root):
  OLD=path/to/triax NEW=target/release/triax python3 reports/bench_round10/accurate_run.py OUT SEEDS
SEEDS is e.g. 1,2,3; a seed's packing is OUT/packings/sS.txt, made by NEW where missing (a run
stopped at 1e-4 axial strain, so its genesis is not timed). A run whose folder holds its scene
and binary path from an earlier call (OUT/NAME/made) is read, not run again: after a rebuild
at the same path, delete the folders (or their `made`) that must run again.
"""
import json, os, re, statistics as st, subprocess, sys
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.abspath(__file__)) + "/../.."
BASE = open(f"{ROOT}/reports/calibration_hydrostone/calibrated.toml").read()
OLD, NEW = os.path.abspath(os.environ["OLD"]), os.path.abspath(os.environ["NEW"])


def scene(seed, packing, variant):
    t = BASE.replace("threads = 0", "threads = 1")
    t = re.sub(r"radius_min = .*", 'radius_min = "500 um"', t)
    t = re.sub(r"radius_max = .*", 'radius_max = "750 um"', t)
    t = re.sub(r"particles = .*", "particles = 15102", t)
    t = re.sub(r"\nseed = .*", f"\nseed = {seed}", t)
    if packing:
        t = t.replace('material = "hydrostone"\n', f'material = "hydrostone"\npacking = "{packing}"\n', 1)
    if variant in "AC":
        t = t.replace("strain_rate = 10.0", "strain_rate = 2.5")
        t = re.sub(r"post_peak_drop = .*", "post_peak_drop = 0.1", t)
        t = re.sub(r"\[loading.adaptive_rate\][^\[]*", "", t)
    if variant == "A":
        t = t.replace("post_peak_strain = 0.001\n", "").replace('timestep = "network"', 'timestep = "per_ball"')
    if variant == "pack":
        t = t.replace("axial_strain_limit = 0.05", "axial_strain_limit = 0.0001")
    return t


def run(out, name, text, binary, fidelity):
    d = f"{out}/{name}"
    os.makedirs(d, exist_ok=True)
    made = f"{binary}\n{text}"
    if not (os.path.exists(f"{d}/made") and open(f"{d}/made").read() == made):
        simulate(d, text, binary, fidelity)
        open(f"{d}/made", "w").write(made)
    s = json.load(open(f"{d}/o/summary.json"))
    return dict(name=name, steps=s["steps"], user_s=float(open(f"{d}/user_s").read().split()[-1]),
                wall_s=s["wall_time_s"], peak_pa=s["peak"]["deviator_stress_pa"])


def simulate(d, text, binary, fidelity):
    open(f"{d}/scene.toml", "w").write(text)
    cmd = ["/usr/bin/time", "-f", "%U", "-o", f"{d}/user_s", binary, "simulate", f"{d}/scene.toml",
           "--out", f"{d}/o", "--quiet"] + (["--fidelity", "accurate"] if fidelity else [])
    subprocess.run(cmd, check=True, capture_output=True)


def main():
    out, seeds = os.path.abspath(sys.argv[1]), [int(s) for s in sys.argv[2].split(",")]
    os.makedirs(f"{out}/packings", exist_ok=True)
    missing = [s for s in seeds if not os.path.exists(f"{out}/packings/s{s}.txt")]
    with ThreadPoolExecutor(2) as pool:
        list(pool.map(lambda s: run(out, f"pack_s{s}", scene(s, None, "pack"), NEW, True), missing))
    for s in missing:
        os.replace(f"{out}/pack_s{s}/o/packing.txt", f"{out}/packings/s{s}.txt")
    jobs = [("A", seeds[0])] + [(v, s) for s in seeds for v in "CB"]
    def job(j):
        v, s = j
        return run(out, f"{v}_s{s}", scene(s, f"{out}/packings/s{s}.txt", v), OLD if v == "A" else NEW, v == "B")
    with ThreadPoolExecutor(2) as pool:
        rows = list(pool.map(job, jobs))
    json.dump(rows, open(f"{out}/results.json", "w"), indent=1)
    by = {r["name"]: r for r in rows}
    print("| run | shearing+consolidation steps | user s | wall s | peak deviator MPa |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['name']} | {r['steps']} | {r['user_s']:.1f} | {r['wall_s']:.1f} | {r['peak_pa']/1e6:.3f} |")
    a, b = by[f"A_s{seeds[0]}"], by[f"B_s{seeds[0]}"]
    print(f"A / B (seed {seeds[0]}): user {a['user_s']/b['user_s']:.2f}x, steps {a['steps']/b['steps']:.2f}x, "
          f"peak B vs A {100*(b['peak_pa']/a['peak_pa']-1):+.2f} %")
    d = [100 * (by[f"B_s{s}"]["peak_pa"] / by[f"C_s{s}"]["peak_pa"] - 1) for s in seeds]
    se = st.stdev(d) / len(d) ** 0.5 if len(d) > 1 else float("nan")
    c = st.mean(by[f"C_s{s}"]["user_s"] / by[f"B_s{s}"]["user_s"] for s in seeds)
    print(f"B vs C (adaptive vs constant rate): peaks {', '.join(f'{x:+.2f}' for x in d)} %, "
          f"mean {st.mean(d):+.2f} +- {se:.2f} %; C / B user {c:.2f}x")


main()
