#!/usr/bin/env python3
"""What two threads must exchange in a pile: demcal's two-thread split of a pile's bodies, and
the bodies and pairs at the split (docs/BENCHMARKS.md §18).

demcal keeps the bodies in the Morton order of their cells (World::sort_storage: cells of
2 r_max + skin, skin = r_min / 2) and gives each of two threads a contiguous part of that
order; this script splits it in halves by count (the team balances the step's cost instead,
World::cut_team: 396 / 449 of the peer pile's 845 bodies, near enough for the interface's
size). A pair is listed when its gap is below the skin; a pair across the halves is one whose
bodies belong to different threads, and a body at the interface is one with such a pair.

  bench/interface_size.py FILE...   a demcal/LAMMPS dump (final.dump, columns named in its
                                    ITEM: ATOMS line) or a LAMMPS data file (init.data: id type
                                    diameter density x y z)

Prints one line per file. Needs numpy.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "peer", "decks"))
from analyze_pile import read_dump  # noqa: E402  (the peer decks' dump reader)


def load(path):
    """Radii and centres of a dump or a LAMMPS data file."""
    if any(l.startswith("ITEM: ATOMS") for l in open(path)):
        a = read_dump(path)
        return a["radius"], np.column_stack([a["x"], a["y"], a["z"]])
    lines = open(path).read().split("\n")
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
        second = slot >= (n + 1) // 2  # the second thread's bodies: the halves by count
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
