#!/usr/bin/env bash
# One simulation per core (a pool of workers) against threads inside each simulation, on the
# same batch of evaluations: 4 S-Al piles at G/100 (seeds 1-4 via replicates), fresh cache each.
# Prints one JSON line. Usage: bench/pool_vs_threads.sh  (after building build/demcal)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${DEMCAL:-build/demcal}
out=bench/out/pool
rm -rf "$out"; mkdir -p "$out"
cat > "$out/job.json" <<JOB
{ "kind": "calibrate", "data": "../../../examples/paper/paper-maize-2020.json", "method": "detailed",
  "simulator": "dem", "solver": { "name": "surrogate", "fit": "linear", "sweep": [0.05, 0.15] },
  "replicates": 2, "validate": [],
  "dem": { "stiffness_scale": 0.01, "count_scale": 1.0, "max_s": 10, "workers": 1, "threads": 1 } }
JOB
python3 - "$out/job.json" <<'PY'
import json, sys
p = sys.argv[1]; j = json.load(open(p))
# Only the sphere experiment: a data set with S-Al alone.
d = json.load(open("examples/paper/paper-maize-2020.json"))
d["measured"] = [m for m in d["measured"] if m["id"] == "S-Al"]
json.dump(d, open(p.replace("job.json", "data.json"), "w"))
j["data"] = "data.json"
json.dump(j, open(p, "w"))
PY
run() {  # workers threads
  local t0 t1
  t0=$(date +%s.%N)
  "$bin" calibrate "$out/job.json" --out "$out/w$1t$2" --quiet --set dem.workers=$1 --set dem.threads=$2 > /dev/null
  t1=$(date +%s.%N)
  echo "{\"workers\": $1, \"threads\": $2, \"wall_s\": $(python3 -c "print(round($t1 - $t0, 2))")}"
}
a=$(run 1 1); b=$(run 2 1); c=$(run 1 2)
echo "{\"bench\": \"pool_vs_threads_S-Al_G/100\", \"evaluations\": 6, \"runs\": [$a, $b, $c], \"load\": \"$(cut -d' ' -f1-3 /proc/loadavg)\", \"date\": \"$(date -Is)\"}"
