#!/usr/bin/env bash
# Per-evaluation cost of the paper profile (docs/mpi.md's cluster estimate): the closing loop on
# the paper's eight experiments (examples/diagnose/paper.json: 40 % of the seeds, G/100, 2
# replicates) run under the MPI farm until its first batch — every experiment at the start
# coefficient, 2 replicates: 16 piles — is done, then stopped. Prints each experiment's piles'
# wall_s (runs/*/result.json, one single-threaded run each) and their mean.
#
#   bench/mpi_costs.sh            RANKS=3 by default; 2 to 3 minutes on 2 cores
#
# Builds nothing: uses build/demcal. Output: bench/out/mpi_costs/.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DEMCAL=${DEMCAL:-$ROOT/build/demcal}
RANKS=${RANKS:-3}
PILES=${PILES:-16}
OUT=$ROOT/bench/out/mpi_costs
ROOTFLAG=(); [[ $(id -u) == 0 ]] && ROOTFLAG=(--allow-run-as-root)
rm -rf "$OUT"; mkdir -p "$OUT"
echo "[mpi_costs $(date -u +%FT%TZ)] load $(cut -d' ' -f1-3 /proc/loadavg)" >&2
mpirun "${ROOTFLAG[@]}" --oversubscribe -np "$RANKS" "$DEMCAL" diagnose "$ROOT/examples/diagnose/paper.json" \
  --executor mpi --quiet --out "$OUT/run" --set cache="$OUT/cache.db" 2> "$OUT/log" &
pid=$!
while (( $(find "$OUT/run/runs" -name result.json 2>/dev/null | wc -l) < PILES )); do
  kill -0 "$pid" 2> /dev/null || break
  sleep 2
done
kill "$pid" 2> /dev/null || true
wait "$pid" 2> /dev/null || true
echo "[mpi_costs $(date -u +%FT%TZ)] load $(cut -d' ' -f1-3 /proc/loadavg)" >&2
python3 - "$OUT/run/runs" <<'PY'
import collections, json, pathlib, sys
by = collections.defaultdict(list)
subs = {}
for f in pathlib.Path(sys.argv[1]).glob("*/result.json"):
    r = json.loads(f.read_text())
    e = r["name"].split(" replicate")[0]
    by[e].append(r["wall_s"])
    subs[e] = r["n_sub_spheres"]
allw = [w for v in by.values() for w in v]
for e in sorted(by):
    print(f"{e:10s} sub-spheres {subs[e]:5d}  piles {len(by[e])}  wall_s " + " ".join(f"{w:.1f}" for w in by[e]))
print(f"mean over {len(allw)} piles: {sum(allw) / len(allw):.1f} s per evaluation")
PY
