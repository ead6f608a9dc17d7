#!/usr/bin/env python3
"""Convert a demcal final.vtu (VTK XML UnstructuredGrid, ASCII) to a LAMMPS-style dump.

usage: python3 vtu_to_dump.py DIR/final.vtu OUT.dump [--timestep N]

The dump has one snapshot with the columns
    ITEM: ATOMS id type radius x y z [vx vy vz]
id is the point index + 1, type is the "species" point array + 1 (1 if absent); the
velocity columns are written when the file has a "velocity" point array. All values are
copied unchanged (SI units, as demcal writes them), so the dump can be read by
`demcal measure` and by the peers' analyze_pile.py.
"""
import argparse
import sys
import xml.etree.ElementTree as ET


def read_array(elem, ncomp):
    vals = [float(v) for v in (elem.text or "").split()]
    if ncomp == 1:
        return vals
    if len(vals) % ncomp:
        raise SystemExit(f"array {elem.get('Name')}: {len(vals)} values, not a multiple of {ncomp}")
    return [vals[i:i + ncomp] for i in range(0, len(vals), ncomp)]


def load_vtu(fn):
    root = ET.parse(fn).getroot()
    piece = root.find("./UnstructuredGrid/Piece")
    if piece is None:
        raise SystemExit(f"{fn}: no UnstructuredGrid/Piece")
    n = int(piece.get("NumberOfPoints"))
    arrays = {}
    for da in piece.iter("DataArray"):
        fmt = da.get("format", "ascii")
        if fmt != "ascii":
            raise SystemExit(f"{fn}: DataArray {da.get('Name')} is {fmt}, only ascii is supported")
        arrays[da.get("Name")] = read_array(da, int(da.get("NumberOfComponents", "1")))
    for need in ("Points", "radius"):
        if need not in arrays:
            raise SystemExit(f"{fn}: no '{need}' array")
    for name in ("Points", "radius", "species", "velocity"):
        if name in arrays and len(arrays[name]) != n:
            raise SystemExit(f"{fn}: array {name} has {len(arrays[name])} entries, expected {n}")
    return n, arrays


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("vtu")
    ap.add_argument("dump")
    ap.add_argument("--timestep", type=int, default=0)
    o = ap.parse_args()
    n, a = load_vtu(o.vtu)
    pts, rad = a["Points"], a["radius"]
    spc = a.get("species")
    vel = a.get("velocity")
    lo = [min(p[k] - r for p, r in zip(pts, rad)) for k in range(3)] if n else [0.0] * 3
    hi = [max(p[k] + r for p, r in zip(pts, rad)) for k in range(3)] if n else [0.0] * 3
    cols = "id type radius x y z" + (" vx vy vz" if vel is not None else "")
    with open(o.dump, "w") as f:
        f.write(f"ITEM: TIMESTEP\n{o.timestep}\nITEM: NUMBER OF ATOMS\n{n}\n")
        f.write("ITEM: BOX BOUNDS ff ff ff\n")
        for k in range(3):
            f.write(f"{lo[k]:.9e} {hi[k]:.9e}\n")
        f.write(f"ITEM: ATOMS {cols}\n")
        for i in range(n):
            t = int(spc[i]) + 1 if spc is not None else 1
            row = f"{i + 1} {t} {rad[i]:.10e} {pts[i][0]:.10e} {pts[i][1]:.10e} {pts[i][2]:.10e}"
            if vel is not None:
                row += f" {vel[i][0]:.10e} {vel[i][1]:.10e} {vel[i][2]:.10e}"
            f.write(row + "\n")
    print(f"wrote {o.dump}: {n} spheres", file=sys.stderr)


if __name__ == "__main__":
    main()
