#!/usr/bin/env python3
"""Summary of bench/peer_engines.sh: particle-steps per second of each engine at each thread or
rank count (median, min, max over the repetitions), the ratios demcal / peer, the 2-against-1
speed-up, and the piles' angles (each measured by `demcal measure`) with their agreement.

Run: bench/peer_engines_summary.py OUT_DIR VARIANT  (prints JSON on stdout, a table on stderr)

Throughput = particles x steps / the process's wall time (GNU time), the whole run: start-up,
reading the packing, the three phases and writing the final state. Steps: demcal's result.json;
the peers' logs ("Loop time of ... for N steps with M atoms", summed over the runs of a deck).
Agreement: the piles of one packing are paired across engines; an engine agrees with demcal when
the mean paired difference lies within twice its standard error (the standard deviation of the
paired differences over the packings, which holds both engines' replicate scatter, over
sqrt(packings)). `packing_spread_deg` is the standard deviation of demcal's own angles.
"""
import json
import math
import re
import statistics
import sys
from pathlib import Path

ENGINES = ["demcal", "liggghts", "lammps"]
LOOP = re.compile(r"Loop time of [0-9.eE+-]+ on (\d+) procs for (\d+) steps with (\d+) atoms")


def run_record(d: Path) -> dict:
    wall, user, sys_s, rss = d.joinpath("time.txt").read_text().split()[:4]
    res = json.loads(d.joinpath("result.json").read_text())
    engine, ranks, k = d.name.rsplit("_", 2)
    if engine == "demcal":
        steps, atoms = int(res["steps"]), int(res["n_particles"])
    else:
        loops = [tuple(map(int, m.groups())) for m in LOOP.finditer(d.joinpath("log.run").read_text())]
        steps, atoms = sum(s for _, s, _ in loops), loops[-1][2]
    return {"engine": engine, "ranks": int(ranks[1:]), "packing": int(k), "wall_s": float(wall),
            "user_s": float(user), "sys_s": float(sys_s), "maxrss_kb": int(rss), "steps": steps,
            "particles": atoms, "particle_steps_per_s": atoms * steps / float(wall),
            "angle_deg": float(res["angle_deg"])}


def spread(values):
    return {"median": statistics.median(values), "min": min(values), "max": max(values), "n": len(values)}


def main(out: Path, variant: str) -> None:
    runs = [run_record(d) for d in sorted(out.iterdir()) if d.is_dir() and d.joinpath("time.txt").exists()]
    ranks = sorted({r["ranks"] for r in runs})
    by = {(e, n): [r for r in runs if r["engine"] == e and r["ranks"] == n] for e in ENGINES for n in ranks}
    throughput = {f"{e}_r{n}": spread([r["particle_steps_per_s"] for r in rs]) for (e, n), rs in by.items() if rs}
    ratios, speedup, step_counts = {}, {}, {}
    for n in ranks:
        for peer in ENGINES[1:]:
            pairs = [(a["particle_steps_per_s"], b["particle_steps_per_s"])
                     for a in by[("demcal", n)] for b in by[(peer, n)] if a["packing"] == b["packing"]]
            if pairs:
                ratios[f"demcal_over_{peer}_r{n}"] = spread([a / b for a, b in pairs])
        counts = {r["steps"] for (e, m), rs in by.items() if m == n for r in rs}
        step_counts[f"r{n}"] = {"min": min(counts), "max": max(counts),
                                "relative_difference": (max(counts) - min(counts)) / min(counts)}
    if 1 in ranks and 2 in ranks:
        for e in ENGINES:
            one = {r["packing"]: r["wall_s"] for r in by[(e, 1)]}
            speedup[e] = spread([one[r["packing"]] / r["wall_s"] for r in by[(e, 2)] if r["packing"] in one])
    # Piles: one angle per engine and packing (the 1-thread/rank run; demcal's are the same bits
    # at 2 threads, the peers' may differ a little with the domain split).
    angles = {e: {r["packing"]: r["angle_deg"] for r in by[(e, ranks[0])]} for e in ENGINES}
    dem = list(angles["demcal"].values())
    sd = statistics.stdev(dem) if len(dem) > 1 else float("nan")
    piles = {"angle_deg": {e: angles[e] for e in ENGINES}, "packing_spread_deg": sd}
    for peer in ENGINES[1:]:
        diffs = [angles[peer][k] - angles["demcal"][k] for k in angles["demcal"] if k in angles[peer]]
        if diffs:
            mean = statistics.fmean(diffs)
            sd_diff = statistics.stdev(diffs) if len(diffs) > 1 else float("nan")
            tol = 2 * sd_diff / math.sqrt(len(diffs)) if len(diffs) > 1 else float("nan")
            piles[f"{peer}_minus_demcal_deg"] = {"mean": mean, "per_packing": diffs, "tolerance": tol,
                                                 "agrees": bool(abs(mean) <= tol) if len(diffs) > 1 else None}
    summary = {"variant": variant, "runs": runs, "particle_steps_per_s": throughput, "ratios": ratios,
               "speedup_2_over_1": speedup, "step_counts": step_counts, "piles": piles}
    print(json.dumps(summary, indent=1))

    err = sys.stderr
    print(f"\n{variant} S-Al pile, {runs[0]['particles']} spheres; M particle-steps/s (median [min, max] of "
          f"{len(angles['demcal'])} packings), whole run", file=err)
    for key, s in throughput.items():
        print(f"  {key:12s} {s['median'] / 1e6:6.2f} [{s['min'] / 1e6:.2f}, {s['max'] / 1e6:.2f}]", file=err)
    for key, s in ratios.items():
        print(f"  {key:24s} {s['median']:.2f} [{s['min']:.2f}, {s['max']:.2f}]", file=err)
    for e, s in speedup.items():
        print(f"  speed-up 2/1 {e:9s} {s['median']:.2f} [{s['min']:.2f}, {s['max']:.2f}]", file=err)
    for key, c in step_counts.items():
        print(f"  steps {key}: {c['min']}-{c['max']} ({100 * c['relative_difference']:.2f} % apart)", file=err)
    for e in ENGINES:
        print(f"  angle {e:9s} " + " ".join(f"{a:.2f}" for a in angles[e].values()), file=err)
    for peer in ENGINES[1:]:
        p = piles.get(f"{peer}_minus_demcal_deg")
        if p:
            verdict = {True: "agree", False: "DIFFER", None: "one packing: no spread to judge by"}[p["agrees"]]
            print(f"  {peer} - demcal: {p['mean']:+.2f} deg (tolerance {p['tolerance']:.2f}): {verdict}", file=err)


if __name__ == "__main__":
    main(Path(sys.argv[1]), sys.argv[2] if len(sys.argv) > 2 else "soft")
