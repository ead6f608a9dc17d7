#!/usr/bin/env python3
"""The LIGGGHTS side of the peer data set (make_peer_data.sh runs it; README.md says why).

  peer_data.py plan SYNTH_JOB WORK     one folder per pile under WORK (init.data, params.lig,
                                       run.json); prints the folders, one a line
  peer_data.py collect SYNTH_JOB WORK DATA HIDDEN
                                       reads each folder's measure.json (demcal measure on the
                                       final dump) and result.txt, writes the data set DATA and
                                       the record of the hidden effect HIDDEN

SYNTH_JOB is a `demcal synth` job (examples/diagnose/synth-*.json): its base data set,
containers, experiments, true rolling-friction coefficient, replicates, seeds, stiffness scale
and time limit are used as they are; only its sphere experiments are run (LIGGGHTS-PUBLIC has
no multi-sphere bodies). Its `noise` is not applied: the scatter of the data is the scatter of
the LIGGGHTS piles. Standard library only.

Every pile starts from a packing drawn by demcal's rule (dem/scenarios/repose_test.cpp,
insert_population): volumes normal with the species' std, truncated at ±3 std; random
sequential addition inside the tube's cross-section with a gap of 0.02 of the largest
possible radius, up to the height that gives a solid fraction of 0.25. Replicate k is drawn
with seed dem.seed + k, the same for every experiment, as demcal does (the generator differs,
so the packings are not demcal's). Units: SI in the files written for LIGGGHTS, mm and degrees
in the data set.
"""
import json
import math
import os
import random
import sys

# demcal's defaults for what the data set does not state (dem/scenarios/repose_test.h,
# calibrate/simulators/dem_simulator.h); the deck follows them (in.pile.lig).
FILL_FRACTION = 0.25      # solid fraction of the insertion column (unit: dimensionless)
RAYLEIGH_FRACTION = 0.2   # time step / Rayleigh time of the smallest sphere (unit: dimensionless)
SETTLE_MIN_S, SETTLE_MAX_S, SETTLE_SPEED = 0.2, 1.0, 0.02   # (unit: s, s, m/s)
REST_SPEED, REST_WINDOW_S = 0.005, 0.1                      # (unit: m/s, s)
LIFT_SPEED = 0.020        # (unit: m/s), unless the container's protocol says otherwise
CHECK_INTERVAL_S = 0.01   # demcal's sample_interval_s: the rules are checked this often (unit: s)
DOMAIN_XY = 0.25          # half width of LIGGGHTS' box; seeds beyond it are lost (unit: m)
DOMAIN_Z = (-0.005, 0.40) # (unit: m)
MM = 1e-3                 # m per mm

# The effects this generator can hide, in demcal's names (calibrate/effects/), and how
# LIGGGHTS represents each: a wall table entry, or the sjkr cohesion between seeds.
HIDEABLE = ("wall_rolling:", "wall_friction:", "cohesion")


def load(path):
    with open(path) as f:
        return json.load(f)


def interaction(inter, a, b):
    """The interactions entry of materials a and b (either order)."""
    if f"{a}-{b}" in inter:
        return inter[f"{a}-{b}"]
    return inter[f"{b}-{a}"]


def data_skeleton(job_path):
    """The data set without measurements, as `demcal synth` makes it (io::synth_skeleton)."""
    job = load(job_path)
    base_path = os.path.join(os.path.dirname(job_path), job["base"])
    doc = load(base_path)
    for k in ("measured", "paper_simulations", "calibration_results", "source", "seed_variety"):
        doc.pop(k, None)
    doc.setdefault("containers", {}).update(job.get("containers", {}))
    return job, doc


def sphere_experiments(job, doc):
    """The job's experiments whose seeds are all of a one-sphere shape."""
    keep, dropped = [], []
    for e in job["experiments"]:
        shapes = [doc["shapes"][s] for s in e["composition"]]
        (keep if all("D" in s["dimensions_mm"] for s in shapes) and len(shapes) == 1 else dropped).append(e)
    if not keep:
        sys.exit("peer_data.py: the synth job has no sphere experiment")
    return keep, dropped


