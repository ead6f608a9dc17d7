#!/usr/bin/env bash
# Per-step cost against size: the S-Al sphere pile (examples/paper/S-Al.json, G/100) with N
# spheres in a tube widened as sqrt(N/845) so that the column keeps its height, the first 0.2 s
# (the falling column: 3,413 steps), one thread. Prints, per N, the wall time, the sub-sphere-
# steps per second of the run (demcal's result.json), ns per sub-sphere-step over the whole run and
# over the stepping alone (the run less its insertion and set-up, result.json's setup_s), and the peak memory
# per sub-sphere (GNU time's maximum resident set).
#
#   bench/scaling.sh                       N = 1000 10000 100000 200000 (about 5 minutes)
#   SIZES="1000 10000" bench/scaling.sh
#
# Builds nothing: uses build/demcal (or $DEMCAL). Output: bench/out/scaling/n<N>/ and one JSON
# line on stdout (also bench/out/scaling/summary.json).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DEMCAL=${DEMCAL:-$ROOT/build/demcal}
SIZES=${SIZES:-"1000 10000 100000 200000"}
OUT=$ROOT/bench/out/scaling
[ -x "$DEMCAL" ] || { echo "scaling: $DEMCAL not found (cmake --build build --target demcal)" >&2; exit 1; }
[ -x /usr/bin/time ] || { echo "scaling: GNU time (/usr/bin/time) is needed (apt-get install time)" >&2; exit 1; }
mkdir -p "$OUT"
for n in $SIZES; do
  d=$OUT/n$n
  rm -rf "$d"; mkdir -p "$d"
  diameter=$(python3 -c "print(54.0 * ($n / 845.0) ** 0.5)")
  echo "[scaling $(date +%H:%M:%S)] N = $n, tube $diameter mm  [load $(cut -d' ' -f1-3 /proc/loadavg)]" >&2
  /usr/bin/time -f "%e %M" -o "$d/time.txt" "$DEMCAL" simulate "$ROOT/examples/paper/S-Al.json" --out "$d" \
    --threads 1 --quiet --set "composition.S=$n" --set "container.inner_diameter_mm=$diameter" \
    --set time.stiffness_scale=0.01 --set time.max_s=0.2 > "$d/stdout.txt" 2> "$d/stderr.txt"
done
python3 - "$OUT" $SIZES <<'EOF' | tee "$OUT/summary.json"
import json, sys
out, sizes = sys.argv[1], sys.argv[2:]
rows = []
for n in sizes:
    d = f"{out}/n{n}"
    r = json.load(open(f"{d}/result.json"))
    wall, rss_kb = open(f"{d}/time.txt").read().split()[:2]
    subs = r["n_sub_spheres"]
    rows.append({"n": int(n), "sub_spheres": subs, "steps": r["steps"], "wall_s": float(wall),
                 "sim_wall_s": r["wall_s"], "sub_sphere_steps_per_s": r["sub_sphere_steps_per_s"],
                 "ns_per_sub_sphere_step": 1e9 / r["sub_sphere_steps_per_s"],
                 "setup_s": r["setup_s"],
                 "ns_per_sub_sphere_step_stepping": 1e9 * (r["wall_s"] - r["setup_s"]) / (subs * r["steps"]),
                 "rebuilds": r["neighbour_rebuilds"], "maxrss_kb": int(rss_kb),
                 "bytes_per_sub_sphere": int(rss_kb) * 1024 / subs})
    print(f"N {n:>7}: {rows[-1]['ns_per_sub_sphere_step']:6.1f} ns per sub-sphere-step "
          f"({rows[-1]['ns_per_sub_sphere_step_stepping']:6.1f} without the {r['setup_s']:.2f} s set-up), "
          f"{rows[-1]['sub_sphere_steps_per_s'] / 1e6:5.2f} M/s, {rows[-1]['rebuilds']} rebuilds, "
          f"{rows[-1]['bytes_per_sub_sphere']:7.0f} B per sub-sphere (peak RSS {int(rss_kb) / 1024:.0f} MiB)",
          file=sys.stderr)
def spread(key):
    return max(r[key] for r in rows) / min(r[key] for r in rows)
print(json.dumps({"rows": rows, "max_over_min_cost": spread("ns_per_sub_sphere_step"),
                  "max_over_min_cost_stepping": spread("ns_per_sub_sphere_step_stepping")}))
EOF
