#!/usr/bin/env python3
"""Interleaved A/B: ab.py SCENE N STEPS REPS bin1 bin2 ... ; prints median M p-s/s at 1 and 2 threads and median speed-up."""
import json, subprocess, sys, statistics as st
scene, n, steps, reps = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
bins = sys.argv[5:]
res = {b: {1: [], 2: [], 'su': []} for b in bins}
for r in range(reps):
    for b in bins:
        rate = {}
        for t in (1, 2):
            out = subprocess.run([b, 'bench', '--scene', scene, '--particles', n, '--steps', steps, '--threads', str(t), '--json'], capture_output=True, text=True).stdout
            j = json.loads([l for l in out.splitlines() if l.startswith('{')][0])
            rate[t] = j['particle_steps_per_s'] / 1e6
            res[b][t].append(rate[t])
        res[b]['su'].append(rate[2] / rate[1])
for b in bins:
    d = res[b]
    print(f"{b:24s} 1t {st.median(d[1]):6.2f}  2t {st.median(d[2]):6.2f}  speed-up median {st.median(d[chr(115)+chr(117)]):5.2f} best 1t {max(d[1]):6.2f} 2t {max(d[2]):6.2f} ratio-of-best {max(d[2])/max(d[1]):5.2f}  all {[round(x,2) for x in d['su']]}")
