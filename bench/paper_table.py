#!/usr/bin/env python3
"""Table of the eight paper experiments simulated by demcal against the paper's measured means.

usage: python3 bench/paper_table.py [RUNS_DIR]   (default out/paper-full; each experiment in
RUNS_DIR/<id>/result.json, as written by

    for id in HT-Al SC-Al S-Al HT+S-Al SC+S-Al HT+SC-Al MIX-Al MIX-Glass; do
      build/demcal simulate examples/paper/$id.json --out out/paper-full/$id
    done
)
Prints a Markdown table.
"""
import json
import os
import sys

runs = sys.argv[1] if len(sys.argv) > 1 else "out/paper-full"
here = os.path.dirname(os.path.abspath(__file__))
paper = json.load(open(os.path.join(here, "..", "examples", "paper", "paper-maize-2020.json")))

print("| experiment | seeds | sub-spheres | angle x (deg) | angle y (deg) | angle (deg) | measured (deg) | difference (deg) "
      "| cone angle (deg) | height (mm) | base diameter (mm) | simulated (s) | settled | wall (s) | sub-sphere-steps/s |")
print("|" + "---|" * 15)
for exp in paper["measured"]:
    path = os.path.join(runs, exp["id"], "result.json")
    if not os.path.exists(path):
        print(f"| {exp['id']} | (not run) |" + " |" * 13)
        continue
    r = json.load(open(path))
    ax = r["angle_x_deg"]
    ax = f"{ax:.1f}" if isinstance(ax, (int, float)) else "—"
    print(f"| {exp['id']} | {r['n_particles']} | {r['n_sub_spheres']} | {ax} | {r['angle_y_deg']:.1f} | "
          f"**{r['angle_deg']:.1f}** ± {r['angle_stderr_deg']:.1f} | {exp['mean_deg']:.2f} | {r['angle_deg'] - exp['mean_deg']:+.1f} | "
          f"{r.get('cone_angle_deg', r.get('outflow_pile', {}).get('cone_angle_deg', float('nan'))):.1f} | "
          f"{r['pile_height_mm']:.1f} | {r['pile_diameter_mm']:.0f} | {r['simulated_s']:.2f} | {r['settled']} | "
          f"{r['wall_s']:.0f} | {r['sub_sphere_steps_per_s'] / 1e6:.1f} M |")
