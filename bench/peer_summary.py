#!/usr/bin/env python3
"""Collect the runs of bench/peer_liggghts.sh into one JSON line (stdout).

usage: python3 peer_summary.py OUTDIR RUN [RUN ...]

Each RUN is a folder name under OUTDIR: lig_<variant> (LIGGGHTS) or dem_<variant>_<lever>
(demcal). Every folder holds run_info.json (written by the driver: engine, variant, command,
process wall time, load), the final pile measured by demcal's rule (measure_demcal.json, or
result.json for demcal) and by the peers' analyze_pile.py (aor.json).
"""
import json
import math
import os
import re
import sys

LOOP_RE = re.compile(r"Loop time of\s+(\S+)\s+on\s+(\d+)\s+procs?\s+for\s+(\d+)\s+steps\s+with\s+(\d+)\s+atoms")


def load(path):
    with open(path) as f:
        return json.load(f)


def rnd(v, n=4):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return None
    return float(f"{v:.{n}g}")


def demcal_rule(m):
    keys = ("angle_deg", "angle_x_deg", "angle_y_deg", "cone_angle_deg", "pile_height_mm", "pile_diameter_mm")
    return {k: rnd(m.get(k)) for k in keys}


def peer_rule(a):
    return {
        "angle_radial_deg": a.get("angle_radial_deg"),
        "angle_strips_mean_deg": a.get("angle_strips_mean_deg"),
        "angle_cone_deg": a.get("angle_cone_deg"),
        "H_mm": a.get("H_mm"),
        "D98_mm": a.get("D98_mm"),
        "Dmax_mm": a.get("Dmax_mm"),
        "N": a.get("N"),
        "vmax_final_m_s": rnd(a.get("vmax_final_m_s"), 3),
    }


def parse_lig_log(path):
    """Per-'run' segments of a LIGGGHTS log: (loop_s, steps, atoms), plus the first
    check/timestep/gran output (fraction of the Rayleigh time, of the Hertz time)."""
    segs, ts_frac = [], None
    with open(path, errors="replace") as f:
        lines = f.readlines()
    for i, line in enumerate(lines):
        m = LOOP_RE.search(line)
        if m:
            segs.append((float(m.group(1)), int(m.group(3)), int(m.group(4))))
        if ts_frac is None and "tscheck[" in line:
            # thermo header (names may be truncated to 'tscheck['): first row with a value > 0
            col = next(k for k, h in enumerate(line.split()) if h.startswith(("tscheck[", "f_tscheck[")))
            for row in lines[i + 1:i + 20]:
                vals = row.split()
                try:
                    v = float(vals[col])
                except (ValueError, IndexError):
                    break
                if v > 0:
                    ts_frac = v
                    break
    return segs, ts_frac


def lig_run(d, info, dt):
    segs, ts_frac = parse_lig_log(os.path.join(d, info["log"]))
    steps = sum(s for _, s, _ in segs)
    loop_s = sum(t for t, _, _ in segs)
    psteps = sum(s * n for _, s, n in segs)
    r = {
        "steps": steps,
        "simulated_s": rnd(steps * dt, 6),
        "dt_s": dt,
        "rayleigh_fraction_reported": ts_frac,
        "rayleigh_time_s_implied": rnd(dt / ts_frac, 6) if ts_frac else None,
        "atoms_end": segs[-1][2] if segs else None,
        "loop_s": rnd(loop_s, 5),
        "sub_sphere_steps_per_s": rnd(psteps / loop_s) if loop_s > 0 else None,
        "sub_sphere_steps_per_s_process_wall": rnd(psteps / info["process_wall_s"]),
        "_segments": segs,
    }
    return r


def lig_window(segs, dt, t_end):
    """Throughput over the leading 'run' segments whose end is nearest to t_end."""
    t, best, acc = 0.0, None, []
    for loop, steps, n in segs:
        t += steps * dt
        acc.append((loop, steps, n))
        if best is None or abs(t - t_end) < abs(best[0] - t_end):
            best = (t, list(acc))
    if not best:
        return None
    loop = sum(a for a, _, _ in best[1])
    ps = sum(s * n for _, s, n in best[1])
    return {"window_s": rnd(best[0], 4), "steps": sum(s for _, s, _ in best[1]),
            "loop_s": rnd(loop, 5), "sub_sphere_steps_per_s": rnd(ps / loop) if loop > 0 else None}


