#!/usr/bin/env bash
# Evaluations per hour against MPI ranks (docs/mpi.md): the same small calibration (the quick
# unified example at 10 % of the seeds, a 5-point sweep × 2 replicates, 14 piles of about
# 3 s each) with the local executor (one worker) and under mpirun --executor mpi on 1, 2, 3
# and 4 ranks (4 oversubscribes this 2-core machine), each on a fresh cache; then the farm's own
# cost per task on empty tasks (build/tests/mpi_farm_overhead) on 2, 3 and 4 ranks.
#
#   bench/mpi_scaling.sh         about 3.5 minutes on 2 cores
#
# Builds nothing: uses build/demcal and build/tests/mpi_farm_overhead. Output: bench/out/mpi/
# and one line per run on stdout: ranks, simulations, wall s, evaluations per hour, and the sum
# of the piles' own wall_s (runs/*/result.json) over the job's wall time (the busy cores).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DEMCAL=${DEMCAL:-$ROOT/build/demcal}
OVERHEAD=${OVERHEAD:-$ROOT/build/tests/mpi_farm_overhead}
OUT=$ROOT/bench/out/mpi
ROOTFLAG=(); [[ $(id -u) == 0 ]] && ROOTFLAG=(--allow-run-as-root)
MPIRUN=(mpirun "${ROOTFLAG[@]}" --oversubscribe --mca btl self,vader,tcp)
JOB=(calibrate "$ROOT/examples/calibrate/paper-unified-quick.json" --quiet --set dem.count_scale=0.1 --set dem.max_s=4
     --set dem.workers=1 --set replicates=2 --set 'solver.sweep=[0.01,0.05,0.09,0.13,0.18]')
rm -rf "$OUT"; mkdir -p "$OUT"
summary() {  # label dir
  python3 - "$1" "$2" <<'PY'
import json, pathlib, sys
label, d = sys.argv[1], pathlib.Path(sys.argv[2])
c = json.loads((d / "calibration.json").read_text())
piles = sum(json.loads(f.read_text())["wall_s"] for f in d.glob("runs/*/result.json"))
print(f"{label:10s} simulations {c['simulations']:3d}  wall {c['wall_s']:7.1f} s  "
      f"{3600 * c['simulations'] / c['wall_s']:7.0f} evaluations/h  busy cores {piles / c['wall_s']:.2f}  "
      f"coefficient {c['coefficients'][0]['value']!r}")
PY
}
echo "[mpi_scaling $(date -u +%FT%TZ)] load $(cut -d' ' -f1-3 /proc/loadavg)" >&2
"$DEMCAL" "${JOB[@]}" --out "$OUT/local" --set cache="$OUT/local.db"
summary local "$OUT/local"
for n in 1 2 3 4; do
  "${MPIRUN[@]}" -np "$n" "$DEMCAL" "${JOB[@]}" --executor mpi --out "$OUT/np$n" --set cache="$OUT/np$n.db" 2> "$OUT/np$n.log"
  summary "mpi -np $n" "$OUT/np$n"
done
for n in 2 3 4; do "${MPIRUN[@]}" -np "$n" "$OVERHEAD" 4000 100; done
echo "[mpi_scaling $(date -u +%FT%TZ)] load $(cut -d' ' -f1-3 /proc/loadavg)" >&2
