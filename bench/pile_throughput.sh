#!/usr/bin/env bash
# Throughput of demcal on the S-Al sphere pile (examples/paper/S-Al.json: 845 spheres, the
# paper's job as shipped: demcal's own random insertion with seed 1, cdt rolling friction,
# lever arm centre_of_mass, demcal's own settle/lift/rest rules).
#
#   bench/pile_throughput.sh          paper stiffness and stiffness x 1/100, 1 and 2 threads
#   QUICK=1 bench/pile_throughput.sh  stiffness x 1/100 only
#
# Builds nothing: uses build/demcal (or $DEMCAL). Runs one simulation at a time. Output
# folders: bench/out/throughput/s<scale>_t<threads>/. Prints ONE JSON line on stdout (also
# saved as bench/out/throughput/summary.json); progress on stderr.
# env: QUICK=1, DEMCAL, PYTHON (any python3, default /usr/bin/python3)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DEMCAL=${DEMCAL:-$ROOT/build/demcal}
PY=${PYTHON:-/usr/bin/python3}
JOB=$ROOT/examples/paper/S-Al.json
OUT=$ROOT/bench/out/throughput
QUICK=${QUICK:-0}

log() { echo "[pile_throughput $(date +%H:%M:%S)] $*" >&2; }
[ -x "$DEMCAL" ] || { log "error: $DEMCAL not found (build it first: cmake --build build)"; exit 1; }

scales=(1.0 0.01); [ "$QUICK" = 1 ] && scales=(0.01)
MACHINE="$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
DATE=$(date -Iseconds)
LOAD0=$(cut -d' ' -f1-3 /proc/loadavg)
mkdir -p "$OUT"

dirs=()
for s in "${scales[@]}"; do
  for t in 1 2; do
    d=$OUT/s${s}_t${t}
    rm -rf "$d"; mkdir -p "$d"
    log "stiffness_scale=$s threads=$t -> $d  [load $(cut -d' ' -f1-3 /proc/loadavg)]"
    "$DEMCAL" simulate "$JOB" --out "$d" --threads "$t" --quiet \
      --set seed=1 --set "time.stiffness_scale=$s" > "$d/stdout.txt" 2> "$d/stderr.txt" \
      || { log "error: run failed, see $d/stderr.txt"; exit 1; }
    log "  done: $(grep -o '"wall_s": [0-9.]*' "$d/result.json")"
    dirs+=("$d")
  done
done
LOAD1=$(cut -d' ' -f1-3 /proc/loadavg)

"$PY" - "$MACHINE" "$DATE" "$LOAD0" "$LOAD1" "$JOB" "${dirs[@]}" <<'EOF' | tee "$OUT/summary.json"
import json, sys
machine, date, load0, load1, job, *dirs = sys.argv[1:]
keys = ("stiffness_scale", "threads", "sub_sphere_steps_per_s", "steps", "wall_s", "angle_deg",
        "pile_height_mm", "pile_diameter_mm", "settled", "dt_s", "simulated_s")
runs = []
for d in dirs:
    r = json.load(open(d + "/result.json"))
    runs.append({k: r[k] for k in keys})
print(json.dumps({"bench": "sphere_pile_845", "job": job, "seed": 1, "runs": runs,
                  "machine": machine, "load_avg_start": load0, "load_avg_end": load1,
                  "date": date}))
EOF
