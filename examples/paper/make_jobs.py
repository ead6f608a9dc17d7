#!/usr/bin/env python3
"""Writes one simulate job per experiment of paper-maize-2020.json (the paper's data in the
interchange format), with the paper's Table 1 materials and interactions and its detailed
rolling-friction coefficients as the pair table. Run from anywhere:

    python3 examples/paper/make_jobs.py

The jobs are committed; rerunning this script regenerates them identically.
"""
import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))
paper = json.load(open(os.path.join(HERE, "paper-maize-2020.json")))

SPECIES = {"horse_tooth": "HT", "spherical_cone": "SC", "spherical": "S"}
sh = paper["shapes"]
shapes = {
    "HT": {"type": "horse_tooth", "H_mm": sh["horse_tooth"]["dimensions_mm"]["H"],
           "W1_mm": sh["horse_tooth"]["dimensions_mm"]["W1_upper_base"],
           "W2_mm": sh["horse_tooth"]["dimensions_mm"]["W2_lower_base"],
           "T_mm": sh["horse_tooth"]["dimensions_mm"]["T_thickness"],
           "n_spheres": sh["horse_tooth"]["sub_spheres_in_paper_model"]},
    "SC": {"type": "spherical_cone", "D1_mm": sh["spherical_cone"]["dimensions_mm"]["D1_upper"],
           "D2_mm": sh["spherical_cone"]["dimensions_mm"]["D2_lower"],
           "H_mm": sh["spherical_cone"]["dimensions_mm"]["H_length"],
           "n_spheres": sh["spherical_cone"]["sub_spheres_in_paper_model"]},
    "S": {"type": "sphere", "diameter_mm": sh["spherical"]["dimensions_mm"]["D"]},
}
std = {"HT": sh["horse_tooth"]["volume_std_fraction"], "SC": sh["spherical_cone"]["volume_std_fraction"],
       "S": sh["spherical"]["volume_std_fraction"]}

mats = paper["materials"]
materials = {name: {"shear_modulus_pa": m["shear_modulus_pa"], "poisson": m["poisson"],
                    "density_kg_m3": m["density_kg_m3"]} for name, m in mats.items()}

detailed = paper["calibration_results"]["detailed"]
mm = paper["interactions"]["maize-maize"]
pairs = []
for key, mu in detailed.items():
    a, b = key.split("-")
    pairs.append({"between": [a, b], "restitution": mm["restitution"],
                  "static_friction": mm["static_friction"], "rolling_friction": mu})
walls = []
for wall_mat in ("aluminum", "organic_glass"):
    w = paper["interactions"]["maize-" + wall_mat]
    for s in ("HT", "SC", "S"):
        walls.append({"species": s, "material": wall_mat, "restitution": w["restitution"],
                      "static_friction": w["static_friction"], "rolling_friction": w["rolling_friction"]})

cont = paper["containers"]
for exp in paper["measured"]:
    composition = {SPECIES[k]: v for k, v in exp["composition"].items()}
    if exp["container"] == "aluminum_cylinder":
        c = cont["aluminum_cylinder"]
        scenario = "cylinder_lift"
        container = {"type": "cylinder", "material": "aluminum", "plate_material": "aluminum",
                     "inner_diameter_mm": c["inner_diameter_mm"], "height_mm": c["height_mm"],
                     "lift_speed_mm_s": cont["lift_speed_mm_s"], "fill_fraction": 0.25}
    else:
        c = cont["organic_glass_box"]
        scenario = "box_baffle"
        container = {"type": "box", "material": "organic_glass", "plate_material": "organic_glass",
                     "length_mm": c["length_mm"], "width_mm": c["width_mm"], "height_mm": c["height_mm"],
                     "lift_speed_mm_s": cont["lift_speed_mm_s"], "fill_fraction": 0.25}
    job = {
        "kind": "simulate",
        "name": f"{exp['id']}: " + " + ".join(f"{n} {s}" for s, n in composition.items())
                + f", {exp['container'].replace('_', ' ')} (measured {exp['mean_deg']} deg)",
        "scenario": scenario,
        "seed": 1,
        "materials": materials,
        "species": {s: {"material": "maize", "shape": shapes[s], "volume_std_fraction": std[s]} for s in ("HT", "SC", "S")},
        "composition": composition,
        "interactions": {"rolling_model": "cdt", "lever_arm": "centre_of_mass", "pairs": pairs, "walls": walls},
        "container": container,
        "time": {"rayleigh_fraction": 0.2, "stiffness_scale": 1.0, "max_s": 10},
    }
    with open(os.path.join(HERE, exp["id"] + ".json"), "w") as f:
        json.dump(job, f, indent=2)
        f.write("\n")
    print("wrote", exp["id"] + ".json")
