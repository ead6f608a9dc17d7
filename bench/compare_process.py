#!/usr/bin/env python3
"""The paper's Figures 19-21 for two calibrations side by side: seeds touching the bottom plate,
rotational kinetic energy and potential energy against time, for one experiment (MIX-Al by
default), from each calibration's process.csv (written by demcal calibrate on the DEM).

usage: python3 bench/compare_process.py out/paper-detailed out/paper-unified [--experiment MIX-Al] [--out DIR]
Writes DIR/process_compare_{contacts,rotational_ke,potential}.svg and process_compare.csv
(DIR defaults to the first calibration's folder).
"""
import argparse
import csv
import os

ap = argparse.ArgumentParser()
ap.add_argument("runs", nargs="+")
ap.add_argument("--experiment", default="MIX-Al")
ap.add_argument("--out")
a = ap.parse_args()
out = a.out or a.runs[0]
os.makedirs(out, exist_ok=True)
colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"]

series = []
for run in a.runs:
    rows = [r for r in csv.DictReader(open(os.path.join(run, "process.csv"))) if r["experiment"] == a.experiment]
    label = os.path.basename(os.path.normpath(run))
    series.append((label, rows))

def svg(title, ylabel, key, path):
    W, H, L, R, T, B = 640, 400, 80, 20, 40, 55
    xs = [float(r["t_s"]) for _, rows in series for r in rows]
    ys = [float(r[key]) for _, rows in series for r in rows]
    if not xs:
        return
    x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys) or 1.0
    if y1 == y0:
        y1 = y0 + 1
    X = lambda v: L + (v - x0) / (x1 - x0) * (W - L - R)
    Y = lambda v: H - B - (v - y0) / (y1 - y0) * (H - T - B)
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
             '<rect width="100%" height="100%" fill="white"/>',
             f'<text x="{W/2}" y="22" text-anchor="middle" font-size="14">{title} ({a.experiment})</text>',
             f'<rect x="{L}" y="{T}" width="{W-L-R}" height="{H-T-B}" fill="none" stroke="black"/>',
             f'<text x="{(L+W-R)/2}" y="{H-15}" text-anchor="middle">time (s)</text>',
             f'<text transform="translate(18,{(T+H-B)/2}) rotate(-90)" text-anchor="middle">{ylabel}</text>']
    for k in range(6):
        xv = x0 + (x1 - x0) * k / 5
        yv = y0 + (y1 - y0) * k / 5
        parts.append(f'<text x="{X(xv):.1f}" y="{H-B+16}" text-anchor="middle">{xv:.2g}</text>')
        parts.append(f'<text x="{L-6}" y="{Y(yv)+4:.1f}" text-anchor="end">{yv:.3g}</text>')
    for i, (label, rows) in enumerate(series):
        pts = " ".join(f"{X(float(r['t_s'])):.1f},{Y(float(r[key])):.1f}" for r in rows)
        c = colours[i % len(colours)]
        parts.append(f'<polyline fill="none" stroke="{c}" stroke-width="1.6" points="{pts}"/>')
        parts.append(f'<rect x="{W-R-200}" y="{T+10+16*i}" width="12" height="3" fill="{c}"/>'
                     f'<text x="{W-R-182}" y="{T+14+16*i}">{label}</text>')
    parts.append("</svg>")
    open(path, "w").write("\n".join(parts) + "\n")

svg("Seeds touching the bottom plate", "contacts", "plate_contacts", os.path.join(out, "process_compare_contacts.svg"))
svg("Rotational kinetic energy", "energy (J)", "ke_rotation_j", os.path.join(out, "process_compare_rotational_ke.svg"))
svg("Potential energy", "energy (J)", "potential_j", os.path.join(out, "process_compare_potential.svg"))
with open(os.path.join(out, "process_compare.csv"), "w") as f:
    f.write("calibration,t_s,plate_contacts,ke_rotation_j,potential_j\n")
    for label, rows in series:
        for r in rows:
            f.write(f"{label},{r['t_s']},{r['plate_contacts']},{r['ke_rotation_j']},{r['potential_j']}\n")
print("wrote", out + "/process_compare_*.svg and process_compare.csv")