def dem_run(d, info):
    res = load(os.path.join(d, "result.json"))
    r = {
        "steps": res["steps"],
        "simulated_s": rnd(res["simulated_s"], 6),
        "dt_s": res["dt_s"],
        "dt_auto_s": rnd(0.2 * res["rayleigh_time_s"], 6),
        "rayleigh_time_s": rnd(res["rayleigh_time_s"], 6),
        "settle_end_s": rnd(res.get("settle_end_s"), 4),
        "lift_end_s": rnd(res.get("lift_end_s"), 4),
        "settled": res["settled"],
        "threads": res["threads"],
        "lever_arm": info.get("lever_arm"),
        "demcal_wall_s": rnd(res["wall_s"], 5),
        "sub_sphere_steps_per_s": rnd(res["sub_sphere_steps_per_s"]),
        "sub_sphere_steps_per_s_process_wall": rnd(res["n_sub_spheres"] * res["steps"] / info["process_wall_s"]),
        "n_sub_spheres": res["n_sub_spheres"],
        "state_hash": res.get("state_hash"),
    }
    mc = os.path.join(d, "measure_demcal_dump.json")
    if os.path.exists(mc):
        m = load(mc)
        r["converter_check_ok"] = all(abs(m[k] - res[k]) < 1e-6 for k in
                                      ("angle_deg", "pile_height_mm", "pile_diameter_mm", "cone_angle_deg"))
    return r, res


def main():
    out, names = sys.argv[1], sys.argv[2:]
    meta = load(os.path.join(out, "meta.json"))
    runs, by = [], {}
    for name in names:
        d = os.path.join(out, name)
        info = load(os.path.join(d, "run_info.json"))
        base = {"run": name, "engine": info["engine"], "variant": info["variant"],
                "rolling": info.get("rolling"), "process_wall_s": info["process_wall_s"],
                "load_before": info.get("load_before"), "load_after": info.get("load_after")}
        if info["engine"] == "liggghts":
            r = lig_run(d, info, meta["dt_liggghts"][info["variant"]])
            pile_d = demcal_rule(load(os.path.join(d, "measure_demcal.json")))
        else:
            r, res = dem_run(d, info)
            pile_d = demcal_rule(res)
        base.update(r)
        base["pile_demcal_rule"] = pile_d
        base["pile_peer_rule"] = peer_rule(load(os.path.join(d, "aor.json")))
        runs.append(base)
        by[name] = base

    ratios, checks = {}, dict(meta.get("checks", {}))
    for v in ("full", "soft"):
        lig, de, dc = by.get(f"lig_{v}"), by.get(f"dem_{v}_eff"), by.get(f"dem_{v}_com")
        if lig and de:
            win = lig_window(lig["_segments"], lig["dt_s"], de["simulated_s"])
            lig["window_matched_to_demcal"] = win
            ratios[v] = {
                "demcal_over_liggghts_whole_run_loop": rnd(de["sub_sphere_steps_per_s"] / lig["sub_sphere_steps_per_s"], 3),
                "demcal_over_liggghts_matched_window_loop": rnd(de["sub_sphere_steps_per_s"] / win["sub_sphere_steps_per_s"], 3) if win else None,
                "demcal_over_liggghts_process_wall": rnd(de["sub_sphere_steps_per_s_process_wall"] / lig["sub_sphere_steps_per_s_process_wall"], 3),
            }
            if dc:
                ratios[v]["demcal_default_lever_over_liggghts_matched_window_loop"] = rnd(
                    dc["sub_sphere_steps_per_s"] / win["sub_sphere_steps_per_s"], 3) if win else None
            checks[f"dt_equal_{v}"] = abs(de["dt_s"] - lig["dt_s"]) <= 1e-12 * lig["dt_s"] + 1e-18
            checks[f"dt_auto_demcal_over_liggghts_{v}"] = rnd(de["dt_auto_s"] / lig["dt_s"], 6)
            if lig.get("rayleigh_time_s_implied"):
                checks[f"rayleigh_time_demcal_over_liggghts_check_{v}"] = rnd(
                    de["rayleigh_time_s"] / lig["rayleigh_time_s_implied"], 5)
    for r in runs:
        r.pop("_segments", None)
    line = {"bench": "peer_liggghts_sphere_pile_845", "init": meta["init"], "job": meta["job"],
            "quick": meta["quick"], "runs": runs, "ratios": ratios, "checks": checks,
            "liggghts_throughput": "845*steps / sum of 'Loop time' in the LIGGGHTS log (process wall also given)",
            "demcal_throughput": "sub_sphere_steps_per_s from result.json (n_sub_spheres*steps / demcal's own wall_s; process wall also given)",
            "machine": meta["machine"], "date": meta["date"]}
    print(json.dumps(line))


if __name__ == "__main__":
    main()
