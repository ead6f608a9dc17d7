#!/usr/bin/env python3
"""The noise table of docs/measurement.md from the piles of bench/measurement_noise.sh.

Every pile's final state (final.dump) is measured again with `demcal measure --azimuths 16`, so
runs made before the N-view estimator count too. Per experiment, over the K packings:
  - std of the two-view angle (angle_xy: the lab's reading of one pile), of the 16-view angle
    (angle) and of the cone angle atan(2H/D);
  - azimuth noise of a two-view reading: within one pile the 8 orthogonal view pairs
    (k, k + 8) give 8 two-view readings; their std, pooled over the piles;
  - the std over packings of the paired difference two-view minus 16-view: the part of a
    two-view reading that the 16 views average away;
  - packing noise: the std of the 16-view angle over packings (its own azimuth residue is
    the azimuth noise / sqrt(8) at most, and is subtracted in quadrature).
usage: measurement_noise.py OUT K DEMCAL
"""
import json
import math
import statistics as st
import subprocess
import sys

out, k, demcal = sys.argv[1], int(sys.argv[2]), sys.argv[3]
print("| experiment | packings | 16-view angle (deg) | std 2-view (deg) | std 16-view (deg) | std cone (deg) "
      "| std of 2-view − 16-view, paired (deg) | azimuth std of a 2-view reading (deg) | packing std (deg) |")
print("|---|---|---|---|---|---|---|---|---|")
for exp in ["HT-Al", "SC-Al", "S-Al", "MIX-Al"]:
    two, many, cone, within = [], [], [], []
    for seed in range(1, k + 1):
        dump = f"{out}/{exp}/cdt-com/seed{seed}/final.dump"
        m = json.loads(subprocess.run([demcal, "measure", dump, "--azimuths", "16"], check=True,
                                      capture_output=True, text=True).stdout)
        v = m["view_angles_deg"]
        two.append(m["angle_xy_deg"])
        many.append(m["angle_deg"])
        cone.append(m["cone_angle_deg"])
        pairs = [(v[i] + v[i + 8]) / 2 for i in range(8)]
        within.append(st.variance(pairs))
    az = math.sqrt(st.mean(within))
    s_n = st.stdev(many)
    pack = math.sqrt(max(0.0, s_n ** 2 - az ** 2 / 8))
    paired = st.stdev([a - b for a, b in zip(two, many)])
    print(f"| {exp} | {k} | {st.mean(many):.2f} | {st.stdev(two):.2f} | {s_n:.2f} | {st.stdev(cone):.2f} "
          f"| {paired:.2f} | {az:.2f} | {pack:.2f} |")