def seed_material(doc):
    """The one material with an entry '<m>-<m>' in interactions (the seeds' material)."""
    found = [m for m in doc["materials"] if f"{m}-{m}" in doc["interactions"]]
    if len(found) != 1:
        sys.exit("peer_data.py: the data set needs exactly one self-interaction '<m>-<m>'")
    return found[0]


def youngs(mat, scale=1.0):
    """E = 2 G (1 + ν) of a data-set material, G times `scale` (unit: Pa)."""
    return 2.0 * mat["shear_modulus_pa"] * scale * (1.0 + mat["poisson"])


def packing(seed, count, diameter, std_fraction, tube_diameter):
    """Radii and centres of demcal's insertion rule (see the module's text), in m."""
    rng = random.Random(seed)
    scales = []
    for _ in range(count):
        z = 0.0
        if std_fraction > 0:
            z = rng.gauss(0.0, 1.0)
            while abs(z) > 3.0:
                z = rng.gauss(0.0, 1.0)
        scales.append(max(0.05, 1.0 + std_fraction * z) ** (1.0 / 3.0))
    r0 = 0.5 * diameter
    radii = [s * r0 for s in scales]
    solid = sum(4.0 / 3.0 * math.pi * r ** 3 for r in radii)
    r_sub_max = r0 * (1.0 + 3.0 * 0.33)           # demcal's largest scale a ±3 std draw gives
    gap = 0.02 * r_sub_max
    area = math.pi * 0.25 * tube_diameter ** 2
    top = solid / (FILL_FRACTION * area)
    placed = []
    max_tries = 2000
    for r in radii:
        for attempt in range(8 * max_tries):
            if attempt > 0 and attempt % max_tries == 0:
                top *= 1.15                           # too full: let the column grow
            R = 0.5 * tube_diameter - r - gap
            rho, phi = R * math.sqrt(rng.random()), 2 * math.pi * rng.random()
            p = (rho * math.cos(phi), rho * math.sin(phi), rng.uniform(r + gap, top - r))
            if all((p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 + (p[2] - q[2]) ** 2 >= (r + rq + gap) ** 2
                   for q, rq in placed):
                placed.append((p, r))
                break
        else:
            sys.exit(f"peer_data.py: could not place sphere {len(placed) + 1} of {count}")
    return placed


def table(types, value):
    """A LIGGGHTS peratomtypepair matrix (row by row) from value(type_i, type_j)."""
    n = len(types)
    return " ".join(f"{value(types[i], types[j]):.6g}" for i in range(n) for j in range(n))


def plan(job_path, work):
    job, doc = data_skeleton(job_path)
    experiments, dropped = sphere_experiments(job, doc)
    seed_mat = seed_material(doc)
    mats = doc["materials"]
    types = [seed_mat] + [m for m in mats if m != seed_mat]   # LIGGGHTS atom types 1, 2, ...
    dem = job["dem"]
    scale = dem.get("stiffness_scale", 0.01)
    hidden = job.get("hidden")
    if hidden and not hidden["effect"].startswith(HIDEABLE):
        sys.exit(f"peer_data.py: cannot hide '{hidden['effect']}' in LIGGGHTS (only {', '.join(HIDEABLE)})")
    inter = doc["interactions"]
    if dropped:
        print("peer_data.py: not run (no multi-sphere bodies in LIGGGHTS-PUBLIC): "
              + ", ".join(e["id"] for e in dropped), file=sys.stderr)
    os.makedirs(work, exist_ok=True)
    folders = []
    for e in experiments:
        cont = doc["containers"][e["container"]]
        wall_mat = cont["material"]
        (shape_name, count), = e["composition"].items()
        shape = doc["shapes"][shape_name]
        protocol = cont.get("protocol", {})
        lift = protocol.get("lift_speed_mm_s", LIFT_SPEED / MM) * MM
        # The data set's protocol fields (calibrate/data/protocol.h); -1 = the rule of the deck.
        settle_fixed = protocol.get("settle_s", -1)
        lift_end = protocol["lift_end_mm"] * MM if "lift_end_mm" in protocol else -1
        rest_fixed = protocol.get("rest_s", -1)
        rest_until = protocol.get("rest_until", {})
        rest_speed = rest_until.get("speed_mm_s", REST_SPEED / MM) * MM
        rest_window = rest_until.get("window_s", REST_WINDOW_S)

        def coefficient(kind, a, b):
            """Seed–seed or seed–wall restitution, friction or rolling friction, with the
            hidden effect. Wall–wall entries are never used (walls do not touch each other);
            they get the seed–seed value, which keeps the matrix symmetric."""
            wall = b if a == seed_mat else a if b == seed_mat else seed_mat
            if wall == seed_mat:
                return job["rolling_friction"] if kind == "rolling_friction" else interaction(inter, seed_mat, seed_mat)[kind]
            effect = {"rolling_friction": "wall_rolling:", "static_friction": "wall_friction:"}.get(kind)
            if hidden and effect and hidden["effect"] == effect + wall:
                return hidden["value"]
            return interaction(inter, seed_mat, wall)[kind]

        cohesion = hidden["value"] if hidden and hidden["effect"] == "cohesion" else 0.0
        for k in range(job["replicates"]):
            seed = dem.get("seed", 101) + k
            spheres = packing(seed, round(count * dem.get("count_scale", 1.0)), shape["dimensions_mm"]["D"] * MM,
                              shape.get("volume_std_fraction", 0.0), cont["inner_diameter_mm"] * MM)
            r_min = min(r for _, r in spheres)
            sm = mats[seed_mat]
            G = sm["shear_modulus_pa"] * scale
            t_rayleigh = math.pi * r_min * math.sqrt(sm["density_kg_m3"] / G) / (0.1631 * sm["poisson"] + 0.8766)
            dt = RAYLEIGH_FRACTION * t_rayleigh
            d = os.path.join(work, f"{e['id']}-{k}")
            os.makedirs(d, exist_ok=True)
            with open(os.path.join(d, "init.data"), "w") as f:
                f.write(f"{e['id']} replicate {k}: {len(spheres)} spheres, packing seed {seed} (peer_data.py)\n\n")
                f.write(f"{len(spheres)} atoms\n{len(types)} atom types\n\n")
                f.write(f"{-DOMAIN_XY} {DOMAIN_XY} xlo xhi\n{-DOMAIN_XY} {DOMAIN_XY} ylo yhi\n")
                f.write(f"{DOMAIN_Z[0]} {DOMAIN_Z[1]} zlo zhi\n\nAtoms\n\n")
                for i, (p, r) in enumerate(sorted(spheres, key=lambda s: s[0][2])):
                    f.write(f"{i + 1} 1 {2 * r:.9e} {sm['density_kg_m3']} {p[0]:.9e} {p[1]:.9e} {p[2]:.9e}\n")
            model = "model hertz tangential history" + (" cohesion sjkr" if cohesion > 0 else "")
            with open(os.path.join(d, "params.lig"), "w") as f:
                f.write(f"# {e['id']} replicate {k}, written by peer_data.py\n")
                f.write(f"variable ntypes equal {len(types)}\n")
                f.write(f"variable walltype equal {types.index(wall_mat) + 1}\n")
                f.write("variable E string \"" + " ".join(
                    f"{youngs(mats[m], scale if m == seed_mat else 1.0):.9e}" for m in types) + "\"\n")
                f.write("variable nu string \"" + " ".join(f"{mats[m]['poisson']}" for m in types) + "\"\n")
                f.write(f"variable e string \"{table(types, lambda a, b: coefficient('restitution', a, b))}\"\n")
                f.write(f"variable mu string \"{table(types, lambda a, b: coefficient('static_friction', a, b))}\"\n")
                f.write(f"variable mur string \"{table(types, lambda a, b: coefficient('rolling_friction', a, b))}\"\n")
                f.write(f"variable kcoh string \"{table(types, lambda a, b: cohesion if a == b == seed_mat else 0.0)}\"\n")
                f.write(f"variable pairmodel string \"{model}\"\n")
                f.write(f"variable cohesion equal {1 if cohesion > 0 else 0}\n")
                f.write(f"variable dt equal {dt:.9e}\n")
                f.write(f"variable nchunk equal {max(1, round(CHECK_INTERVAL_S / dt))}\n")
                f.write(f"variable dmax equal {2 * max(r for _, r in spheres):.9e}\n")
                f.write(f"variable vlift equal {lift:.9e}\n")
                f.write(f"variable settle_min equal {SETTLE_MIN_S}\nvariable settle_max equal {SETTLE_MAX_S}\n")
                f.write(f"variable settle_speed equal {SETTLE_SPEED}\n")
                f.write(f"variable rest_speed equal {rest_speed:.9e}\nvariable rest_window equal {rest_window}\n")
                f.write(f"variable settle_fixed equal {settle_fixed}\nvariable lift_end equal {lift_end:.9e}\n")
                f.write(f"variable rest_fixed equal {rest_fixed}\n")
                f.write(f"variable tmax equal {dem.get('max_s', 10.0)}\n")
            with open(os.path.join(d, "run.json"), "w") as f:
                json.dump({"experiment": e["id"], "replicate": k, "packing_seed": seed, "spheres": len(spheres),
                           "dt_s": dt, "rayleigh_time_s": t_rayleigh, "wall_material": wall_mat,
                           "types": types}, f, indent=1)
            folders.append(d)
    for d in folders:
        print(d)


def collect(job_path, work, data_path, hidden_path):
    job, doc = data_skeleton(job_path)
    experiments, _ = sphere_experiments(job, doc)
    measured, runs = [], []
    for e in experiments:
        m = dict(e)
        cols = {k: [] for k in ("angle_deg", "angle_x_deg", "angle_y_deg", "pile_height_mm", "pile_diameter_mm")}
        for k in range(job["replicates"]):
            d = os.path.join(work, f"{e['id']}-{k}")
            meas = load(os.path.join(d, "measure.json"))
            info = load(os.path.join(d, "run.json"))
            with open(os.path.join(d, "result.txt")) as f:
                words = f.read().split()
            for i in range(1, len(words) - 1, 2):
                info[words[i]] = int(words[i + 1]) if words[i] in ("settled", "atoms", "steps") else float(words[i + 1])
            runs.append(info)
            for key in cols:
                cols[key].append(round(meas[key], 2))
        m["angle_deg_replicates"] = cols["angle_deg"]
        m["angle_x_deg_replicates"] = cols["angle_x_deg"]
        m["angle_y_deg_replicates"] = cols["angle_y_deg"]
        m["pile_height_mm_replicates"] = cols["pile_height_mm"]
        m["pile_diameter_mm_replicates"] = cols["pile_diameter_mm"]
        a = cols["angle_deg"]
        mean = sum(a) / len(a)
        m["mean_deg"] = round(mean, 2)
        m["std_deg"] = round(math.sqrt(sum((x - mean) ** 2 for x in a) / (len(a) - 1)), 2) if len(a) > 1 else 0.0
        measured.append(m)
    doc["measured"] = measured
    doc["source"] = ("piles simulated by LIGGGHTS-PUBLIC 3.8.0 (examples/diagnose/peer/make_peer_data.sh), "
                     "each measured by demcal measure on its final dump")
    with open(data_path, "w") as f:
        json.dump(doc, f, indent=1, sort_keys=True)
        f.write("\n")
    hidden = job.get("hidden")
    declared, represented = None, None
    if hidden:
        seed_mat, effect = seed_material(doc), hidden["effect"]
        if effect == "cohesion":
            declared = 0.0
            represented = "pair_style gran ... cohesion sjkr, cohesionEnergyDensity of the seed type with itself"
        else:
            kind, wall = effect.split(":")
            key = {"wall_rolling": ("rolling_friction", "coefficientRollingFriction"),
                   "wall_friction": ("static_friction", "coefficientFriction")}[kind]
            declared = interaction(doc["interactions"], seed_mat, wall)[key[0]]
            represented = f"{key[1]} of the seed type with the {wall} wall type (plate and tube)"
    record = {
        "effect": hidden["effect"] if hidden else None,
        "value": hidden["value"] if hidden else None,
        "declared_value": declared,
        "liggghts": represented,
        "synth_job": os.path.basename(job_path),
        "rolling_friction": job["rolling_friction"],
        "engine": "LIGGGHTS-PUBLIC 3.8.0",
        "runs": runs,
    }
    with open(hidden_path, "w") as f:
        json.dump(record, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "plan":
        plan(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 6 and sys.argv[1] == "collect":
        collect(*sys.argv[2:])
    else:
        sys.exit(__doc__)
