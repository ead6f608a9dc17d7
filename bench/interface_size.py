#!/usr/bin/env python3
"""What two threads must exchange in a pile: demcal's two-thread split of a pile's bodies, and
the bodies and pairs at the split (docs/BENCHMARKS.md §18).

demcal keeps the bodies in the Morton order of their cells (World::sort_storage: cells of
2 r_max + skin, skin = r_min / 2) and gives each of two threads one half of that order. A pair
is listed when its gap is below the skin; a pair across the halves is one whose bodies belong
to different threads, and a body at the interface is one with such a pair.

  bench/interface_size.py FILE...   a demcal/LAMMPS dump (final.dump: id type mol radius x y z ...)
                                    or a LAMMPS data file (init.data: id type diameter density x y z)

Prints one line per file. Needs numpy.
"""
import sys

import numpy as np


def load(path):
    lines = open(path).read().split("\n")
    if any(l.startswith("ITEM: ATOMS") for l in lines):  # dump: radius in column 3
        start = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS")) + 1
        a = np.array([[float(t) for t in l.split()] for l in lines[start:] if l.strip()])
        return a[:, 3], a[:, 4:7]
    start = next(k for k, l in enumerate(lines) if l.strip() == "Atoms") + 1  # data: diameter in column 2
    rows = [l.split() for l in lines[start:] if l.strip()]
    a = np.array([[float(t) for t in r[:7]] for r in rows if len(r) >= 7])
    return 0.5 * a[:, 2], a[:, 4:7]


def spread_bits(v):
    out = np.zeros_like(v)
    for b in range(21):
        out |= ((v >> np.uint64(b)) & np.uint64(1)) << np.uint64(3 * b)
    return out


def main(paths):
    for path in paths:
        r, x = load(path)
        n = len(r)
        skin = 0.5 * r.min()
        cell = ((x - x.min(axis=0)) / (2 * r.max() + skin)).astype(np.uint64)
        key = spread_bits(cell[:, 0]) | spread_bits(cell[:, 1]) << np.uint64(1) | spread_bits(cell[:, 2]) << np.uint64(2)
        order = np.lexsort((np.arange(n), key))
        slot = np.empty(n, dtype=int)
        slot[order] = np.arange(n)
        second = slot >= (n + 1) // 2  # the second thread's bodies (a static schedule gives the first ceil(n/2))
        i, j = np.triu_indices(n, 1)
        gap = np.linalg.norm(x[i] - x[j], axis=1) - (r[i] + r[j])
        listed = gap < skin
        touching = gap < 0
        across = listed & (second[i] != second[j])
        at_interface = np.unique(np.concatenate([i[across], j[across]]))
        print(f"{path}: {n} bodies, {listed.sum()} pairs listed, {touching.sum()} touching; across the halves "
              f"{across.sum()} listed ({(across & touching).sum()} touching), {len(at_interface)} bodies at the "
              f"interface ({(~second[at_interface]).sum()} + {second[at_interface].sum()})")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
